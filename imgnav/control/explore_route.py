"""How an exploring robot drives a backtracking route through its map ([S08] Alg. 1 and II-D).

Two followers with one signature, chosen by ``explore.backtrack``: :func:`follow_route` (drive each
leg as the odometry recorded it, the heading's drift taken out by one view at each node) and
:func:`servo_route` ([S08] II-D
look-and-move to each node's views, which corrects the odometry's drift).
"""

from __future__ import annotations

import math
from collections.abc import Collection, Sequence
from dataclasses import dataclass
from itertools import pairwise
from typing import Protocol

from imgnav.control.drive_check import DriveCheck
from imgnav.control.heading import heading_drift_rad
from imgnav.control.servo import Servo
from imgnav.control.servo_geometry import compose, pose_from_relative, wrap
from imgnav.graph.features import SiftExtractor
from imgnav.graph.model import MapGraph, RelativePose
from imgnav.params import Params
from imgnav.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D


@dataclass(frozen=True, slots=True)
class RouteOutcome:
    """What following a route did."""

    reached: bool
    bumped: bool
    driven_m: float
    failed_leg: tuple[int, int] | None = None  # the (from, to) nodes of the leg it gave up on
    heading_drift_rad: float | None = None  # true heading - odometry heading at the end, as last measured
    bump_sign: float = 1.0  # the bump was driving forwards (+1) or a check's creep backwards (-1)


class RouteFollower(Protocol):
    """How a route is driven: the robot, the map, the node ids (current node first), the parameters;
    ``same_place`` lists legs between two nodes made at one place (a revisit), which need no drive;
    ``check`` looks along each move before it is made (:mod:`imgnav.control.drive_check`)."""

    def __call__(self, robot: Robot, graph: MapGraph, route: Sequence[int], params: Params, *,
                 same_place: Collection[tuple[int, int]] = (),
                 check: DriveCheck | None = None) -> RouteOutcome: ...  # fmt: skip


def follow_route(robot: Robot, graph: MapGraph, route: Sequence[int], params: Params, *,
                 same_place: Collection[tuple[int, int]] = (),
                 check: DriveCheck | None = None) -> RouteOutcome:  # fmt: skip
    """Drive ``route`` leg by leg on odometry, each leg as it was driven, its heading fixed by sight.

    Each leg (a, b) is driven as the stored odometry poses of its two nodes give it (their
    difference: both were taken one drive apart, so the odometry's drift between them is small),
    from where the robot stands, taken to be a. Turned towards b, the robot measures its heading's
    drift since a was made (:func:`heading_drift_rad`, one view matched to a's panorama; after the
    turn, whose own drift is the largest part) and turns that much less; without a measurement the
    last one is kept. One P3P look at b's views (:func:`_locate`, [S08] II-D) then gives the way to b
    itself, which takes out the sideways drift too. A leg in
    ``same_place`` (either order) is not driven: its two nodes were made at one place, and their
    stored poses differ by the odometry's drift between the visits, not by a motion. Moves are at
    most ``capture.stop_spacing_m``; on a bump it backs off ``explore.clearance_m`` and gives up.
    With ``check``, each move first creeps and looks (:func:`imgnav.control.drive_check.check_drive`):
    an obstacle standing more than ``explore.clearance_m`` into the move ends the route there (the
    odometry's drift has brought the leg too near something), unless a side-step finds a way
    (:func:`_detour`, at most ``MAX_DETOURS`` a leg), after which the robot aims at the leg's end.
    An arrival reports the heading drift last measured (None when nothing was measured), so the
    explorer can put its pose back at the last node (:class:`imgnav.control.anchor.AnchoredRobot`).

    Args:
        robot: the robot.
        graph: the map; the route's nodes carry their odometry poses and panoramas.
        route: node ids, the robot's current node first.
        params: step length, back-off and SIFT settings.
        same_place: legs between nodes made at one place.
        check: the drive check, or None to drive blind.
    """
    step, driven, drift, measured_any = params.capture.stop_spacing_m, 0.0, 0.0, False
    extract = SiftExtractor(params.features)
    servo = Servo(graph, extract, params)
    for start, node in pairwise(route):
        a, b = graph.nodes[start].odom, graph.nodes[node].odom
        if a is None or b is None or (start, node) in same_place or (node, start) in same_place:
            continue
        distance = math.hypot(b.x_m - a.x_m, b.y_m - a.y_m)
        if distance < 1e-3:
            continue
        bearing = math.atan2(b.y_m - a.y_m, b.x_m - a.x_m)
        robot.turn(wrap(bearing - robot.odometry().yaw_rad - drift))
        measured = heading_drift_rad(robot, graph, start, extract, params)  # the turn drifted too
        if measured is not None:
            drift, measured_any = measured, True
            robot.turn(wrap(bearing - robot.odometry().yaw_rad - drift))
        if (fix := _locate(robot, servo, node, (a, b), drift, params)) is not None:
            turn, distance, drift = fix
            measured_any = True
            robot.turn(turn)
        leg_start = robot.odometry()
        end = (leg_start.x_m + distance * math.cos(leg_start.yaw_rad),
               leg_start.y_m + distance * math.sin(leg_start.yaw_rad))
        detours, remaining = 0, distance
        while remaining > 1e-3:
            if detours:  # side-stepped off the leg's line: aim at its end again
                now = robot.odometry()
                robot.turn(wrap(math.atan2(end[1] - now.y_m, end[0] - now.x_m) - now.yaw_rad))
                if (remaining := _distance_to(robot, end)) <= params.explore.clearance_m / 2.0:  # (still clear)
                    break
            move = min(step, remaining)
            remaining -= move
            short = move < params.explore.min_move_m  # too short a move to creep and look
            seen = None if check is None or short else check(move, min(params.guard.creep_m, move / 2.0))
            bumped, sign = False, 1.0
            if seen is not None:
                driven += abs(seen.crept_m) + 2.0 * seen.backed_m
                move -= seen.crept_m
                bumped, sign = seen.bumped, seen.bump_sign
                if not bumped and seen.free_m + params.explore.clearance_m < move:  # the drift led it near something
                    side, free, bump = 0.0, False, 0.0
                    if check is not None and detours < MAX_DETOURS:
                        side, free, bump = _detour(robot, check, params)
                    driven += side
                    if bump:
                        return RouteOutcome(False, True, driven, (start, node), bump_sign=bump)
                    if not free:
                        return RouteOutcome(False, False, driven, (start, node))
                    detours += 1
                    continue
            if not bumped:
                bumped, sign = robot.move(move).bumped, 1.0
                driven += move
            if bumped:
                robot.move(-sign * params.explore.clearance_m)
                return RouteOutcome(False, True, driven + params.explore.clearance_m, (start, node), bump_sign=sign)
    return RouteOutcome(True, False, driven, heading_drift_rad=drift if measured_any else None)


