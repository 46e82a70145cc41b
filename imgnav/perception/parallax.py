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
:func:`~imgnav.session.calibration.pixels_from_normalised` (lens distortion handled there).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import ParallaxParams
from imgnav.perception.horizon import floor_points_from_pixels
from imgnav.session import CameraCalibration, HeadAngles, Pose2D
from imgnav.session.calibration import normalised_from_pixels, pixels_from_normalised

FloatArray = NDArray[np.float64]
Mask = NDArray[np.bool_]
_FAR_M = 1000.0  # "infinity" for the no-parallax hypothesis


def view_rays(calib: CameraCalibration, head: HeadAngles) -> FloatArray:
    """(H*W, 3) ray directions (robot frame, not unit) of every pixel of a view at ``head``, row-major."""
    ys, xs = np.mgrid[0 : calib.height_px, 0 : calib.width_px]
    xy = normalised_from_pixels(np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float64), calib)
    xn, yn = xy[:, 0], xy[:, 1]
    beta, alpha = head.tilt_rad, head.pan_rad
    forward = math.cos(beta) - yn * math.sin(beta)  # along the camera's heading, horizontal
    left = -xn
    up = -(math.sin(beta) + yn * math.cos(beta))
    c, s = math.cos(alpha), math.sin(alpha)
    return np.stack([forward * c - left * s, forward * s + left * c, up], axis=1)


def project_points(points: FloatArray, calib: CameraCalibration, head: HeadAngles,
                   camera_height_m: float) -> tuple[FloatArray, NDArray[np.bool_]]:  # fmt: skip
    """Pixels (N, 2) of robot-frame points (N, 3), and which lie in front of the camera."""
    alpha, beta = head.pan_rad, head.tilt_rad
    x, y, z = points[:, 0], points[:, 1], points[:, 2]
    forward = x * math.cos(alpha) + y * math.sin(alpha)
    left = -x * math.sin(alpha) + y * math.cos(alpha)
    below = camera_height_m - z
    depth = forward * math.cos(beta) + below * math.sin(beta)
    ahead = depth > 1e-6
    depth = np.where(ahead, depth, 1.0)
    xn = -left / depth
    yn = (below * math.cos(beta) - forward * math.sin(beta)) / depth
    return pixels_from_normalised(np.stack([xn, yn], axis=1), calib), ahead


def pixel_ranges(calib: CameraCalibration, head: HeadAngles, camera_height_m: float) -> FloatArray:
    """(H, W) ground range of every pixel's floor point ([S08] II-B, :func:`floor_points_from_pixels`); inf above
    the horizon."""
    ys, xs = np.mgrid[0 : calib.height_px, 0 : calib.width_px]
    pixels = np.stack([xs.ravel(), ys.ravel()], axis=1).astype(np.float64)
    ranges, _ = floor_points_from_pixels(pixels, calib, head, camera_height_m)
    return ranges.reshape(calib.height_px, calib.width_px)


def boundary_ranges(mask: Mask, ranges: FloatArray) -> tuple[NDArray[np.intp], FloatArray]:
    """Per column: the top row of the floor run from the bottom row, and the ground range of that row.

    Args:
        mask: (H, W) floor mask.
        ranges: (H, W) ground range of every pixel (:func:`pixel_ranges`).

    Returns:
        (W,) first floor row of the run (H when the bottom pixel is not floor) and (W,) its range
        (0 when the bottom pixel is not floor, inf when the run reaches the horizon).
    """
    h, w = mask.shape
    not_floor = ~mask[::-1]
    run = np.where(not_floor.any(axis=0), not_floor.argmax(axis=0), h)
    tops = (h - run).astype(np.intp)
    rng = np.where(tops < h, ranges[np.clip(tops, 0, h - 1), np.arange(w)], 0.0)
    return tops, rng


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
    align = floor_mask & (std >= params.align_min_std)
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
    off = valid & (std >= params.off_min_std) & (ncc_ground < params.off_ncc) & (rival >= ncc_ground + params.on_margin)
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


def _across_epipolar(now: NDArray[np.float32], calib: CameraCalibration, head_now: HeadAngles, motion: Pose2D,
                     camera_height_m: float, k: int) -> NDArray[np.float32]:  # fmt: skip
    """Per pixel, the share of the window's gradient energy along its epipolar line (0..1).

    Every hypothesis moves a pixel along its epipolar line (towards or away from the epipole, the
    image of the earlier camera centre), so texture that runs along that line (a wall's horizontal
    joints while driving along the wall: they vanish at the epipole) matches all of them alike and
    says nothing; only gradient across the line (along the line's direction) tells them apart.
    """
    c, s = math.cos(motion.yaw_rad), math.sin(motion.yaw_rad)
    back = (-(c * motion.x_m + s * motion.y_m), -(-s * motion.x_m + c * motion.y_m))  # earlier centre, now frame
    alpha, beta = head_now.pan_rad, head_now.tilt_rad
    forward = back[0] * math.cos(alpha) + back[1] * math.sin(alpha)
    left = -back[0] * math.sin(alpha) + back[1] * math.cos(alpha)
    cam = np.array([-left, -forward * math.sin(beta), forward * math.cos(beta)])  # x right, y down, z ahead
    epipole = calib.K @ cam  # homogeneous: finite or not, the epipolar line through p runs to it
    ys, xs = np.mgrid[0 : now.shape[0], 0 : now.shape[1]].astype(np.float32)
    dx, dy = epipole[0] - epipole[2] * xs, epipole[1] - epipole[2] * ys
    norm = np.maximum(np.hypot(dx, dy), 1e-6)
    gx, gy = cv2.Sobel(now, cv2.CV_32F, 1, 0, ksize=3), cv2.Sobel(now, cv2.CV_32F, 0, 1, ksize=3)
    along = cv2.blur(((gx * dx + gy * dy) / norm) ** 2, (k, k))
    total = cv2.blur(gx * gx + gy * gy, (k, k))
    out: NDArray[np.float32] = along / np.maximum(total, 1e-6)
    return out


