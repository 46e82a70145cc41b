"""Motion commands: [M07]'s random walk and waypoint routes."""

from __future__ import annotations

import math
from collections import Counter

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from synthetic import PAINT, box_world

from imgnav.errors import InputError
from imgnav.params import RandomWalkParams
from imgnav.session.model import Pose2D
from imgnav.sim.geometry import Faces, faces_from_world
from imgnav.sim.robot import RobotParams, RobotState, spawn
from imgnav.sim.route import (
    Command,
    CommandKind,
    commands_to_waypoint,
    execute,
    path_is_clear,
    planned_pose,
    random_walk,
    route_commands,
)
from imgnav.sim.world import Obstacle

_PAINT = PAINT
_QUIET = RobotParams(wheel_scale_std=0.0, wheel_noise_std_per_sqrt_m=0.0)
_WALK = RandomWalkParams()


_world = box_world


_PILLAR = Obstacle("pillar", ((2.8, 2.8), (3.2, 2.8), (3.2, 3.2), (2.8, 3.2)), 2.6, _PAINT)
ROOM = faces_from_world(_world(_PILLAR))
OPEN = faces_from_world(_world(walls=False))


def _walk(faces: Faces, n: int, seed: int) -> tuple[list[Command], list[RobotState]]:
    rng = np.random.default_rng(seed)
    params = RobotParams()
    state = spawn(Pose2D(2.0, 2.0, 0.0), params, rng)
    commands: list[Command] = []
    states: list[RobotState] = []
    for _ in range(n):
        command = random_walk(state, faces, _WALK, params, rng)
        state = execute(state, command, faces, params, rng)
        commands.append(command)
        states.append(state)
    return commands, states


# --- random walk ------------------------------------------------------------------------------


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_random_walk_never_bumps_in_a_small_room(seed: int) -> None:
    commands, states = _walk(ROOM, 500, seed)
    assert not any(s.bumped for s in states)
    kinds = Counter(c.kind for c in commands)
    # in a 4 m room the walk spends much time at a wall, where straight draws become turns
    # (about 31 % straight with these seeds); the 66 % shows in the open, below
    assert 0.2 < kinds[CommandKind.MOVE] / len(commands) < _WALK.straight_probability
    assert {c.amount for c in commands if c.kind is CommandKind.MOVE} == {0.5}
    assert {round(math.degrees(c.amount), 9) for c in commands if c.kind is CommandKind.TURN} == {50.0, -50.0}
    assert states[-1].travelled_m > 40.0


def test_random_walk_goes_straight_66_percent_of_the_time_in_the_open() -> None:
    commands, _ = _walk(OPEN, 500, seed=7)
    share = sum(c.kind is CommandKind.MOVE for c in commands) / len(commands)
    # binomial std for 500 draws at p = 0.66 is 0.021
    assert share == pytest.approx(_WALK.straight_probability, abs=0.06)
    turns = [c.amount for c in commands if c.kind is CommandKind.TURN]
    assert sum(a > 0 for a in turns) / len(turns) == pytest.approx(0.5, abs=0.1)


def test_random_walk_turns_when_facing_a_wall() -> None:
    rng = np.random.default_rng(0)
    state = spawn(Pose2D(3.5, 1.0, 0.0), _QUIET, rng)  # 0.5 m from the east wall, facing it
    assert not path_is_clear(state.pose, _WALK.straight_m, ROOM, _QUIET)
    commands = [random_walk(state, ROOM, _WALK, _QUIET, rng) for _ in range(50)]
    assert all(c.kind is CommandKind.TURN for c in commands)


def test_random_walk_is_reproducible() -> None:
    assert _walk(ROOM, 50, seed=3) == _walk(ROOM, 50, seed=3)


# --- waypoints --------------------------------------------------------------------------------


def test_commands_to_waypoint_hand_computed() -> None:
    commands = commands_to_waypoint(Pose2D(0.0, 0.0, 0.0), (0.0, 1.2), step_m=0.5)
    assert [c.kind for c in commands] == [CommandKind.TURN] + [CommandKind.MOVE] * 3
    assert commands[0].amount == pytest.approx(math.pi / 2)
    assert [c.amount for c in commands[1:]] == pytest.approx([0.5, 0.5, 0.2])


def test_commands_to_waypoint_skips_needless_commands() -> None:
    assert commands_to_waypoint(Pose2D(1.0, 1.0, 0.3), (1.0, 1.0)) == []
    straight = commands_to_waypoint(Pose2D(0.0, 0.0, 0.0), (1.0, 0.0), step_m=0.5)
    assert straight == [Command(CommandKind.MOVE, 0.5), Command(CommandKind.MOVE, 0.5)]


def test_commands_to_waypoint_bad_input() -> None:
    with pytest.raises(InputError, match="step_m"):
        commands_to_waypoint(Pose2D(0, 0, 0), (1.0, 0.0), step_m=0.0)
    with pytest.raises(InputError, match="waypoint"):
        commands_to_waypoint(Pose2D(0, 0, 0), (math.nan, 0.0))


_COORD = st.floats(-20.0, 20.0, allow_nan=False)


@given(
    start=st.tuples(_COORD, _COORD, st.floats(-math.pi, math.pi)),
    waypoint=st.tuples(_COORD, _COORD),
    step_m=st.floats(0.05, 2.0),
)
def test_commands_to_waypoint_reach_it_in_short_moves(
    start: tuple[float, float, float], waypoint: tuple[float, float], step_m: float
) -> None:
    pose = Pose2D(*start)
    commands = commands_to_waypoint(pose, waypoint, step_m)
    end = planned_pose(pose, commands)
    assert math.hypot(end.x_m - waypoint[0], end.y_m - waypoint[1]) < 1e-9
    moves = [c.amount for c in commands if c.kind is CommandKind.MOVE]
    assert all(0.0 < m <= step_m for m in moves)
    assert sum(c.kind is CommandKind.TURN for c in commands) <= 1


def test_route_commands_visit_every_waypoint_on_the_simulated_robot() -> None:
    waypoints = [(3.0, 1.0), (3.0, 2.2), (1.0, 3.0), (1.0, 1.0)]
    rng = np.random.default_rng(0)
    state = spawn(Pose2D(1.0, 1.0, 0.0), _QUIET, rng)
    commands = list(route_commands(state.pose, waypoints, step_m=0.5))
    assert all(c.amount <= 0.5 for c in commands if c.kind is CommandKind.MOVE)
    for command in commands:
        state = execute(state, command, ROOM, _QUIET, rng)
        assert not state.bumped
    assert (state.pose.x_m, state.pose.y_m) == pytest.approx(waypoints[-1], abs=1e-9)
    expected_m = 2.0 + 1.2 + math.hypot(2.0, 0.8) + 2.0
    assert state.travelled_m == pytest.approx(expected_m)


def test_route_commands_plan_from_the_planned_pose_not_the_true_one() -> None:
    # the generator never sees the robot: its legs chain from where the previous leg should end
    commands = list(route_commands(Pose2D(0.0, 0.0, 0.0), [(1.0, 0.0), (1.0, 1.0)], step_m=1.0))
    assert [c.kind for c in commands] == [CommandKind.MOVE, CommandKind.TURN, CommandKind.MOVE]
    assert [c.amount for c in commands] == pytest.approx([1.0, math.pi / 2, 1.0])
