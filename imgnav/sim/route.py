"""Motion commands for the simulated robot: [M07]'s random exploration and waypoint routes.

Pure: poses, faces and a ``numpy.random.Generator`` in, :class:`Command` values out;
:func:`execute` applies one to a :class:`imgnav.sim.robot.RobotState`.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Iterator
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from imgnav.errors import InputError
from imgnav.params import CaptureParams, RandomWalkParams
from imgnav.session.model import Pose2D
from imgnav.sim.geometry import Faces
from imgnav.sim.robot import RobotParams, RobotState, advance, collides, move, path_points, rotate, turn, wrap_angle
from imgnav.sim.world import Point2

_STOP_SPACING_M = CaptureParams().stop_spacing_m  # [S08] Alg. 1: stop every 0.5 m
_TINY_RAD = 1e-12  # a turn this small is rounding, not a command
_TINY_M = 1e-12  # a move this short is rounding, not a command


class CommandKind(StrEnum):
    """What a command asks the base to do."""

    MOVE = "move"  # drive straight; amount in metres, forward positive
    TURN = "turn"  # turn in place; amount in radians, left (CCW) positive


@dataclass(frozen=True, slots=True)
class Command:
    """One motion command: ``kind`` and its ``amount`` (metres for a move, radians for a turn)."""

    kind: CommandKind
    amount: float


def execute(
    state: RobotState, command: Command, faces: Faces, params: RobotParams, rng: np.random.Generator
) -> RobotState:
    """Apply one command to the simulated robot (see :func:`imgnav.sim.robot.move` and ``turn``)."""
    if command.kind is CommandKind.MOVE:
        return move(state, command.amount, faces, params, rng)
    return turn(state, command.amount, faces, params, rng)


def planned_pose(pose: Pose2D, commands: Iterable[Command]) -> Pose2D:
    """Where ideal (noise- and collision-free) execution of ``commands`` from ``pose`` ends."""
    for command in commands:
        pose = advance(pose, command.amount) if command.kind is CommandKind.MOVE else rotate(pose, command.amount)
    return pose


def path_is_clear(pose: Pose2D, distance_m: float, faces: Faces, robot: RobotParams) -> bool:
    """Whether a straight drive keeps ``body.radius_m + safety_margin_m`` from every face all the way."""
    _, points = path_points(pose, distance_m, robot.collision_step_m)
    return not bool(collides(faces, points, robot.body.radius_m + robot.safety_margin_m).any())


def random_walk(
    state: RobotState, faces: Faces, params: RandomWalkParams, robot: RobotParams, rng: np.random.Generator
) -> Command:
    """The next command of [M07] Sect. III-A's random exploration.

    With probability ``params.straight_probability`` go straight ``params.straight_m``, else turn
    ``params.turn_rad`` left or right with equal odds; "never into a wall": when the straight
    drive's swept path would come closer than ``robot.body.radius_m + robot.safety_margin_m`` to a face,
    turn instead. The check uses the true pose, standing in for the robot's bumpers and sonar.

    Args:
        state: the robot now.
        faces: the world's faces.
        params: [M07]'s probabilities, step and turn angle.
        robot: body radius, safety margin and collision step.
        rng: draws two uniforms per call (straight or turn, then the turn's side).

    Returns:
        A move of ``straight_m`` or a turn of ``+-turn_rad``.
    """
    go_straight = rng.random() < params.straight_probability
    turn_left = rng.random() < 0.5  # [M07] III-A: turn left or right, no preference
    if go_straight and path_is_clear(state.pose, params.straight_m, faces, robot):
        return Command(CommandKind.MOVE, params.straight_m)
    return Command(CommandKind.TURN, params.turn_rad if turn_left else -params.turn_rad)


def commands_to_waypoint(pose: Pose2D, waypoint: Point2, step_m: float = _STOP_SPACING_M) -> list[Command]:
    """Turn to face ``waypoint``, then drive there in moves of at most ``step_m``.

    The [S08] robot stops every ``step_m`` (0.5 m) to capture, so the drive is split into full
    steps and one shorter last move. No turn is emitted when already facing the waypoint; nothing
    at all when already there.

    Args:
        pose: the planned pose now.
        waypoint: (x, y) target, metres.
        step_m: the longest single move, metres.

    Returns:
        The commands, in order.

    Raises:
        InputError: ``step_m`` is not a positive number or the waypoint is not finite.
    """
    if not (math.isfinite(step_m) and step_m > 0.0):
        msg = f"step_m must be a positive number of metres, got {step_m!r}"
        raise InputError(msg)
    if not (math.isfinite(waypoint[0]) and math.isfinite(waypoint[1])):
        msg = f"waypoint must be finite (x, y) metres, got {waypoint!r}"
        raise InputError(msg)
    dx, dy = waypoint[0] - pose.x_m, waypoint[1] - pose.y_m
    distance_m = math.hypot(dx, dy)
    if distance_m <= _TINY_M:
        return []
    commands: list[Command] = []
    angle_rad = wrap_angle(math.atan2(dy, dx) - pose.yaw_rad)
    if abs(angle_rad) > _TINY_RAD:
        commands.append(Command(CommandKind.TURN, angle_rad))
    full_steps = math.floor(distance_m / step_m)
    commands += [Command(CommandKind.MOVE, step_m)] * full_steps
    rest_m = distance_m - full_steps * step_m
    if rest_m > _TINY_M:
        commands.append(Command(CommandKind.MOVE, min(rest_m, step_m)))
    return commands


def route_commands(
    start_pose: Pose2D, waypoints: Iterable[Point2], step_m: float = _STOP_SPACING_M
) -> Iterator[Command]:
    """Commands that visit ``waypoints`` in order, each leg planned from the previous planned pose.

    The plan follows the commanded (not the true) pose, as a robot without localisation would.

    Yields:
        The commands of :func:`commands_to_waypoint` for each leg, in order.

    Raises:
        InputError: as :func:`commands_to_waypoint`, when the offending leg is reached.
    """
    pose = start_pose
    for waypoint in waypoints:
        leg = commands_to_waypoint(pose, waypoint, step_m)
        yield from leg
        pose = planned_pose(pose, leg)