def _best_heading(now: NDArray[np.float32], before: NDArray[np.float32], ground: FloatArray, motion: Pose2D,
                  calib: CameraCalibration, head_before: HeadAngles, camera_height_m: float, align: Mask,
                  params: ParallaxParams) -> float:  # fmt: skip
    """The heading offset (in ``+-heading_search_rad``) whose ground warp best matches the known floor."""
    if align.sum() < 200 or params.heading_search_rad <= 0.0:
        return 0.0
    steps = round(params.heading_search_rad / params.heading_step_rad)
    best, best_score = 0.0, -math.inf
    shape = now.shape
    for offset in np.arange(-steps, steps + 1) * params.heading_step_rad:
        moved = Pose2D(motion.x_m, motion.y_m, motion.yaw_rad + float(offset))
        warped = _warp(before, ground, moved, calib, head_before, camera_height_m, shape)
        ncc = _local_ncc(now, warped, params.window_px)
        use = align & (warped >= 0.0)
        score = float(ncc[use].mean()) if use.sum() >= 200 else -math.inf
        if score > best_score:
            best, best_score = float(offset), score
    return best


def _warp(before: NDArray[np.float32], points_now: FloatArray, motion: Pose2D, calib: CameraCalibration,
          head_before: HeadAngles, camera_height_m: float, shape: tuple[int, int]) -> NDArray[np.float32]:  # fmt: skip
    """The earlier view resampled at where it saw each current pixel's point; -1 where it did not."""
    c, s = math.cos(motion.yaw_rad), math.sin(motion.yaw_rad)
    moved = points_now.copy()
    moved[:, 0] = c * points_now[:, 0] - s * points_now[:, 1] + motion.x_m
    moved[:, 1] = s * points_now[:, 0] + c * points_now[:, 1] + motion.y_m
    pixels, ahead = project_points(moved, calib, head_before, camera_height_m)
    map_x = np.where(ahead, pixels[:, 0], -1e4).reshape(shape).astype(np.float32)
    map_y = np.where(ahead, pixels[:, 1], -1e4).reshape(shape).astype(np.float32)
    out = cv2.remap(before, map_x, map_y, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT, borderValue=-1.0)
    return np.asarray(out, dtype=np.float32)


def _grey(image: NDArray[np.uint8], sigma: float) -> NDArray[np.float32]:
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY).astype(np.float32)
    return np.asarray(cv2.GaussianBlur(grey, (0, 0), sigma) if sigma > 0 else grey, dtype=np.float32)


def _local_std(a: NDArray[np.float32], k: int) -> NDArray[np.float32]:
    mean = cv2.blur(a, (k, k))
    return np.sqrt(np.maximum(cv2.blur(a * a, (k, k)) - mean * mean, 0.0))


def _local_ncc(a: NDArray[np.float32], b: NDArray[np.float32], k: int) -> NDArray[np.float32]:
    """Windowed NCC of ``a`` and ``b`` (``b``'s missing pixels, -1, taken from ``a``: the valid mask drops them)."""
    b = np.where(b >= 0.0, b, a)
    ma, mb = cv2.blur(a, (k, k)), cv2.blur(b, (k, k))
    va = cv2.blur(a * a, (k, k)) - ma * ma
    vb = cv2.blur(b * b, (k, k)) - mb * mb
    cov = cv2.blur(a * b, (k, k)) - ma * mb
    out: NDArray[np.float32] = cov / np.sqrt(np.maximum(va * vb, 1e-6))
    return out


def _tolerant_ncc(a: NDArray[np.float32], b: NDArray[np.float32], k: int, shift: int) -> NDArray[np.float32]:
    """:func:`_local_ncc`, the best over ``b`` shifted by up to ``shift`` pixels along x or y (odometry slack)."""
    best = _local_ncc(a, b, k)
    for dx, dy in ((shift, 0), (-shift, 0), (0, shift), (0, -shift)) if shift > 0 else ():
        moved = np.roll(b, (dy, dx), axis=(0, 1))
        best = np.maximum(best, _local_ncc(a, moved, k))
    return best


def _cell_counts(mask: Mask, cell: int) -> NDArray[np.intp]:
    h, w = (mask.shape[0] // cell) * cell, (mask.shape[1] // cell) * cell
    out: NDArray[np.intp] = mask[:h, :w].reshape(h // cell, cell, w // cell, cell).sum(axis=(1, 3))
    return out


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
