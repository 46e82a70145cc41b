"""Floor or not, from motion: the ground plane's parallax between two floor views.

[S08] II-A finds the floor by colour and texture, so its adaptive histogram cannot tell a floor
of a new material (a corridor's vinyl after its oak, a rug) from a wall: it rejects both, and an
explorer stops at the material's edge. Geometry can tell them apart. Two floor views taken some
way apart (consecutive stops; odometry gives the motion) see the region beyond the floor
boundary; mapped through the *ground plane* (every pixel's ray meets the floor), the earlier view
matches the current one where the scene lies on the floor and not where it stands up.

Each textured pixel is scored by local normalised cross-correlation (NCC) of the current view with
the earlier one warped under three hypotheses: the ground plane; a vertical plane facing the camera
through the column's floor boundary (what an obstacle at the boundary would be); and the plane at
infinity (no parallax: what far or periodic texture matches anyway). A pixel is *on the ground*
when the ground plane fits well and beats both others by a margin, *off* when the ground plane
fits badly and one of those, or a vertical plane at one of a few distances (``off_sweep_m``: a
near obstacle's face), fits better by the margin. The odometry's heading error (a turn slips a
degree or two, several pixels) is taken out first: the heading offset whose ground warp best
aligns the floor already known is used. Texture running along a pixel's epipolar line (lines
parallel to the motion) matches every hypothesis alike and does not count as textured.

:func:`new_floor_region` then asks whether the region just beyond the floor boundary is floor:
enough cells of on-pixels spread over it, few off ones. It only ever *adds* floor, as one region
whose colours the caller learns (:func:`imgnav.perception.floor_model.learn_floor_region`).

Geometry: robot frame x forward, y left, z up, origin on the floor below the camera centre; the
camera at height h, tilted down by beta, panned left by alpha. Pixels become rays through
:func:`imgnav.session.calibration.normalised_from_pixels` and back through
:func:`~imgnav.session.calibration.pixels_from_normalised` (lens distortion handled there). That ray
geometry is in :mod:`imgnav.perception.parallax_geometry` (re-exported here), the warps and
correlations in :mod:`imgnav.perception.parallax_match`; this module holds the evidence and the
decisions made from it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import ParallaxParams
from imgnav.perception.parallax_geometry import (
    FloatArray,
    Mask,
    boundary_ranges,
    pixel_ranges,
    project_points,
    view_rays,
)
from imgnav.perception.parallax_match import (
    _across_epipolar,
    _best_heading,
    _cell_counts,
    _grey,
    _local_std,
    _tolerant_ncc,
    _warp,
)
from imgnav.session import CameraCalibration, HeadAngles, Pose2D

_FAR_M = 1000.0  # "infinity" for the no-parallax hypothesis


@dataclass(frozen=True, slots=True, eq=False)
class GroundEvidence:
    """Per pixel of the current view: on the ground, off it, textured enough to say (across its epipolar
    line), textured at all, its floor point's ground range (:func:`pixel_ranges`); and the heading fix."""

    on: Mask
    off: Mask
    textured: Mask
    busy: Mask  # any texture at all, whichever way it runs
    ranges: FloatArray
    heading_correction_rad: float


def view_turn_rad(before: Pose2D, head_before: HeadAngles, now: Pose2D, head_now: HeadAngles) -> float:
    """How far the second view's heading (robot yaw + pan) is turned from the first's, in (-pi, pi]."""
    return math.remainder(now.yaw_rad + head_now.pan_rad - before.yaw_rad - head_before.pan_rad, math.tau)


def usable_pair(before: Pose2D, head_before: HeadAngles, now: Pose2D, head_now: HeadAngles,
                params: ParallaxParams) -> bool:  # fmt: skip
    """Whether two views are far enough apart for parallax, near enough to overlap and face alike."""
    baseline = math.hypot(now.x_m - before.x_m, now.y_m - before.y_m)
    turn = view_turn_rad(before, head_before, now, head_now)
    return params.min_baseline_m <= baseline <= params.max_baseline_m and abs(turn) <= params.max_view_turn_rad


