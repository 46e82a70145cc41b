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
import math
from collections.abc import Callable

from imgnav.control.servo_geometry import compose
from imgnav.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D

_IDENTITY = Pose2D(0.0, 0.0, 0.0)
HERE_M = 0.02  # the robot stands where its last move ended (a turn in place shifts the odometry a little)
STRAIGHT_RAD = math.radians(2.0)  # ...and faces as it drove (turned less than this): a move from there goes straight on


def _straight_on(move: tuple[Pose2D, Pose2D], start: Pose2D) -> bool:
    """Whether a move from ``start`` goes straight on from ``move``: from where it ended, facing as it did."""
    b, along = move[1], math.atan2(move[1].y_m - move[0].y_m, move[1].x_m - move[0].x_m)
    turned = abs(math.remainder(start.yaw_rad - along, math.tau))
    return math.hypot(start.x_m - b.x_m, start.y_m - b.y_m) < HERE_M and turned < STRAIGHT_RAD


def _inverse(pose: Pose2D) -> Pose2D:
    return _IDENTITY.relative_to(pose)


class AnchoredRobot:
    """A :class:`Robot` whose odometry (and its frames' odometry) is the map frame's: ``T_map_odom * odom``."""

    def __init__(self, robot: Robot, on_anchor: Callable[[Pose2D], None] | None = None) -> None:
        """Args: the robot; called with the new ``map_from_odom`` at every re-anchoring (a recording's log)."""
        self.robot = robot
        self.on_anchor = on_anchor
        self.map_from_odom = _IDENTITY
        self.last_move: tuple[Pose2D, Pose2D] | None = None  # the last straight move's start and end, raw odometry

    def anchor(self, pose: Pose2D) -> Pose2D:
        """The robot stands at ``pose`` (map frame) now: map the odometry there from here on.

        Returns:
            The change of frame: a pose ``p`` of the old map frame is ``compose(change, p)`` in the new one.
        """
        before = self.map_from_odom
        self.map_from_odom = compose(pose, _inverse(self.robot.odometry()))
        if self.on_anchor is not None:
            self.on_anchor(self.map_from_odom)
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
        start = self.robot.odometry()
        motion = self.robot.move(distance_m)
        last = self.last_move if self.last_move is not None and _straight_on(self.last_move, start) else None
        now = self.robot.odometry()
        if motion.bumped or distance_m == 0.0:
            self.last_move = None
        elif distance_m > 0.0:  # straight on from where the last one ended (a creep, then the drive) lengthens it
            self.last_move = (last[0] if last else start, now)
        else:  # backing along it (a check's creep) shortens it; backing elsewhere, or past its start, ends it
            left = -1.0 if last is None else math.hypot(last[1].x_m - last[0].x_m, last[1].y_m - last[0].y_m)
            self.last_move = (last[0], now) if last is not None and left > -distance_m + HERE_M else None
        return Motion(self._mapped(motion.odom), motion.bumped)

    def turn_since_move(self, within_rad: float, length_m: float) -> float | None:
        """How far the robot turned since a forward move of at least ``length_m`` ended where it stands, if
        within ``within_rad``; else (or no such move) None. Backing ``length_m`` along that move's line keeps
        to floor the body has just swept."""
        if self.last_move is None:
            return None
        (a, b), now = self.last_move, self.robot.odometry()
        turned = math.remainder(now.yaw_rad - math.atan2(b.y_m - a.y_m, b.x_m - a.x_m), math.tau)
        ended_here = math.hypot(now.x_m - b.x_m, now.y_m - b.y_m) < HERE_M
        if ended_here and math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) >= length_m and abs(turned) <= within_rad:
            return turned
        return None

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


__all__ = ["STRAIGHT_RAD", "AnchoredRobot", "moved"]
