"""Horizon boundary computation: floor-mask boundary pixels to a polar range plot d(theta), [S08] Sect. II-B.

The three [S08] equations live here once each (:func:`phi_from_row`, :func:`distance_from_phi`,
:func:`bearing_from_column`); :func:`floor_points_from_pixels` builds the exact floor point on them.
Image x right, y down; pan alpha left +, tilt beta down +; bearings CCW in the robot frame, so
[S08]'s clockwise theta = alpha + atan((x - cx)/fx) reads theta = alpha - atan((x - cx)/fx) here.

Plot grid: every plot these functions return samples bearings ``k * step`` (integer k) with
``step = 2 pi / round(2 pi / bearing_step_rad)``, the step nearest ``bearing_step_rad`` that divides
the full circle, so plots of different pans line up and a panorama closes at +-pi.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
from numpy.typing import ArrayLike, NDArray

from imgnav.errors import ConfigError, ShapeError
from imgnav.params import HorizonParams
from imgnav.session.calibration import CameraCalibration, normalised_from_pixels
from imgnav.session.model import HeadAngles
from imgnav.session.polar import PolarRange

FloatArray = NDArray[np.float64]


def phi_from_row(y_px: ArrayLike, cy_px: float, fy_px: float) -> FloatArray:
    """Angle below the optical axis of image row y: [S08] Sect. II-B, phi = atan((y - c_y) / f_y).

    Args:
        y_px: (...) image rows, pixels, y down.
        cy_px: principal point row c_y, pixels.
        fy_px: focal length f_y, pixels.

    Returns:
        (...) phi in radians, positive below the optical axis.
    """
    y = np.asarray(y_px, dtype=np.float64)
    phi: FloatArray = np.arctan((y - cy_px) / fy_px)
    return phi


def distance_from_phi(phi_rad: ArrayLike, beta_rad: float, h_m: float) -> FloatArray:
    """Forward floor distance of a ray phi below the axis: [S08] Sect. II-B, d = h cot(beta + phi).

    d is measured along the camera's heading (the pan direction), from the point below the camera.
    A ray at or above the horizon (beta + phi <= 0) never meets the floor: d = inf.

    Args:
        phi_rad: (...) angle below the optical axis, radians (from :func:`phi_from_row`).
        beta_rad: camera tilt, radians, down positive.
        h_m: camera height above the floor, metres.

    Returns:
        (...) d in metres; inf at or above the horizon.
    """
    phi = np.asarray(phi_rad, dtype=np.float64)
    depression = beta_rad + phi
    with np.errstate(divide="ignore"):
        d = h_m / np.tan(depression)
    out: FloatArray = np.where(depression > 0.0, d, np.inf)
    return out


def bearing_from_column(x_px: ArrayLike, cx_px: float, fx_px: ArrayLike, alpha_rad: float) -> FloatArray:
    """Bearing of image column x: [S08] Sect. II-B, theta = alpha + atan((x - c_x) / f_x), CCW here.

    In imgnav's CCW frame it reads theta = alpha - atan((x - c_x) / f_x), evaluated as
    ``alpha - atan2(x - c_x, f_x)``: the same for f_x > 0, and right for rays pointing backwards.

    Args:
        x_px: (...) image columns, pixels, x right.
        cx_px: principal point column c_x, pixels.
        fx_px: focal length f_x, pixels (scalar or broadcastable to ``x_px``).
        alpha_rad: camera pan, radians, left positive.

    Returns:
        (...) theta in radians, CCW (left positive), not wrapped: alpha plus an offset in [-pi, pi].
    """
    x = np.asarray(x_px, dtype=np.float64)
    theta: FloatArray = alpha_rad - np.arctan2(x - cx_px, np.asarray(fx_px, dtype=np.float64))
    return theta


def floor_points_from_pixels(
    xy_px: NDArray[np.floating], calib: CameraCalibration, head: HeadAngles, camera_height_m: float
) -> tuple[FloatArray, FloatArray]:
    """Exact range and bearing, in the robot frame, of the floor point each pixel sees.

    The floor point of normalised pixel (x_n, y_n) lies X = h cot(beta + phi) ahead along the camera
    heading (:func:`distance_from_phi` with phi = atan(y_n)) and Y = -x_n h / (sin beta + y_n cos beta)
    to its left; the range is hypot(X, Y). The ray's horizontal heading is that of a level camera
    with focal length cos beta - y_n sin beta, so the bearing is :func:`bearing_from_column` of x_n
    with that focal length (for beta = 0 exactly the paper's equation). The camera centre is
    assumed above the robot's origin (the pan axis).

    Args:
        xy_px: (N, 2) pixel coordinates, x right, y down (sub-pixel allowed).
        calib: intrinsics (distortion removed first).
        head: pan alpha (left +) and tilt beta (down +), radians.
        camera_height_m: h, metres.

    Returns:
        ranges_m: (N,) horizontal distance from the robot, metres; inf at or above the horizon.
        bearings_rad: (N,) CCW bearings, pan plus an offset in [-pi, pi] (not wrapped).

    Raises:
        ShapeError: ``xy_px`` is not (N, 2).
    """
    if np.ndim(xy_px) != 2 or np.shape(xy_px)[1] != 2:
        msg = f"floor_points_from_pixels: xy_px must be (N, 2) pixels, got shape {np.shape(xy_px)}"
        raise ShapeError(msg)
    xy_n = normalised_from_pixels(xy_px, calib)
    x_n, y_n = xy_n[:, 0], xy_n[:, 1]
    beta, h = head.tilt_rad, camera_height_m
    forward = distance_from_phi(phi_from_row(y_n, 0.0, 1.0), beta, h)
    below = np.isfinite(forward)
    with np.errstate(divide="ignore", invalid="ignore"):
        left = np.where(below, -x_n * h / (math.sin(beta) + y_n * math.cos(beta)), 0.0)
    ranges: FloatArray = np.where(below, np.hypot(np.where(below, forward, 0.0), left), np.inf)
    focal = math.cos(beta) - y_n * math.sin(beta)
    bearings = bearing_from_column(x_n, 0.0, focal, head.pan_rad)
    return ranges, bearings


def grid_step_rad(params: HorizonParams) -> float:
    """The plot grid's bearing step: the step nearest ``bearing_step_rad`` dividing 2 pi."""
    if not (math.isfinite(params.bearing_step_rad) and 0.0 < params.bearing_step_rad <= math.pi):
        msg = f"HorizonParams.bearing_step_rad must lie in (0, pi], got {params.bearing_step_rad}"
        raise ConfigError(msg)
    return 2.0 * math.pi / round(2.0 * math.pi / params.bearing_step_rad)


def _grid_from_samples(angles_rad: FloatArray, ranges_m: FloatArray, step_rad: float) -> tuple[int, FloatArray]:
    """Samples onto the grid ``k * step`` over their span: (first k, (M,) ranges).

    A bin takes the minimum range of the samples rounding into it (an obstacle seen in any column of
    the bin is there); a bin no sample falls into takes the sample nearest in bearing.
    """
    k = np.rint(angles_rad / step_rad).astype(np.int64)
    k0 = int(k.min())
    values = np.full(int(k.max()) - k0 + 1, np.inf)
    with np.errstate(invalid="ignore"):  # NaN (unknown) samples propagate into their bin
        np.minimum.at(values, k - k0, ranges_m)
    empty = np.nonzero(np.bincount(k - k0, minlength=values.size) == 0)[0]
    if empty.size:
        order = np.argsort(angles_rad, kind="stable")
        sorted_angles = angles_rad[order]
        centre = (empty + k0) * step_rad
        hi = np.clip(np.searchsorted(sorted_angles, centre), 1, sorted_angles.size - 1)
        nearer_lo = (centre - sorted_angles[hi - 1]) <= (sorted_angles[hi] - centre)
        values[empty] = ranges_m[order[np.where(nearer_lo, hi - 1, hi)]]
    return k0, values


def _plot(k0: int, values: FloatArray, step_rad: float, range_max_m: float) -> PolarRange:
    """The plot of grid bins from index k0, shifted by whole turns so angle_min lies in [-pi, pi)."""
    cells = round(2.0 * math.pi / step_rad)
    capped = np.where(np.isfinite(values) & (values > range_max_m), np.inf, values)
    angle_min = ((k0 + cells // 2) % cells - cells // 2) * step_rad
    return PolarRange(angle_min, step_rad, capped.astype(np.float32), range_max_m)


def _boundary_pixels(mask: NDArray[np.bool_]) -> tuple[NDArray[np.int64], NDArray[np.float64]]:
    """Per column: floor run length from the bottom row and the y of the run's upper edge."""
    height = mask.shape[0]
    blocked = ~mask[::-1]
    run = np.where(blocked.any(axis=0), blocked.argmax(axis=0), height).astype(np.int64)
    edge_y = (height - run) - 0.5  # upper edge of the topmost floor pixel (bottom edge if none)
    return run, edge_y


def polar_from_mask(
    mask: NDArray[np.bool_], calib: CameraCalibration, head: HeadAngles, camera_height_m: float, params: HorizonParams
) -> PolarRange:
    """The polar range plot d(theta) of one floor mask, [S08] Sect. II-B and Fig. 1(f).

    Per image column the boundary pixel is the topmost pixel of the floor run that starts at the
    bottom row (walking up while floor); its range is that of the pixel's upper edge (y - 0.5), so
    the boundary sits between floor and non-floor. A run reaching row 0 or the horizon means free
    as far as seen (inf); a column whose bottom pixel is not floor is blocked in front (0.0). Each
    column's bearing is that of the edge used (tilted, a column is no constant bearing). They are
    resampled onto the plot grid: a bin takes the minimum range of the columns rounding into it, an
    empty bin the column nearest in bearing. Finite ranges beyond ``params.range_max_m`` become inf.

    Args:
        mask: (H, W) bool, True on floor pixels; H, W the calibration's image size.
        calib: intrinsics of the image.
        head: pan alpha (left +) and tilt beta (down +) at capture, radians.
        camera_height_m: h, metres.
        params: grid step and range limit.

    Returns:
        The plot over the bearings the columns see, ascending, ``range_max_m = params.range_max_m``.

    Raises:
        ShapeError: ``mask`` is not 2-D or does not match the calibration's size.
    """
    if np.ndim(mask) != 2 or np.shape(mask) != (calib.height_px, calib.width_px):
        size = (calib.height_px, calib.width_px)
        msg = f"polar_from_mask: mask must be (H, W) = {size} like the calibration, got {np.shape(mask)}"
        raise ShapeError(msg)
    floor = np.asarray(mask, dtype=bool)
    run, edge_y = _boundary_pixels(floor)
    columns = np.arange(floor.shape[1], dtype=np.float64)
    ranges, bearings = floor_points_from_pixels(np.stack([columns, edge_y], axis=1), calib, head, camera_height_m)
    ranges = np.where(run == 0, 0.0, np.where(run == floor.shape[0], np.inf, ranges))
    step = grid_step_rad(params)
    k0, values = _grid_from_samples(bearings, ranges, step)
    return _plot(k0, values, step, params.range_max_m)


def _seen_span(seen: NDArray[np.bool_]) -> tuple[int, int]:
    """First grid index and length of the shortest circular arc holding every seen cell."""
    cells = seen.size
    if seen.all():
        return -(cells // 2), cells
    anchor = int(np.argmax(seen))
    rolled = np.roll(~seen, -anchor)  # rolled[0] is seen, so no unseen run wraps around
    edges = np.diff(np.concatenate([[0], rolled.astype(np.int8), [0]]))
    starts, stops = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    longest = int(np.argmax(stops - starts))
    gap = int(stops[longest] - starts[longest])
    return (anchor + int(stops[longest])) % cells, cells - gap


def merge_polar(plots: Sequence[PolarRange], params: HorizonParams) -> PolarRange:
    """One plot over the union of several plots' bearings (the pans of one stop).

    Every plot is resampled onto the plot grid (as in :func:`polar_from_mask`); where plots overlap
    the minimum range wins (an obstacle seen in either view is there). Bearings inside the union's
    span that no plot saw are NaN (unknown): neither free nor blocked. The span is the shortest
    circular arc covering every seen bearing, so views across the back (+-pi) join up; its
    ``angle_min_rad`` lies in [-pi, pi) and later angles may pass +pi. When the views cover the
    full circle the plot runs from -pi over ``2 pi / step`` bins.

    Args:
        plots: plots in the robot frame of one pose; NaN ranges in them count as unseen.
        params: grid step and range limit (``range_max_m`` of the result).

    Returns:
        The merged plot.

    Raises:
        ShapeError: no plots, or none has a known range.
    """
    step = grid_step_rad(params)
    cells = round(2.0 * math.pi / step)
    merged = np.full(cells, np.nan)
    seen = np.zeros(cells, dtype=bool)
    for plot in plots:
        if len(plot.ranges_m) == 0:
            continue
        k0, values = _grid_from_samples(plot.angles_rad, plot.ranges_m.astype(np.float64), step)
        index = (k0 + np.arange(values.size)) % cells
        known = ~np.isnan(values)
        np.fmin.at(merged, index[known], values[known])
        seen[index[known]] = True
    if not seen.any():
        msg = f"merge_polar: none of the {len(plots)} plots has a known range; pass at least one seen plot"
        raise ShapeError(msg)
    start, length = _seen_span(seen)
    ranges = _fill_gaps(merged[(start + np.arange(length)) % cells], round(params.max_gap_fill_rad / step))
    return _plot(start, ranges, step, params.range_max_m)


def _fill_gaps(ranges: NDArray[np.float64], max_bins: int) -> NDArray[np.float64]:
    """Close runs of at most ``max_bins`` unknown bins between two known ones with the nearer of
    the two ranges (the seams between abutting pan images; a wider gap stays unknown)."""
    out = ranges.copy()
    unknown = np.isnan(out)
    i, n = 0, out.size
    while i < n:
        if not unknown[i]:
            i += 1
            continue
        j = i
        while j < n and unknown[j]:
            j += 1
        if i > 0 and j < n and j - i <= max_bins:
            out[i:j] = min(out[i - 1], out[j])
        i = j
    return out


__all__ = [
    "phi_from_row",
    "distance_from_phi",
    "bearing_from_column",
    "normalised_from_pixels",
    "floor_points_from_pixels",
    "grid_step_rad",
    "polar_from_mask",
    "merge_polar",
]