MAX_CORRECTION_M = 1.0  # a located pose this far from the odometry's belief is a wrong P3P solution (two legs'
# drift is centimetres; a P3P solution on the wrong view's points lands metres off)
MAX_DETOURS = 2  # a leg found blocked is side-stepped at most this often (then the route breaks off and the
# explorer plans anew: more side-steps wander off the driven legs the route relies on)
DETOUR_TURNS_RAD = tuple(math.radians(a) for a in (25.0, -25.0, 50.0, -50.0))  # ...turned this far off the leg,
# either way, nearest first: half and all of the split width of a frontier's interval (60 deg, [S08] II-B)
DETOUR_M = 0.2  # ...and this far, the first way the check finds free: about the body's half width, so that the
# line on to the leg's end passes beside what blocked it


def _locate(robot: Robot, servo: Servo, node: int, leg: tuple[Pose2D, Pose2D], drift: float, params: Params
            ) -> tuple[float, float, float] | None:  # fmt: skip
    """One [S08] II-D look at a leg's end node: the (turn, distance) that reach it and the heading drift.

    The robot believes it stands at the leg's start (stored odometry pose ``a``; its end ``node``'s ``b``),
    heading as its odometry says less ``drift``; :meth:`Servo.look` at the node's views gives its pose
    in b's frame by P3P, which takes out the position the odometry drifted sideways as well. None
    when no pose is found, it lies ``MAX_CORRECTION_M`` or more from the belief, or the leg would
    more than double (a wrong solution).
    """
    a, b = leg
    odom = robot.odometry()
    believed = compose(a.relative_to(b), Pose2D(0.0, 0.0, wrap(odom.yaw_rad - a.yaw_rad + drift)))
    found = servo.look(robot, node, believed)[0]
    if found is None or math.hypot(found.x_m - believed.x_m, found.y_m - believed.y_m) >= MAX_CORRECTION_M:
        return None
    distance = math.hypot(found.x_m, found.y_m)
    if distance > 2.0 * math.hypot(b.x_m - a.x_m, b.y_m - a.y_m) + params.servo.tolerance_m:
        return None
    turn = wrap(math.atan2(-found.y_m, -found.x_m) - found.yaw_rad)
    return turn, distance, wrap(found.yaw_rad - wrap(odom.yaw_rad - b.yaw_rad))


