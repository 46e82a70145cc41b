"""The ray geometry of the ground-plane parallax: pixels to robot-frame rays and floor ranges, and back.

Holds what :mod:`imgnav.perception.parallax` needs of a view's geometry: every pixel's ray
(:func:`view_rays`), robot-frame points projected into a view (:func:`project_points`), every
pixel's floor range (:func:`pixel_ranges`) and, per column, where the floor run from the bottom
row ends and how far away that is (:func:`boundary_ranges`). Robot frame x forward, y left, z up,
origin on the floor below the camera centre; the camera at height h, tilted down by beta, panned
left by alpha; lens distortion is handled by :mod:`imgnav.session.calibration`.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from imgnav.perception.horizon import floor_points_from_pixels
from imgnav.session import CameraCalibration, HeadAngles
from imgnav.session.calibration import normalised_from_pixels, pixels_from_normalised

FloatArray = NDArray[np.float64]
Mask = NDArray[np.bool_]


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


__all__ = ["FloatArray", "Mask", "boundary_ranges", "pixel_ranges", "project_points", "view_rays"]
