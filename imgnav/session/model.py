"""Frames, poses and head angles: the records a session is made of."""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.session.calibration import CameraCalibration
from imgnav.session.polar import PolarRange


@dataclass(frozen=True, slots=True)
class Pose2D:
    """A planar pose ``T_world_robot``: position in metres, heading in radians (CCW from +x)."""

    x_m: float
    y_m: float
    yaw_rad: float

    @staticmethod
    def from_quaternion(x_m: float, y_m: float, qz: float, qw: float, qx: float = 0.0, qy: float = 0.0) -> Pose2D:
        """Pose from a position and a unit quaternion, keeping only the rotation about z."""
        yaw = math.atan2(2.0 * (qw * qz + qx * qy), 1.0 - 2.0 * (qy * qy + qz * qz))
        return Pose2D(x_m, y_m, yaw)

    def quaternion(self) -> tuple[float, float, float, float]:
        """The heading as a quaternion ``(x, y, z, w)`` about +z."""
        return (0.0, 0.0, math.sin(self.yaw_rad / 2.0), math.cos(self.yaw_rad / 2.0))

    def relative_to(self, base: Pose2D) -> Pose2D:
        """This pose in the robot frame of ``base`` (x forward, y left, yaw CCW, in (-pi, pi])."""
        dx, dy = self.x_m - base.x_m, self.y_m - base.y_m
        c, s = math.cos(base.yaw_rad), math.sin(base.yaw_rad)
        return Pose2D(c * dx + s * dy, -s * dx + c * dy, math.remainder(self.yaw_rad - base.yaw_rad, math.tau))


@dataclass(frozen=True, slots=True)
class HeadAngles:
    """Pan-tilt head angles in radians: pan alpha (left positive), tilt beta (down positive)."""

    pan_rad: float
    tilt_rad: float


@dataclass(frozen=True, slots=True, eq=False)
class GroundTruth:
    """What only a simulator or a survey knows; read by evaluation, never by a stage.

    Attributes:
        pose: true ``T_world_robot``.
        floor_mask: (H, W) bool, True where the pixel sees floor.
        depth_m: (H, W) float32 metres along the optical axis, ``inf`` where nothing is hit.
        ranges: the true polar range d(theta) over the camera's field of view (robot frame).
    """

    pose: Pose2D | None = None
    floor_mask: NDArray[np.bool_] | None = None
    depth_m: NDArray[np.float32] | None = None
    ranges: PolarRange | None = None


@dataclass(frozen=True, slots=True, eq=False)
class Frame:
    """One camera image and what the robot knew when it was taken.

    Attributes:
        frame_id: stable name of the frame (an imported file's stem, else its index ``000042``);
            every later result names the frame id it came from.
        stamp_ns: capture time, nanoseconds since the Unix epoch.
        image: (H, W, 3) uint8 BGR.
        calibration: the camera's intrinsics, when the log has them.
        head: pan/tilt at capture time, when the log has them.
        odom: odometry pose ``T_odom_robot``, when the log has it.
        truth: ground truth, kept apart from what the robot knew.
    """

    frame_id: str
    stamp_ns: int
    image: NDArray[np.uint8]
    calibration: CameraCalibration | None = None
    head: HeadAngles | None = None
    odom: Pose2D | None = None
    truth: GroundTruth | None = field(default=None)

    def __post_init__(self) -> None:
        img: object = self.image  # callers outside typed code pass anything
        if not isinstance(img, np.ndarray):
            msg = f"Frame.image must be a numpy array, got {type(img).__name__} (frame {self.frame_id})"
            raise ShapeError(msg)
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            msg = f"Frame.image must be (H, W, 3) uint8 BGR, got {img.shape} {img.dtype} (frame {self.frame_id})"
            raise ShapeError(msg)