def _distance_to(robot: Robot, point: tuple[float, float]) -> float:
    pose = robot.odometry()
    return math.hypot(point[0] - pose.x_m, point[1] - pose.y_m)


def _detour(robot: Robot, check: DriveCheck, params: Params) -> tuple[float, bool, float]:
    """Side-step a blocked leg: turn 25 deg either way, then 50, and drive ``DETOUR_M`` the first way
    the check finds free (each look creeps half the usual and, found blocked, backs out again).

    Returns:
        Metres driven; whether a way was found (else the robot is back where it was, facing as it
        did); whether it bumped (0; it has backed off), driving forwards (+1) or creeping backwards (-1).
    """
    creep, turned, driven = params.guard.creep_m / 2.0, 0.0, 0.0
    for turn in DETOUR_TURNS_RAD:
        robot.turn(turn - turned)
        turned = turn
        seen = check(DETOUR_M + creep, creep, unknown=True)  # off the leg: a step into the unknown
        driven += abs(seen.crept_m) + 2.0 * seen.backed_m
        if seen.bumped:
            robot.move(-seen.bump_sign * params.explore.clearance_m)
            return driven + params.explore.clearance_m, False, seen.bump_sign
        moved = DETOUR_M if seen.free_m >= DETOUR_M else -seen.crept_m  # the way found, or back out
        driven += abs(moved)
        if robot.move(moved).bumped:
            sign = math.copysign(1.0, moved)
            robot.move(-sign * params.explore.clearance_m)
            return driven + params.explore.clearance_m, False, sign
        if moved > 0.0:
            return driven, True, 0.0
    robot.turn(-turned)
    return driven, False, 0.0


class _Metered:
    """A robot that adds up the distance it is asked to drive and whether it bumped."""

    def __init__(self, robot: Robot) -> None:
        self.robot, self.driven_m, self.bumped = robot, 0.0, False

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        return self.robot.capture(pan_rad, tilt_rad)

    def move(self, distance_m: float) -> Motion:
        motion = self.robot.move(distance_m)
        self.driven_m += abs(distance_m)
        self.bumped |= motion.bumped
        return motion

    def turn(self, angle_rad: float) -> Motion:
        return self.robot.turn(angle_rad)

    def odometry(self) -> Pose2D:
        return self.robot.odometry()

    def stop(self) -> None:
        self.robot.stop()


def servo_route(robot: Robot, graph: MapGraph, route: Sequence[int], params: Params, *,
                same_place: Collection[tuple[int, int]] = (),
                check: DriveCheck | None = None) -> RouteOutcome:  # fmt: skip
    """[S08] II-D: look-and-move visual servoing to each node of ``route`` after the first in turn.

    Each waypoint is reached by :meth:`Servo.to_node` (P3P on the map's triangulated views, the
    pose guess carried by odometry from the node's stored odometry pose); intermediate waypoints
    with ``servo.via_tolerance_m``, the last with ``servo.tolerance_m``. The first waypoint the
    servo cannot reach ends the route (not reached; the caller makes a stop where the robot is).
    ``same_place`` is not needed: the servo looks where each node is; nor is ``check``: its moves
    are short and towards views it has matched.
    """
    metered = _Metered(robot)
    servo = Servo(graph, SiftExtractor(params.features), params)
    for k, (start, node) in enumerate(pairwise(route), start=2):
        stored = graph.nodes[node].odom
        if stored is None:
            continue
        guess = pose_from_relative(RelativePose.between(stored, robot.odometry()))
        tolerance = params.servo.tolerance_m if k == len(route) else params.servo.via_tolerance_m
        result = servo.to_node(metered, node, guess, tolerance)
        if not result.reached:
            return RouteOutcome(False, metered.bumped, metered.driven_m, (start, node))
    return RouteOutcome(True, metered.bumped, metered.driven_m)


FOLLOWERS: dict[str, RouteFollower] = {"odometry": follow_route, "servo": servo_route}


__all__ = ["FOLLOWERS", "RouteFollower", "RouteOutcome", "follow_route", "servo_route"]