def ground_evidence(image_now: NDArray[np.uint8], image_before: NDArray[np.uint8], calib: CameraCalibration,
                    head_now: HeadAngles, head_before: HeadAngles, motion: Pose2D, camera_height_m: float,
                    floor_mask: Mask, params: ParallaxParams) -> GroundEvidence:  # fmt: skip
    """Score every pixel of the current view: does the earlier view see it where the ground plane says?

    Args:
        image_now, image_before: (H, W, 3) uint8 views of the same calibration.
        calib: their intrinsics.
        head_now, head_before: their pan and tilt.
        motion: the current robot pose in the earlier one's frame (``now.relative_to(before)``).
        camera_height_m: h, metres.
        floor_mask: (H, W) the current view's floor by colour: aligns the heading, and its per-column
            boundary places the wall hypothesis.
        params: thresholds.

    Returns:
        On / off / textured masks and the heading correction used.
    """
    shape = (calib.height_px, calib.width_px)
    now = _grey(image_now, params.blur_sigma_px)
    before = _grey(image_before, params.blur_sigma_px)
    rays = view_rays(calib, head_now)
    ranges = pixel_ranges(calib, head_now, camera_height_m)
    below = np.isfinite(ranges).ravel()
    ground = rays * np.where(below, camera_height_m / np.maximum(-rays[:, 2], 1e-3), _FAR_M)[:, None]
    ground[:, 2] = np.where(below, 0.0, ground[:, 2] + camera_height_m)
    std = _local_std(now, params.window_px)
    align = floor_mask & (std >= params.strong_std)
    correction = _best_heading(now, before, ground, motion, calib, head_before, camera_height_m, align, params)
    moved = Pose2D(motion.x_m, motion.y_m, motion.yaw_rad + correction)
    warp_ground = _warp(before, ground, moved, calib, head_before, camera_height_m, shape)
    far = rays * _FAR_M
    far[:, 2] += camera_height_m
    warp_far = _warp(before, far, moved, calib, head_before, camera_height_m, shape)
    _, boundary = boundary_ranges(floor_mask, ranges)
    wall_range = np.broadcast_to(np.where(boundary > 0.0, boundary, np.inf)[None, :], shape).ravel()
    horizontal = np.maximum(np.hypot(rays[:, 0], rays[:, 1]), 1e-6)
    wall = rays * np.where(np.isfinite(wall_range), wall_range / horizontal, _FAR_M)[:, None]
    wall[:, 2] += camera_height_m
    warp_wall = _warp(before, wall, moved, calib, head_before, camera_height_m, shape)
    k = params.window_px
    valid = (warp_ground >= 0.0) & (warp_far >= 0.0) & below.reshape(shape)
    valid = cv2.erode(valid.astype(np.uint8), np.ones((k + 2, k + 2), np.uint8)) > 0  # whole windows only
    t = params.shift_px
    ncc_ground = _tolerant_ncc(now, warp_ground, k, t)
    ncc_wall = np.where(warp_wall >= 0.0, _tolerant_ncc(now, warp_wall, k, t), -1.0)
    rival = np.maximum(_tolerant_ncc(now, warp_far, k, t), ncc_wall)
    informative = _across_epipolar(now, calib, head_now, moved, camera_height_m, k) >= params.min_epipolar_share
    busy = valid & (std >= params.min_std)
    textured = busy & informative
    on = textured & (ncc_ground >= params.on_ncc) & (ncc_ground >= rival + params.on_margin)
    for distance in params.off_sweep_m:  # vertical planes facing the camera: a near obstacle fits one of them
        sweep = rays * (distance / horizontal)[:, None]
        sweep[:, 2] += camera_height_m
        warp_sweep = _warp(before, sweep, moved, calib, head_before, camera_height_m, shape)
        rival = np.maximum(rival, np.where(warp_sweep >= 0.0, _tolerant_ncc(now, warp_sweep, k, t), -1.0))
    off = valid & (std >= params.strong_std) & (ncc_ground < params.off_ncc) & (rival >= ncc_ground + params.on_margin)
    off &= cv2.blur(off.astype(np.float32), (5, 5)) >= 0.3  # clustered: a lone misfit is noise
    return GroundEvidence(on=on, off=off, textured=textured, busy=busy, ranges=ranges,
                          heading_correction_rad=correction)


