"""The simulated camera: per-pixel rays of a calibrated pinhole (with its lens distortion)."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.session import CameraCalibration, DistortionModel

DEFAULT_HFOV_RAD = math.radians(50.0)  # the [S08] robot's Flea2 with a 5 mm lens: about 50 deg


@dataclass(frozen=True, slots=True, eq=False)
class RayFan:
    """Pixel rays for one head tilt, in the robot's heading frame (x forward, y left, z up).

    Attributes:
        forward, left, up: (P,) float64 components of each pixel's ray (camera z = 1 scaling).
        azimuth_rad: (P,) relative azimuth atan2(left, forward) of each ray.
        order: (P,) int64 pixel indices sorted by azimuth; ``azimuth_rad[order]`` ascends.
        sorted_azimuth_rad: ``azimuth_rad[order]``.
    """

    forward: NDArray[np.float64]
    left: NDArray[np.float64]
    up: NDArray[np.float64]
    azimuth_rad: NDArray[np.float64]
    order: NDArray[np.int64]
    sorted_azimuth_rad: NDArray[np.float64]


@dataclass(eq=False)
class Camera:
    """A calibrated camera; ray fans are computed once per tilt and kept.

    Attributes:
        calibration: intrinsics (and distortion: rays go through each distorted pixel).
        xy: (P, 2) float64 normalised image coordinates (x right, y down) of every pixel.
    """

    calibration: CameraCalibration
    xy: NDArray[np.float64]
    _fans: dict[float, RayFan] = field(default_factory=dict)

    @staticmethod
    def from_calibration(calibration: CameraCalibration) -> Camera:
        w, h = calibration.width_px, calibration.height_px
        u, v = np.meshgrid(np.arange(w, dtype=np.float64), np.arange(h, dtype=np.float64))
        pix = np.stack([u.ravel(), v.ravel()], axis=1)
        if not calibration.has_distortion:
            xy = (pix - [calibration.cx, calibration.cy]) / [calibration.fx, calibration.fy]
        elif calibration.distortion_model == DistortionModel.EQUIDISTANT:
            xy = np.asarray(cv2.fisheye.undistortPoints(pix.reshape(-1, 1, 2), calibration.K, calibration.D[:4]))
        else:
            xy = np.asarray(cv2.undistortPoints(pix.reshape(-1, 1, 2), calibration.K, calibration.D))
        return Camera(calibration, np.ascontiguousarray(xy.reshape(-1, 2), dtype=np.float64))

    @staticmethod
    def default(width_px: int = 320, height_px: int = 240, hfov_rad: float = DEFAULT_HFOV_RAD) -> Camera:
        return Camera.from_calibration(CameraCalibration.from_fov(width_px, height_px, hfov_rad))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.calibration.height_px, self.calibration.width_px)

    def fan(self, tilt_rad: float) -> RayFan:
        """Rays for a head tilted down by ``tilt_rad``: camera z -> cos b fwd - sin b up, y -> down."""
        key = round(float(tilt_rad), 9)
        fan = self._fans.get(key)
        if fan is None:
            cb, sb = math.cos(tilt_rad), math.sin(tilt_rad)
            xc, yc = self.xy[:, 0], self.xy[:, 1]
            forward = cb - yc * sb
            left = -xc
            up = -yc * cb - sb
            azimuth = np.arctan2(left, forward)
            order = np.argsort(azimuth, kind="stable")
            fan = RayFan(forward, left, up, azimuth, order, azimuth[order])
            self._fans[key] = fan
        return fan
