"""The image matching of the ground-plane parallax: warps, windowed correlation and texture direction.

Holds the image-level steps :func:`imgnav.perception.parallax.ground_evidence` scores pixels with:
the earlier view resampled under a hypothesis of where each current pixel's point lies
(``_warp``), the heading offset whose ground warp best aligns the known floor (``_best_heading``),
the share of a window's gradient across its epipolar line (``_across_epipolar``), greying and
blurring, windowed standard deviation and normalised cross-correlation (plain and tolerant of a
pixel or two of slack), and per-cell pixel counts of a mask.
"""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import ParallaxParams
from imgnav.perception.parallax_geometry import FloatArray, Mask, project_points
from imgnav.session import CameraCalibration, HeadAngles, Pose2D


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