def new_floor_region(floor_mask: Mask, evidence: GroundEvidence, params: ParallaxParams) -> Mask | None:
    """The region beyond the floor boundary when the parallax says it is floor too, else None.

    The region: per column, the pixels above the floor run from ``region_gap_m`` beyond its boundary
    out to ``region_max_range_m`` (ground ranges). It is floor when at least ``min_cells`` cells of
    ``cell_px`` hold ``cell_min_pixels`` on-pixels, off cells are at most ``max_off_cells_ratio`` of
    them and off pixels at most ``max_off_ratio`` of the on pixels.
    """
    shape, ranges = floor_mask.shape, evidence.ranges
    tops, boundary = boundary_ranges(floor_mask, ranges)
    rows = np.arange(shape[0])[:, None]
    region = (
        (rows < tops[None, :])
        & (tops < shape[0])[None, :]
        & (ranges >= (boundary + params.region_gap_m)[None, :])
        & (ranges <= params.region_max_range_m)
        & ~floor_mask
    )
    on, off = evidence.on & region, evidence.off & region
    on_cells = int((_cell_counts(on, params.cell_px) >= params.cell_min_pixels).sum())
    off_cells = int((_cell_counts(off, params.cell_px) >= params.cell_min_pixels).sum())
    n_on, n_off = int(on.sum()), int(off.sum())
    if on_cells < params.min_cells or off_cells > params.max_off_cells_ratio * on_cells:
        return None
    return region if n_off <= params.max_off_ratio * n_on else None


def obstacle_point(evidence: GroundEvidence, calib: CameraCalibration, head: HeadAngles, camera_height_m: float,
                   bearing_rad: float, half_width_m: float, reach_m: float, params: ParallaxParams,
                   bare_blocks: bool = True) -> tuple[float, float] | None:  # fmt: skip
    """The nearest obstacle the parallax shows in a drive's band, whatever the colours say, or None.

    The band: robot-frame floor points ahead along ``bearing_rad``, at most ``half_width_m`` to either
    side and ``reach_m`` along. An off-the-ground pixel counts when its
    column (``obstacle_column_px`` wide) shows little ground beyond it (at most
    ``obstacle_beyond_on_ratio`` on-pixels per off-pixel above it: an obstacle hides what lies behind
    it; a misfit on a floor line has floor beyond it) and lies in one of at least
    ``obstacle_min_cells`` cells holding ``obstacle_cell_min_pixels`` such pixels. Its ray meets the
    floor beyond the obstacle: each pixel's point is taken ``obstacle_height_m`` high, at (h - z) / h of
    its floor range (higher points lie nearer still, and only low ones matter to the band anyway).
    A band with fewer than ``obstacle_min_textured_px`` pixels of any texture cannot be judged (a plain wall
    close up fills the view, its foot below the image): it is blocked at the robot, (0, 0), unless
    not ``bare_blocks`` (a steep view of a plain floor is as bare; a level view shows the wall's foot).

    Returns:
        (x, y) robot frame, metres, of the nearest such point along the bearing; None when there is none.
    """
    shape = evidence.on.shape
    rays = view_rays(calib, head)
    below = rays[:, 2] < -1e-6
    shrink = max(camera_height_m - params.obstacle_height_m, 0.0) / camera_height_m
    scale = np.where(below, shrink * camera_height_m / np.maximum(-rays[:, 2], 1e-6), 0.0)
    gx, gy = rays[:, 0] * scale, rays[:, 1] * scale
    c, s = math.cos(bearing_rad), math.sin(bearing_rad)
    along, across = (gx * c + gy * s).reshape(shape), np.abs(-gx * s + gy * c).reshape(shape)
    band = below.reshape(shape) & (along > 0.0) & (along <= reach_m) & (across <= half_width_m)
    kernel = np.ones((1, params.obstacle_column_px), np.float32)
    on_cols = cv2.filter2D(evidence.on.astype(np.float32), -1, kernel, borderType=cv2.BORDER_CONSTANT)
    off_cols = cv2.filter2D(evidence.off.astype(np.float32), -1, kernel, borderType=cv2.BORDER_CONSTANT)
    hidden = np.cumsum(on_cols, axis=0) <= params.obstacle_beyond_on_ratio * np.cumsum(off_cols, axis=0)
    if bare_blocks and int((evidence.busy & band).sum()) < params.obstacle_min_textured_px:
        return 0.0, 0.0  # too bare to judge (a plain wall filling the view): blocked at the robot
    off = evidence.off & band & hidden
    cell = params.cell_px
    counts = _cell_counts(off, cell)
    full = counts >= params.obstacle_cell_min_pixels
    if int(full.sum()) < params.obstacle_min_cells:
        return None
    kept = np.zeros(shape, dtype=bool)
    kept[: full.shape[0] * cell, : full.shape[1] * cell] = np.kron(full, np.ones((cell, cell), dtype=bool))
    kept &= off
    index = int(np.argmin(np.where(kept, along, np.inf)))
    return float(gx[index]), float(gy[index])


__all__ = [
    "GroundEvidence",
    "boundary_ranges",
    "ground_evidence",
    "pixel_ranges",
    "new_floor_region",
    "obstacle_point",
    "project_points",
    "usable_pair",
    "view_turn_rad",
    "view_rays",
]
