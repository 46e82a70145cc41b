"""Camera intrinsics and the robot profile (camera height, floor-view tilt, pan angles, base)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import StrEnum

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import CalibrationError


class DistortionModel(StrEnum):
    """Lens models, named as ROS ``sensor_msgs/CameraInfo.distortion_model`` names them."""

    NONE = "none"
    PLUMB_BOB = "plumb_bob"  # k1 k2 p1 p2 k3 (OpenCV's default 5 coefficients)
    RATIONAL_POLYNOMIAL = "rational_polynomial"  # 8 coefficients
    EQUIDISTANT = "equidistant"  # fisheye k1..k4 (cv2.fisheye)


@dataclass(frozen=True, slots=True, eq=False)
class CameraCalibration:
    """Pinhole intrinsics with optional lens distortion.

    Attributes:
        width_px, height_px: image size the intrinsics belong to.
        K: (3, 3) float64 camera matrix [[fx, 0, cx], [0, fy, cy], [0, 0, 1]], pixels.
        D: (N,) float64 distortion coefficients of ``distortion_model``; empty for none.
        distortion_model: the lens model of ``D``.
        frame_id: the optical frame's name (ROS ``header.frame_id``).
    """

    width_px: int
    height_px: int
    K: NDArray[np.float64]
    D: NDArray[np.float64]
    distortion_model: DistortionModel = DistortionModel.PLUMB_BOB
    frame_id: str = "camera_optical"

    def __post_init__(self) -> None:
        try:  # accept nested lists; store float64 arrays
            object.__setattr__(self, "K", np.asarray(self.K, dtype=np.float64))
            object.__setattr__(self, "D", np.asarray(self.D, dtype=np.float64).ravel())
        except (TypeError, ValueError) as err:
            msg = f"camera matrix K and distortion D must be numeric arrays: {err}"
            raise CalibrationError(msg) from err
        if self.width_px <= 0 or self.height_px <= 0:
            msg = f"calibration image size must be positive, got {self.width_px}x{self.height_px}"
            raise CalibrationError(msg)
        if np.shape(self.K) != (3, 3) or not np.all(np.isfinite(self.K)):
            msg = f"camera matrix K must be a finite 3x3 matrix, got shape {np.shape(self.K)}"
            raise CalibrationError(msg)
        if self.K[0, 0] <= 0 or self.K[1, 1] <= 0:
            msg = f"focal lengths must be positive, got fx={self.K[0, 0]} fy={self.K[1, 1]}"
            raise CalibrationError(msg)

    @property
    def fx(self) -> float:
        return float(self.K[0, 0])

    @property
    def fy(self) -> float:
        return float(self.K[1, 1])

    @property
    def cx(self) -> float:
        return float(self.K[0, 2])

    @property
    def cy(self) -> float:
        return float(self.K[1, 2])

    @property
    def has_distortion(self) -> bool:
        return self.distortion_model != DistortionModel.NONE and bool(np.any(self.D != 0.0))

    def same_as(self, other: CameraCalibration) -> bool:
        """True when both describe the same camera (used to write CameraInfo only on change)."""
        return (
            self.width_px == other.width_px
            and self.height_px == other.height_px
            and self.distortion_model == other.distortion_model
            and self.frame_id == other.frame_id
            and np.array_equal(self.K, other.K)
            and np.array_equal(self.D, other.D)
        )

    @staticmethod
    def from_fov(width_px: int, height_px: int, hfov_rad: float) -> CameraCalibration:
        """An ideal pinhole with square pixels and the principal point at the image centre."""
        if not 0.0 < hfov_rad < math.pi:
            msg = f"horizontal field of view must lie within (0, 180) degrees, got {math.degrees(hfov_rad):.1f}"
            raise CalibrationError(msg)
        f = (width_px / 2.0) / math.tan(hfov_rad / 2.0)
        K = np.array([[f, 0.0, (width_px - 1) / 2.0], [0.0, f, (height_px - 1) / 2.0], [0.0, 0.0, 1.0]])
        return CameraCalibration(width_px, height_px, K, np.zeros(0), DistortionModel.NONE)


def normalised_from_pixels(xy_px: NDArray[np.floating], calib: CameraCalibration) -> NDArray[np.float64]:
    """(N, 2) undistorted normalised coordinates ((x - c_x)/f_x, (y - c_y)/f_y) of (N, 2) pixels.

    Distorted pixels are undistorted first (``cv2.fisheye`` for the equidistant model). The one
    place pixels become rays: horizons ([S08] II-B) and relative poses ([S08] II-C) both use it.
    """
    pix = np.ascontiguousarray(xy_px, dtype=np.float64).reshape(-1, 2)
    if not calib.has_distortion:
        xy: NDArray[np.float64] = (pix - [calib.cx, calib.cy]) / [calib.fx, calib.fy]
        return xy
    if calib.distortion_model == DistortionModel.EQUIDISTANT:
        und = cv2.fisheye.undistortPoints(pix.reshape(-1, 1, 2), calib.K, calib.D[:4])
    else:
        und = cv2.undistortPoints(pix.reshape(-1, 1, 2), calib.K, calib.D)
    return np.asarray(und, dtype=np.float64).reshape(-1, 2)



def pixels_from_normalised(xy: NDArray[np.floating], calib: CameraCalibration) -> NDArray[np.float64]:
    """(N, 2) pixels of (N, 2) undistorted normalised coordinates: the inverse of :func:`normalised_from_pixels`.

    The lens distortion is applied when the calibration has one (``cv2.fisheye`` for the
    equidistant model).
    """
    pts = np.ascontiguousarray(xy, dtype=np.float64).reshape(-1, 2)
    if not calib.has_distortion:
        out: NDArray[np.float64] = pts * [calib.fx, calib.fy] + [calib.cx, calib.cy]
        return out
    if calib.distortion_model == DistortionModel.EQUIDISTANT:
        dist = cv2.fisheye.distortPoints(pts.reshape(-1, 1, 2), calib.K, calib.D[:4])
    else:
        homogeneous = np.concatenate([pts, np.ones((len(pts), 1))], axis=1)
        zero = np.zeros(3)
        dist, _ = cv2.projectPoints(homogeneous.reshape(-1, 1, 3), zero, zero, calib.K, calib.D)
    return np.asarray(dist, dtype=np.float64).reshape(-1, 2)
