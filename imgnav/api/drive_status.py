"""What ``imgnav drive``'s live panel shows, and the robot wrapper that reports it.

:class:`Watched` wraps any :class:`~imgnav.robot.Robot` and calls the status callback
after every capture and motion. The wiring of each action sets what the robot does it *for*:
``phase`` ("stop 4", "waypoint 2 of 5 (node 7)") is shown before the last command, and ``nodes``
and ``frontiers_left`` are set by exploration's ``on_stop`` hook.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable
from dataclasses import dataclass

from imgnav.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D


@dataclass(frozen=True, slots=True)
class DriveStatus:
    """What the live panel shows.

    Attributes:
        action: what the robot is doing, for what ("waypoint 2 of 5 (node 7): move +0.40 m").
        odom: the robot's odometry pose.
        frames, motions: captures and motion commands so far.
        elapsed_s: seconds since the run started.
        nodes: nodes in the map (explore: grown so far; goto/home: the loaded map's), None before known.
        frontiers_left: frontiers still open (explore only), None otherwise.
    """

    action: str
    odom: Pose2D
    frames: int
    motions: int
    elapsed_s: float
    nodes: int | None = None
    frontiers_left: int | None = None


OnStatus = Callable[[DriveStatus], None]


class Watched:
    """Reports every capture and motion to the status callback."""

    def __init__(self, robot: Robot, on_status: OnStatus | None) -> None:
        self.robot, self.on_status = robot, on_status
        self.frames = self.motions = self.collisions = 0
        self.travelled_m = 0.0  # odometry distance of the moves
        self.t0 = time.monotonic()
        self.phase = "starting"
        self.nodes: int | None = None
        self.frontiers_left: int | None = None
        self._odom: Pose2D | None = None

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def report(self, what: str, odom: Pose2D | None = None) -> None:
        """Tell the panel: ``phase: what`` at ``odom`` (default: the last pose reported)."""
        self._odom = odom or self._odom
        if self.on_status is not None and self._odom is not None:
            action = f"{self.phase}: {what}" if what else self.phase
            self.on_status(DriveStatus(action, self._odom, self.frames, self.motions, time.monotonic() - self.t0,
                                       self.nodes, self.frontiers_left))  # fmt: skip

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        frame = self.robot.capture(pan_rad, tilt_rad)
        self.frames += 1
        self.report(f"capture pan {pan_rad:+.2f} tilt {tilt_rad:+.2f}", frame.odom or self.robot.odometry())
        return frame

    def move(self, distance_m: float) -> Motion:
        self.motions += 1
        before = self._odom
        motion = self.robot.move(distance_m)
        if before is not None:
            self.travelled_m += math.hypot(motion.odom.x_m - before.x_m, motion.odom.y_m - before.y_m)
        self.collisions += motion.bumped
        self.report(f"move {distance_m:+.2f} m" + (" (bumped)" if motion.bumped else ""), motion.odom)
        return motion

    def turn(self, angle_rad: float) -> Motion:
        self.motions += 1
        motion = self.robot.turn(angle_rad)
        self.report(f"turn {angle_rad:+.2f} rad", motion.odom)
        return motion

    def odometry(self) -> Pose2D:
        return self.robot.odometry()

    def stop(self) -> None:
        self.robot.stop()


__all__ = ["DriveStatus", "OnStatus", "Watched"]
