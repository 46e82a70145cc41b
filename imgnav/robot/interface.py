"""The robot interface every control loop talks to.

Two implementations share :class:`Robot`: the simulator in process (``imgnav.sim.sim_robot``) and
the serial driver plus a camera source (``imgnav.adapters.serial_robot``), which talks to real
hardware or to ``imgnav sim serve``. A loop never knows which one it has.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

from imgnav.session import CameraCalibration, Frame, Pose2D


@dataclass(frozen=True, slots=True)
class Motion:
    """What a motion command did, as the robot reports it."""

    odom: Pose2D  # odometry after the motion
    bumped: bool  # the bump sensor fired (the motion stopped early)


class Robot(Protocol):
    """A mobile robot with a pan-tilt camera, wheel odometry and a bump sensor."""

    @property
    def calibration(self) -> CameraCalibration: ...

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        """Point the head and take one image (with the odometry at that moment)."""
        ...

    def move(self, distance_m: float) -> Motion:
        """Drive straight (negative: backwards); stops early on a bump."""
        ...

    def turn(self, angle_rad: float) -> Motion:
        """Turn in place, left positive."""
        ...

    def odometry(self) -> Pose2D: ...

    def stop(self) -> None:
        """Stop the motors now (always safe to call)."""
        ...


__all__ = ["Motion", "Robot"]
