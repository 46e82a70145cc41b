"""Exploration ([S08] Alg. 1 and [M07]'s random walk) over the Robot protocol, and its coverage score."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
from synthetic import box_world

from imgnav.adapters.world_files import load_world
from imgnav.control.anchor import AnchoredRobot
from imgnav.control.explore import ExploreEnd, ExplorePolicy, _stop_where_broken_off, explore, servo_route
from imgnav.control.explore_frontier import (
    CLOSER_M,
    contact_distance_m,
    free_distance_m,
    near_range_m,
    range_at,
    seen_range_m,
)
from imgnav.control.explore_run import ExploreRun
from imgnav.errors import ConfigError, InputError
from imgnav.evaluation.explore import FloorGrid, free_floor_grid, score_exploration, seen_cells
from imgnav.params import Params
from imgnav.session import CameraCalibration, Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import Material, MaterialKind, Obstacle


def _params(max_stops: int) -> Params:
    p = Params()
    return dataclasses.replace(p, explore=dataclasses.replace(p.explore, max_stops=max_stops))


@pytest.mark.slow  # a minute: the box explored end to end; tests/api/test_replay.py runs a 20-stop lab exploration
def test_frontier_explores_a_box_fully_without_collision() -> None:
    world = box_world(size_m=3.0)
    robot = SimRobot(world, start=Pose2D(0.8, 1.5, 0.0), seed=0)
    result = explore(robot, _params(60), ExplorePolicy.FRONTIER, body=robot.model)
    assert result.reason is ExploreEnd.EXPLORED
    assert result.collisions == 0 and robot.collisions == 0
    assert len(result.graph.nodes) == len(result.stops) >= 2
    score = score_exploration(result, world, robot.model.camera_height_m)
    assert score.coverage >= 0.9


def test_random_walk_runs_to_its_stop_limit() -> None:
    robot = SimRobot(box_world(size_m=3.0), start=Pose2D(1.5, 1.5, 0.0), seed=1)
    result = explore(robot, _params(5), ExplorePolicy.RANDOM, rng=np.random.default_rng(3))
    assert result.reason is ExploreEnd.MAX_STOPS
    assert len(result.stops) == len(result.graph.nodes) == 5
    assert result.collisions == 0
    assert result.policy is ExplorePolicy.RANDOM


def test_unknown_policy_is_a_config_error() -> None:
    robot = SimRobot(box_world(size_m=3.0), start=Pose2D(1.5, 1.5, 0.0))
    with pytest.raises(ConfigError, match="policy"):
        explore(robot, _params(1), "spiral")  # type: ignore[arg-type]


def test_free_floor_grid_removes_obstacles() -> None:
    block = Obstacle(
        "block", ((1.0, 1.0), (2.0, 1.0), (2.0, 2.0), (1.0, 2.0)), 0.5, Material(MaterialKind.METAL, (0.5,) * 3)
    )
    grid = free_floor_grid(box_world(block, size_m=4.0), cell_m=0.1)
    assert grid.area_m2 == pytest.approx(16.0 - 1.0, abs=1e-6)
    with pytest.raises(InputError):
        free_floor_grid(box_world(walls=False))
    with pytest.raises(InputError):
        free_floor_grid(box_world(), cell_m=0.0)


def test_seen_cells_hand_made_view() -> None:
    """Only the optical-axis pixel is floor: the cell at d = h cot(beta) ahead is seen, nothing else."""
    calib = CameraCalibration.from_fov(65, 49, math.radians(50.0))
    h, beta = 0.4, math.radians(30.0)
    mask = np.zeros((49, 65), dtype=bool)
    mask[round(calib.cy), round(calib.cx)] = True
    yaw, pan = math.radians(90.0), math.radians(-90.0)  # camera heading along world +x
    frame = Frame("f", 0, np.zeros((49, 65, 3), np.uint8), calib, HeadAngles(pan, beta), Pose2D(1.0, 2.0, yaw),
                  GroundTruth(pose=Pose2D(1.0, 2.0, yaw), floor_mask=mask))  # fmt: skip
    d = h / math.tan(beta)
    centres = np.array([[1.0 + d, 2.0], [1.0 - d, 2.0], [1.0, 2.0 + d], [1.0 + d, 2.3]])
    seen = seen_cells(FloorGrid(centres, 0.05), frame, h)
    assert seen.tolist() == [True, False, False, False]


def test_seen_range_and_free_distance_hand_cases() -> None:
    calib = CameraCalibration.from_fov(320, 240, math.radians(50.0))
    top = math.atan((-0.5 - calib.cy) / calib.fy)
    assert seen_range_m(calib, math.radians(30.0), 0.4) == pytest.approx(0.4 / math.tan(math.radians(30.0) + top))
    # a wall 1 m ahead across the whole plot: the perpendicular distance is 1 / cos(theta)
    angles = np.arange(-60, 61) * math.radians(1.0)
    polar = PolarRange(float(angles[0]), math.radians(1.0), (1.0 / np.cos(angles)).astype(np.float32), 10.0)
    assert free_distance_m(polar, 0.0, 0.3, 2.0) == pytest.approx(1.0, abs=1e-5)
    assert range_at(polar, 0.0) == pytest.approx(1.0)
    assert math.isnan(range_at(polar, math.radians(90.0)))
    free = PolarRange(-1.0, 0.01, np.full(200, np.inf, np.float32), 10.0)
    assert free_distance_m(free, 0.0, 0.3, 2.0) == pytest.approx(2.0 * math.cos(math.asin(0.15)), abs=0.01)


def test_a_point_the_body_stands_inside_the_clearance_of_blocks_only_drives_that_come_nearer() -> None:
    # lab seed 3's pocket: a cabinet's point 0.262 m from the centre (radius 0.2 + clearance 0.1 = 0.3),
    # 0.254 m across the way out: every way out's band held it
    here, half, keep = Pose2D(0.0, 0.0, 0.0), 0.3, 0.25
    point = [(0.064, 0.254)]
    assert contact_distance_m(point, here, 0.0, half) == pytest.approx(0.064)  # less half: blocked
    assert contact_distance_m(point, here, 0.0, half, keep) == math.inf  # it comes 0.008 m nearer: allowed
    towards = math.atan2(0.254, 0.064)
    near = math.hypot(0.064, 0.254)
    ahead = contact_distance_m(point, here, towards, half, keep) - half  # straight at it: no nearer than keep
    assert ahead == pytest.approx(near - keep, abs=1e-9)
    edge = [(0.29, 0.0)]  # just inside the clearance, straight ahead: CLOSER_M nearer
    assert contact_distance_m(edge, here, 0.0, half, keep) - half == pytest.approx(CLOSER_M, abs=1e-9)
    beside = [(0.05, 0.21)]  # nearer than keep already: no nearer at all
    assert contact_distance_m(beside, here, 0.0, half, keep) - half < 0.0
    far = [(0.5, 0.1)]  # outside the clearance: as without keep
    assert contact_distance_m(far, here, 0.0, half, keep) == contact_distance_m(far, here, 0.0, half) == 0.5


def test_a_blocked_bin_beside_the_drive_stops_it_at_the_views_near_edge() -> None:
    # lab seed 0 bumped a chair corner 28 deg left of the drive, 0.34 m off: the view's bottom-left
    # columns were not floor (range 0), which lies on no point ahead of the robot
    calib = CameraCalibration.from_fov(320, 240, math.radians(50.0))
    near = near_range_m(calib, math.radians(30.0), 0.4)
    bottom = math.atan((239.5 - calib.cy) / calib.fy)
    assert near == pytest.approx(0.4 / math.tan(math.radians(30.0) + bottom))
    angles = np.arange(-25, 35) * math.radians(1.0)
    ranges = np.where(angles > math.radians(26.0), 0.0, 1.5).astype(np.float32)
    polar = PolarRange(float(angles[0]), math.radians(1.0), ranges, 10.0)
    assert free_distance_m(polar, 0.0, 0.3, 2.0) > 1.0  # read as before: the obstacle is nowhere ahead
    assert free_distance_m(polar, 0.0, 0.3, 2.0, near) == pytest.approx(near * math.cos(math.radians(34.0)), abs=1e-3)
    assert free_distance_m(polar, math.radians(-40.0), 0.3, 2.0, near) > 1.0  # a drive away from it is free


def test_servo_route_returns_to_the_first_node_by_look_and_move() -> None:
    robot = SimRobot(load_world("lab"), seed=0)  # textured: the plain box world gives P3P too few points
    result = explore(robot, _params(3), ExplorePolicy.FRONTIER, body=robot.model)
    assert len(result.graph.nodes) == 3
    first = result.stops[0].observation.panorama[0].truth
    assert first is not None and first.pose is not None
    outcome = servo_route(robot, result.graph, [2, 1, 0], result_params := _params(3))
    assert outcome.reached and not outcome.bumped and outcome.driven_m > 0.3
    end = robot.true_pose
    assert math.hypot(end.x_m - first.pose.x_m, end.y_m - first.pose.y_m) <= result_params.servo.tolerance_m + 0.1


def _heading_error_deg(params: Params) -> float:
    """corridor-t seed 1 (a robot whose wheels turn it right as it drives): 12 stops 0.5 m apart straight up
    the stem, made as exploration makes them; the last stop's map heading error, degrees."""
    robot = SimRobot(load_world("corridor-t"), seed=1)
    run = ExploreRun(AnchoredRobot(robot), params, robot.model)
    here = run.stop(None)
    for _ in range(12):
        run.move(0.5)
        here = run.stop(here.node)
    last = here.observation
    truth = last.panorama[0].truth
    assert truth is not None and truth.pose is not None and run.graph.nodes[-1].odom == last.odom
    return abs(math.degrees(math.remainder(truth.pose.yaw_rad - last.odom.yaw_rad, math.tau)))


