"""A drive's safety check by sight: creep a little, look again, and find obstacles by motion parallax.

[S08] II-A finds the floor by colour, and a wall or pillar of the floor's colours (a skirting the
grout's grey, a concrete pillar) is floor to it: a robot that trusts the colours drives into it.
Before a drive the robot looks straight along it, creeps a few centimetres, and looks again; the
two views' ground-plane parallax (:func:`imgnav.perception.parallax.obstacle_point`) shows what
stands up from the floor in the drive's band, whatever its colour. Both views face the band, so
it is seen near and far; the pair is a pure forward motion, the best case for the parallax.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from imgnav.control.explore_frontier import Point, free_distance_m, near_range_m, seen_range_m
from imgnav.control.servo_geometry import compose
from imgnav.params import GuardParams, Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.horizon import polar_from_mask
from imgnav.perception.parallax import ground_evidence, obstacle_point
from imgnav.robot import Robot, RobotModel
from imgnav.session import CameraCalibration, Frame, HeadAngles, Pose2D


@dataclass(frozen=True, slots=True)
class CheckResult:
    """What a check found: how far the drive may go on from where the creep ended, and the creep."""

    free_m: float  # metres the rest of the drive may go (the caller keeps the robot's clearance out of it)
    crept_m: float  # metres it stands ahead of where it started (crept forwards; negative: it bumped backing)
    bumped: bool  # the creep itself bumped (free_m is 0; the robot has not backed off)
    views: tuple[Frame, ...] = ()  # the floor views it took (before the creep, and after it unless it bumped)
    obstacles: tuple[Point, ...] = ()  # the parallax's nearest obstacle points, odometry frame (as the robot reports)
    backed_m: float = 0.0  # metres it backed along the way it came, and drove again (besides the creep)

    @property
    def bump_sign(self) -> float:
        """Which way a bump while creeping was driving: forwards (+1) or backing (-1); the back-off goes the other."""
        return math.copysign(1.0, self.crept_m)


class DriveCheck(Protocol):
    """A drive's check as a route's follower calls it: (drive metres, creep metres; ``unknown``: the move
    leaves the driven leg, a side-step) -> the result; it moves the robot (the creep)."""

    def __call__(self, distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult: ...


def check_drive(robot: Robot, model: FloorModel | None, params: Params, body: RobotModel, distance_m: float,
                creep_m: float, unknown: bool = False, back_turn_rad: float | None = None) -> CheckResult:  # fmt: skip
    """Look along the heading, creep ``creep_m``, look again: how far the rest of a ``distance_m`` drive is free.

    The looks are a floor view (the robot model's ``floor_tilt_rad``) and, unless the model's
    ``near_tilt_rad`` is 0, a steeper one (on route legs too, since the odometry's drift may bring a
    leg's line near a corner): the floor view's nearest floor lies ahead of the body (0.34 m for the
    default robot), and an obstacle nearer than that is seen only by the steep pair (from 0.08 m). A
    steep view with no texture in the band is no evidence (a plain floor looks so too). On a step into
    the unknown the level view before the creep bounds the creep itself: where its floor colours end
    inside the creep, nothing is crept (free 0): the creep must not reach what the colours bound.

    Args:
        robot: the robot, turned to the drive's heading.
        model: the carried floor model (None: every pixel is taken for floor by colour).
        params: floor, parallax and explore (clearance) parameters.
        body: the robot model (camera height h, floor tilt, radius).
        distance_m: the whole drive, metres, creep included.
        creep_m: the check's baseline, metres.
        unknown: a step into the unknown (a frontier step, a route's side-step), not a leg driven before: the crept
            view's floor colours bound the drive too (:func:`colour_free_m`), and the steep pair always looks.
        back_turn_rad: the robot drove straight here and turned this much since
            (:meth:`imgnav.control.anchor.AnchoredRobot.turn_since_move`): the creep goes back along that line
            instead, over floor just driven, the camera panned to the drive for the look, and the robot
            drives back to where it stood. The pair is a forward motion still, its views taken in the other
            order (with a sideways part, the turn's sine). A stop may end a few centimetres from a wall
            whose skirting has the floor's colours: a forward creep turned towards it may touch it, while
            backing along the line it came by stays on floor the body has just swept.

    Returns:
        The rest of the drive, ``distance_m`` less the creep, cut short by an obstacle's nearest point
        less the robot's radius and clearance, and (``unknown``, with a model) by where the crept
        view's floor colours end in the drive's band; with the obstacle points that cut it, which a
        later drive keeps clear of (:meth:`imgnav.control.explore_run.ExploreRun.allowed_m`).
    """
    e, tilts = params.explore, _tilts(body)
    before, start = [robot.capture(0.0, tilt) for tilt in tilts], robot.odometry()
    half = body.radius_m + e.clearance_m
    if unknown and model is not None and back_turn_rad is None:
        calib = before[0].calibration or robot.calibration
        mask = segment_floor(before[0].image, model, params.floor).mask
        if colour_free_m(mask, calib, HeadAngles(0.0, tilts[0]), body, params) - half < creep_m:
            return CheckResult(0.0, 0.0, False, tuple(before))  # the floor by colour ends inside the creep
    if back_turn_rad is None:
        if robot.move(creep_m).bumped:
            return CheckResult(0.0, creep_m, True, tuple(before))
        now, crept = [robot.capture(0.0, tilt) for tilt in tilts], robot.odometry()
        later, earlier, at, forward = now, before, crept, crept.relative_to(start)
        ahead, rest = 0.0, distance_m - math.hypot(crept.x_m - start.x_m, crept.y_m - start.y_m)
    else:  # back along the line it came by, its camera panned to the drive for the look, and forward again
        robot.turn(-back_turn_rad)
        if robot.move(-creep_m).bumped:  # (facing the way it came: backing off retraces it)
            return CheckResult(0.0, -creep_m, True, tuple(before))
        now, crept = [robot.capture(back_turn_rad, tilt) for tilt in tilts], robot.odometry()
        if robot.move(creep_m).bumped:  # (something came into the way it backed along)
            return CheckResult(0.0, creep_m, True, (*before, *now), (), creep_m)
        robot.turn(back_turn_rad)
        later, earlier, at, forward = before, now, start, start.relative_to(crept)
        here = robot.odometry()  # (the nearer view's place, ahead of the robot now; the rest of the drive from here)
        ahead, rest = _ahead_m(here, at), distance_m + _ahead_m(here, start)
    pans = (0.0, 0.0 if back_turn_rad is None else back_turn_rad)
    free, points = _judge(robot, model, params, body, (later, earlier), tilts, pans, forward, at, 0.0,
                          (ahead, rest), unknown)  # fmt: skip
    if back_turn_rad is None:
        return CheckResult(free, creep_m, False, (*before, *now), tuple(points))
    return CheckResult(free, distance_m - rest, False, (*before, *now), tuple(points), creep_m)  # (crept about 0)


def check_drive_before_turn(robot: Robot, model: FloorModel | None, params: Params, body: RobotModel,
                            distance_m: float, creep_m: float, turn_rad: float, unknown: bool = False
                            ) -> CheckResult:  # fmt: skip
    """:func:`check_drive` backing along the line the robot came by, before it turns ``turn_rad`` to the drive.

    The robot drove straight to where it stands and has not turned since. The check backs ``creep_m``
    along that line (floor the body has just swept) and drives back, its camera panned ``turn_rad`` to
    the drive for both looks; the caller then turns. It is :func:`check_drive`'s backing pair with no
    turn of its own: a turn in place costs the odometry up to 2 deg of heading, a straight creep under
    half a degree, and the next stop's parallax (which teaches a new floor) needs the heading its views
    were taken at.

    Returns:
        As :func:`check_drive`, the rest of the drive measured from where the robot stands after it.
    """
    tilts = _tilts(body)
    before, start = [robot.capture(turn_rad, tilt) for tilt in tilts], robot.odometry()
    if robot.move(-creep_m).bumped:
        return CheckResult(0.0, -creep_m, True, tuple(before))
    now, crept = [robot.capture(turn_rad, tilt) for tilt in tilts], robot.odometry()
    if robot.move(creep_m).bumped:
        return CheckResult(0.0, creep_m, True, (*before, *now), (), creep_m)
    here = robot.odometry()
    drive = here.yaw_rad + turn_rad  # (the heading the caller turns to)
    ahead, rest = _ahead_m(here, start, drive), distance_m + _ahead_m(here, start, drive)
    free, points = _judge(robot, model, params, body, (before, now), tilts, (turn_rad, turn_rad),
                          start.relative_to(crept), start, turn_rad, (ahead, rest), unknown)  # fmt: skip
    return CheckResult(free, distance_m - rest, False, (*before, *now), tuple(points), creep_m)


def creep_back(turn_rad: float, guard: GuardParams) -> bool:
    """Whether a check creeps back along the move that brought the robot where it stands, for a drive turned
    ``turn_rad`` off that move: from ``guard.back_from_rad`` (less: straight on, into the band the last check
    saw) to ``back_within_rad`` (more: the line back leads away from the drive's band)."""
    return guard.back_from_rad <= abs(turn_rad) <= guard.back_within_rad


def _tilts(body: RobotModel) -> tuple[float, ...]:
    """A check's view tilts: the robot model's floor tilt, and its steep near tilt unless that is 0."""
    near = body.near_tilt_rad
    return (body.floor_tilt_rad, near) if near > 0.0 else (body.floor_tilt_rad,)


def _judge(robot: Robot, model: FloorModel | None, params: Params, body: RobotModel,
           pair: tuple[list[Frame], list[Frame]], tilts: tuple[float, ...], pans: tuple[float, float], forward: Pose2D,
           at: Pose2D, bearing_rad: float, reach: tuple[float, float], unknown: bool
           ) -> tuple[float, list[Point]]:  # fmt: skip
    """How far a drive's band is free by the parallax of each (later, earlier) pair of views, the later one
    (pan ``pans[0]``) taken at ``at`` ahead of the earlier (``pans[1]``) by ``forward``, the band along
    ``bearing_rad`` of ``at``'s frame; ``reach``: (how far ``at`` lies ahead of the robot along the drive, the
    rest of the drive from the robot). Returns the free metres from the robot and the obstacle points
    (odometry frame)."""
    half = body.radius_m + params.explore.clearance_m
    ahead, rest = reach
    c, s = math.cos(bearing_rad), math.sin(bearing_rad)
    free, points = rest, list[Point]()
    for k, (seen, prior) in enumerate(zip(*pair, strict=True)):  # each from the view farther back
        head, calib = HeadAngles(pans[0], tilts[k]), seen.calibration or robot.calibration
        mask = np.ones(seen.image.shape[:2], dtype=bool)
        if model is not None:
            mask = segment_floor(seen.image, model, params.floor).mask
        evidence = ground_evidence(seen.image, prior.image, calib, head, HeadAngles(pans[1], tilts[k]), forward,
                                   body.camera_height_m, mask, params.parallax)  # fmt: skip
        point = obstacle_point(evidence, calib, head, body.camera_height_m, bearing_rad, half, rest - ahead + half,
                               params.parallax, bare_blocks=k == 0)  # fmt: skip
        if point is not None:
            free = min(free, ahead + point[0] * c + point[1] * s - half)
            if point != (0.0, 0.0):  # (a band too bare to judge is blocked at the robot: no point to keep)
                seen_at = compose(at, Pose2D(point[0], point[1], 0.0))  # the point in the odometry frame
                points.append((seen_at.x_m, seen_at.y_m))
        if k == 0 and model is not None and unknown:
            free = min(free, ahead + colour_free_m(mask, calib, head, body, params, bearing_rad) - half)
    return free, points


def _ahead_m(here: Pose2D, point: Pose2D, heading_rad: float | None = None) -> float:
    """How far ``point`` lies ahead of ``here`` along its heading (or ``heading_rad``)."""
    yaw = here.yaw_rad if heading_rad is None else heading_rad
    return (point.x_m - here.x_m) * math.cos(yaw) + (point.y_m - here.y_m) * math.sin(yaw)


def colour_free_m(mask: NDArray[np.bool_], calib: CameraCalibration, head: HeadAngles, body: RobotModel,
                   params: Params, bearing_rad: float = 0.0) -> float:  # fmt: skip
    """How far the drive's band is floor by colour ([S08] II-A, B) in the view straight along it.

    The stop's views saw the drive's direction at some pan, often near an image edge; the view
    centred on it sees the whole band, so an obstacle at the edge of every stop view is in plain view.
    For a step into the unknown only, not a route's leg: a leg was driven before, and the adapting
    colour model may have forgotten a floor it crossed, which would block legs that are free.
    """
    polar = polar_from_mask(mask, calib, head, body.camera_height_m, params.horizon)
    sight = (calib, head.tilt_rad, body.camera_height_m)
    half = body.radius_m + params.explore.clearance_m
    return free_distance_m(polar, bearing_rad, half, seen_range_m(*sight), near_range_m(*sight))


__all__ = ["CheckResult", "DriveCheck", "check_drive", "check_drive_before_turn", "colour_free_m", "creep_back"]
