"""The exploring robot's pose in its map's frame: wheel odometry re-anchored where the robot knows it stands.

Wheel odometry drifts without bound (a degree of heading lost in a turn becomes metres of position
after tens of metres). An explorer that keeps its nodes, frontiers and contacts in raw odometry
lets that drift split one place into two nodes metres apart and aim frontiers at walls. When a
backtracking route arrives at a node, the robot stands where that node was made (the route's
legs were aimed by sight, :func:`imgnav.control.explore_route.follow_route`), facing as its last
heading measurement says; after a drive from one stop to the next, the two panoramas' essential
matrix ([S08] II-C) gives the turn between them better than the wheels do. :meth:`AnchoredRobot.anchor`
then maps the odometry there, so everything made afterwards is in the map's frame again. Between
anchors the pose is the odometry moved by one rigid transform, so every relative motion is the
odometry's own.
"""

from __future__ import annotations

import dataclasses

from imgnav.control.robot import Motion, Robot
from imgnav.control.servo_geometry import compose
from imgnav.session import CameraCalibration, Frame, Pose2D

_IDENTITY = Pose2D(0.0, 0.0, 0.0)


def _inverse(pose: Pose2D) -> Pose2D:
    return _IDENTITY.relative_to(pose)


class AnchoredRobot:
    """A :class:`Robot` whose odometry (and its frames' odometry) is the map frame's: ``T_map_odom * odom``."""

    def __init__(self, robot: Robot) -> None:
        self.robot = robot
        self.map_from_odom = _IDENTITY

    def anchor(self, pose: Pose2D) -> Pose2D:
        """The robot stands at ``pose`` (map frame) now: map the odometry there from here on.

        Returns:
            The change of frame: a pose ``p`` of the old map frame is ``compose(change, p)`` in the new one.
        """
        before = self.map_from_odom
        self.map_from_odom = compose(pose, _inverse(self.robot.odometry()))
        return compose(self.map_from_odom, _inverse(before))

    def _mapped(self, odom: Pose2D) -> Pose2D:
        return compose(self.map_from_odom, odom)

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    @property
    def travelled_m(self) -> float | None:
        """The robot's own true distance, where it has one (the simulator)."""
        true_m = getattr(self.robot, "travelled_m", None)
        return float(true_m) if isinstance(true_m, int | float) else None

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        frame = self.robot.capture(pan_rad, tilt_rad)
        return frame if frame.odom is None else dataclasses.replace(frame, odom=self._mapped(frame.odom))

    def move(self, distance_m: float) -> Motion:
        motion = self.robot.move(distance_m)
        return Motion(self._mapped(motion.odom), motion.bumped)

    def turn(self, angle_rad: float) -> Motion:
        motion = self.robot.turn(angle_rad)
        return Motion(self._mapped(motion.odom), motion.bumped)

    def odometry(self) -> Pose2D:
        return self._mapped(self.robot.odometry())

    def stop(self) -> None:
        self.robot.stop()


def moved(frame: Frame, change: Pose2D) -> Frame:
    """``frame`` with its odometry pose in the frame :meth:`AnchoredRobot.anchor` changed to."""
    return frame if frame.odom is None else dataclasses.replace(frame, odom=compose(change, frame.odom))


__all__ = ["AnchoredRobot", "moved"]