@pytest.mark.slow  # half a minute, of explore.visual_heading, which is off by default
def test_the_essential_matrix_s_turn_between_stops_keeps_the_heading_the_wheels_lose() -> None:
    base = _params(13)
    on = dataclasses.replace(base, explore=dataclasses.replace(base.explore, visual_heading=True))
    off = dataclasses.replace(base, explore=dataclasses.replace(base.explore, visual_heading=False))
    wheels, seen = _heading_error_deg(off), _heading_error_deg(on)
    assert wheels > 1.5  # 6 m straight up the stem: the wheels' heading is off by 2 deg...
    assert seen < 0.5  # ...the stops' essential matrices keep it within a fraction of one


@pytest.mark.slow  # 8 s in the simulator; the policy tests check Backtrack and Done in ms
def test_a_run_whose_open_frontiers_no_route_reaches_ends_no_route(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setattr("imgnav.control.explore.backtrack_route", lambda *_: None)  # no leg leads anywhere
    monkeypatch.setattr("imgnav.control.explore._straight_at_nearest", lambda run, here: None)  # nor a straight step
    robot = SimRobot(box_world(size_m=2.0), start=Pose2D(0.6, 1.0, 0.0), seed=0)
    result = explore(robot, _params(60), ExplorePolicy.FRONTIER, body=robot.model)
    assert result.reason is ExploreEnd.NO_ROUTE  # frontiers were open elsewhere: given up, not explored
    assert len(result.stops) < 60


def test_a_route_broken_off_halfway_links_its_stop_by_a_driven_leg_not_a_revisit() -> None:
    sim = SimRobot(load_world("lab"), start=Pose2D(5.0, 2.0, 0.0), seed=0)
    run = ExploreRun(AnchoredRobot(sim), _params(10), sim.model)
    run.stop(None)  # node 0
    run.move(0.5)
    run.stop(0)  # node 1, 0.5 m on
    run.robot.turn(math.pi)
    run.move(0.3)  # a route back to node 0 broke off 0.2 m short of it
    halfway = _stop_where_broken_off(run, [1, 0])
    assert halfway.node == 2 and (0, 2) in run.driven and (0, 2) not in run.same_place  # the way back is a leg
    run.move(0.17)
    revisit = _stop_where_broken_off(run, [2, 0])
    assert revisit.node == 3 and (0, 3) in run.same_place  # 0.03 m from node 0's place: a revisit


def test_with_no_route_to_an_open_frontier_the_robot_steps_straight_at_the_nearest(
        monkeypatch: pytest.MonkeyPatch) -> None:  # fmt: skip
    monkeypatch.setattr("imgnav.control.explore.backtrack_route", lambda *_: None)  # no leg leads anywhere
    world = box_world(size_m=2.0)

    def run() -> tuple[int, float]:
        robot = SimRobot(world, start=Pose2D(1.0, 1.0, 0.0), seed=0)
        result = explore(robot, _params(60), ExplorePolicy.FRONTIER, body=robot.model)
        assert result.collisions == 0
        return len(result.stops), score_exploration(result, world, robot.model.camera_height_m).coverage

    stepped = run()
    monkeypatch.setattr("imgnav.control.explore._straight_at_nearest", lambda run, here: None)
    given_up = run()  # the premise: without the straight steps it gives the frontiers up at once
    assert stepped[0] > given_up[0] and stepped[1] > given_up[1] + 0.02
