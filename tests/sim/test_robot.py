"""The simulated robot body: kinematics, noisy odometry, collisions, head limits."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st
from synthetic import PAINT, box_world

from imgnav.errors import CalibrationError, ConfigError, InputError
from imgnav.robot import RobotModel
from imgnav.session.model import Pose2D
from imgnav.sim.geometry import Faces, distance_to_faces, faces_from_world
from imgnav.sim.robot import (
    RobotParams,
    RobotState,
    collides,
    move,
    point_head,
    pose_from_wheels,
    spawn,
    turn,
    wrap_angle,
)
from imgnav.sim.world import Obstacle

_PAINT = PAINT
_QUIET = RobotParams(wheel_scale_std=0.0, wheel_noise_std_per_sqrt_m=0.0)


_world = box_world


_CRATE = Obstacle("crate", ((2.5, 1.5), (3.0, 1.5), (3.0, 2.5), (2.5, 2.5)), 0.5, _PAINT)
BOX = faces_from_world(_world())
BOX_WITH_CRATE = faces_from_world(_world(_CRATE))
OPEN = faces_from_world(_world(walls=False))


def _robot(x: float, y: float, yaw: float, params: RobotParams = _QUIET, seed: int = 0) -> RobotState:
    return spawn(Pose2D(x, y, yaw), params, np.random.default_rng(seed))


def _position_error_m(state: RobotState) -> float:
    return math.hypot(state.odom.x_m - state.pose.x_m, state.odom.y_m - state.pose.y_m)


# --- kinematics -------------------------------------------------------------------------------


def test_move_one_metre_at_yaw_90_deg_ends_one_metre_north() -> None:
    state = move(_robot(2.0, 1.0, math.pi / 2), 1.0, BOX, _QUIET, np.random.default_rng(1))
    assert (state.pose.x_m, state.pose.y_m) == pytest.approx((2.0, 2.0), abs=1e-12)
    assert state.pose.yaw_rad == math.pi / 2
    assert state.travelled_m == 1.0
    assert not state.bumped


def test_move_backwards() -> None:
    state = move(_robot(2.0, 2.0, 0.0), -0.5, BOX, _QUIET, np.random.default_rng(1))
    assert (state.pose.x_m, state.pose.y_m) == pytest.approx((1.5, 2.0))
    assert state.odom.x_m == pytest.approx(1.5)
    assert state.travelled_m == 0.5


def test_turn_wraps_yaw_to_half_open_interval() -> None:
    rng = np.random.default_rng(1)
    state = turn(_robot(2.0, 2.0, 3.0), 1.0, BOX, _QUIET, rng)
    assert state.pose.yaw_rad == pytest.approx(4.0 - 2 * math.pi)
    assert turn(_robot(2.0, 2.0, math.pi / 2), math.pi / 2, BOX, _QUIET, rng).pose.yaw_rad == pytest.approx(math.pi)
    assert turn(_robot(2.0, 2.0, 0.0), -math.pi, BOX, _QUIET, rng).pose.yaw_rad == math.pi
    assert (state.pose.x_m, state.pose.y_m) == (2.0, 2.0)
    assert state.travelled_m == 0.0


@given(st.floats(-100.0, 100.0, allow_nan=False))
def test_wrap_angle_lands_in_half_open_interval(angle: float) -> None:
    wrapped = wrap_angle(angle)
    assert -math.pi < wrapped <= math.pi
    assert math.cos(wrapped) == pytest.approx(math.cos(angle), abs=1e-9)
    assert math.sin(wrapped) == pytest.approx(math.sin(angle), abs=1e-9)


def test_pose_from_wheels_hand_computed() -> None:
    # equal wheels: straight; opposite wheels: turn in place by (dr - dl) / b
    assert pose_from_wheels(Pose2D(0, 0, 0), 1.0, 1.0, 0.5) == Pose2D(1.0, 0.0, 0.0)
    spun = pose_from_wheels(Pose2D(0, 0, 0), -0.25, 0.25, 0.5)
    assert (spun.x_m, spun.y_m, spun.yaw_rad) == pytest.approx((0.0, 0.0, 1.0))
    # an arc: d = 1, dtheta = 0.4 / 0.4 = 1 rad, midpoint heading 0.5 rad
    arc = pose_from_wheels(Pose2D(0, 0, 0), 0.8, 1.2, 0.4)
    assert (arc.x_m, arc.y_m, arc.yaw_rad) == pytest.approx((math.cos(0.5), math.sin(0.5), 1.0))


def test_spawn_draws_scale_errors_from_the_generator() -> None:
    a = spawn(Pose2D(1, 1, 0), RobotParams(), np.random.default_rng(5))
    b = spawn(Pose2D(1, 1, 0), RobotParams(), np.random.default_rng(5))
    c = spawn(Pose2D(1, 1, 0), RobotParams(), np.random.default_rng(6))
    assert a == b
    assert a.wheel_scale != c.wheel_scale
    assert a.odom == a.pose
    assert spawn(Pose2D(1, 1, 0), _QUIET, np.random.default_rng(5), odom=Pose2D(0, 0, 0)).odom == Pose2D(0, 0, 0)


def test_bad_input_raises() -> None:
    state, rng = _robot(2.0, 2.0, 0.0), np.random.default_rng(0)
    with pytest.raises(InputError, match="finite"):
        move(state, math.nan, BOX, _QUIET, rng)
    with pytest.raises(InputError, match="finite"):
        turn(state, math.inf, BOX, _QUIET, rng)
    with pytest.raises(CalibrationError, match="robot_width_m"):
        RobotParams(body=RobotModel(robot_width_m=0.0))
    with pytest.raises(ConfigError, match="wheel_noise_std_per_sqrt_m"):
        RobotParams(wheel_noise_std_per_sqrt_m=-1.0)


# --- odometry ---------------------------------------------------------------------------------


def _square_route(
    state: RobotState, faces: Faces, params: RobotParams, rng: np.random.Generator, sides: int
) -> RobotState:
    """Sides of a 2 m x 2 m square in 0.5 m moves, turning left 90 deg after each (8 m a lap)."""
    for _side in range(sides):
        for _step in range(4):
            state = move(state, 0.5, faces, params, rng)
        state = turn(state, math.pi / 2, faces, params, rng)
    return state


def test_zero_noise_odometry_equals_truth_after_a_long_square_route() -> None:
    state = _square_route(_robot(1.0, 1.0, 0.0), BOX, _QUIET, np.random.default_rng(2), sides=40)
    assert state.travelled_m == pytest.approx(80.0)
    assert not state.bumped
    assert (state.odom.x_m, state.odom.y_m) == pytest.approx((state.pose.x_m, state.pose.y_m), abs=1e-9)
    assert wrap_angle(state.odom.yaw_rad - state.pose.yaw_rad) == pytest.approx(0.0, abs=1e-9)
    assert (state.pose.x_m, state.pose.y_m) == pytest.approx((1.0, 1.0), abs=1e-9)


def _drift_after_20_m(noise_factor: float, seed: int) -> float:
    defaults = RobotParams()
    params = RobotParams(
        wheel_scale_std=noise_factor * defaults.wheel_scale_std,
        wheel_noise_std_per_sqrt_m=noise_factor * defaults.wheel_noise_std_per_sqrt_m,
    )
    rng = np.random.default_rng(seed)
    state = spawn(Pose2D(1.0, 1.0, 0.0), params, rng)
    state = _square_route(state, BOX, params, rng, sides=10)  # 20 m
    assert state.travelled_m == pytest.approx(20.0)
    assert not state.bumped
    return _position_error_m(state)


def test_odometry_drifts_visibly_and_grows_with_the_noise() -> None:
    seeds = range(8)
    drift_1x = np.mean([_drift_after_20_m(1.0, s) for s in seeds])
    drift_4x = np.mean([_drift_after_20_m(4.0, s) for s in seeds])
    assert drift_1x > 0.05
    assert drift_4x > 1.5 * drift_1x


# --- collisions -------------------------------------------------------------------------------


def test_driving_into_a_wall_stops_at_the_radius_and_bumps() -> None:
    params = RobotParams()
    state = _robot(2.0, 2.0, 0.0, params, seed=3)
    state = move(state, 5.0, BOX, params, np.random.default_rng(4))
    assert state.bumped
    gap_m = 4.0 - state.pose.x_m
    assert params.body.radius_m <= gap_m < params.body.radius_m + params.collision_step_m
    assert state.travelled_m == pytest.approx(state.pose.x_m - 2.0)
    # the encoders saw only the travelled part (a few mm of noise, not the 3.2 m left over)
    assert state.odom.x_m == pytest.approx(state.pose.x_m, abs=0.05)
    # the next free move clears the flag
    assert not move(state, -0.5, BOX, params, np.random.default_rng(5)).bumped


def test_driving_into_an_obstacle_stops_outside_it() -> None:
    state = move(_robot(1.0, 2.0, 0.0), 3.0, BOX_WITH_CRATE, _QUIET, np.random.default_rng(0))
    assert state.bumped
    assert state.pose.x_m == pytest.approx(2.5 - _QUIET.body.radius_m, abs=_QUIET.collision_step_m)
    assert state.odom == state.pose
    point = np.array([[state.pose.x_m, state.pose.y_m]])
    assert distance_to_faces(BOX_WITH_CRATE, point)[0] >= _QUIET.body.radius_m


def test_standing_inside_an_obstacle_counts_as_collision() -> None:
    assert collides(BOX_WITH_CRATE, np.array([[2.75, 2.0], [1.0, 1.0]]), 0.2).tolist() == [True, False]
    # a robot spawned inside cannot drive
    state = move(_robot(2.75, 2.0, 0.0), 0.01, BOX_WITH_CRATE, _QUIET, np.random.default_rng(0))
    assert state.bumped
    assert state.pose.x_m == 2.75


@given(
    x=st.floats(0.3, 3.7),
    y=st.floats(0.3, 3.7),
    yaw=st.floats(-math.pi, math.pi),
    distance=st.floats(-6.0, 6.0),
)
def test_never_ends_inside_an_obstacle_or_a_wall(x: float, y: float, yaw: float, distance: float) -> None:
    start = np.array([[x, y]])
    if collides(BOX_WITH_CRATE, start, _QUIET.body.radius_m)[0]:
        return
    state = move(_robot(x, y, yaw), distance, BOX_WITH_CRATE, _QUIET, np.random.default_rng(0))
    assert not collides(BOX_WITH_CRATE, np.array([[state.pose.x_m, state.pose.y_m]]), _QUIET.body.radius_m)[0]


def test_turning_against_a_wall_never_collides() -> None:
    state = move(_robot(2.0, 2.0, 0.0), 5.0, BOX, _QUIET, np.random.default_rng(0))
    turned = turn(state, math.pi, BOX, _QUIET, np.random.default_rng(0))
    assert not turned.bumped
    assert (turned.pose.x_m, turned.pose.y_m) == (state.pose.x_m, state.pose.y_m)


def test_open_world_never_collides() -> None:
    state = move(_robot(0.0, 0.0, 0.3), 100.0, OPEN, _QUIET, np.random.default_rng(0))
    assert not state.bumped
    assert state.travelled_m == 100.0


# --- head -------------------------------------------------------------------------------------


def test_point_head_within_limits() -> None:
    state = point_head(_robot(2, 2, 0), math.radians(-170), math.radians(60), _QUIET)
    assert (state.head.pan_rad, state.head.tilt_rad) == (math.radians(-170), math.radians(60))


@pytest.mark.parametrize(
    ("pan_deg", "tilt_deg", "limit"), [(171, 0, "pan"), (-180, 0, "pan"), (0, 61, "tilt"), (0, -31, "tilt")]
)
def test_point_head_outside_limits_raises(pan_deg: float, tilt_deg: float, limit: str) -> None:
    with pytest.raises(InputError, match=f"{limit} limits"):
        point_head(_robot(2, 2, 0), math.radians(pan_deg), math.radians(tilt_deg), _QUIET)


def test_point_head_rejects_nan() -> None:
    with pytest.raises(InputError, match="finite"):
        point_head(_robot(2, 2, 0), math.nan, 0.0, _QUIET)
