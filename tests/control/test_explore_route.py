"""Backtracking: the visual heading fix, revisit legs, and frontiers blocked from one node but open from another."""

from __future__ import annotations

import dataclasses
import math

import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control import explore_route
from imgnav.control.explore import ExplorePolicy, explore
from imgnav.control.explore_frontier import FrontierBook
from imgnav.control.explore_route import follow_route
from imgnav.control.heading import heading_drift_rad
from imgnav.graph.features import SiftExtractor
from imgnav.params import ExploreParams, Params
from imgnav.perception.frontier import Frontier
from imgnav.robot import Motion, RobotModel
from imgnav.session import CameraCalibration, Frame, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.sim.sim_robot import SimRobot


class DriftingOdometry:
    """A simulated robot whose odometry heading is off by ``error_rad`` more than the simulator's own
    (the robot interface's layer above is under test: the heading fix)."""

    def __init__(self, robot: SimRobot) -> None:
        self.robot, self.error_rad = robot, 0.0
        self.shift_xy = (0.0, 0.0)  # ...and its position off by this much
        self.turn_slip = 0.0  # a turn of a turns a * (1 + slip); the odometry reports a

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        return self.robot.capture(pan_rad, tilt_rad)

    def move(self, distance_m: float) -> Motion:
        return self.robot.move(distance_m)

    def turn(self, angle_rad: float) -> Motion:
        self.error_rad -= angle_rad * self.turn_slip
        return self.robot.turn(angle_rad * (1.0 + self.turn_slip))

    def odometry(self) -> Pose2D:
        odom = self.robot.odometry()
        return Pose2D(odom.x_m + self.shift_xy[0], odom.y_m + self.shift_xy[1], odom.yaw_rad + self.error_rad)

    def stop(self) -> None:
        self.robot.stop()


def _short_run(stops: int) -> tuple[SimRobot, DriftingOdometry, Params, object]:
    p = Params()
    params = dataclasses.replace(p, explore=dataclasses.replace(p.explore, max_stops=stops))
    sim = SimRobot(load_world("lab"), seed=0)
    robot = DriftingOdometry(sim)
    result = explore(robot, params, ExplorePolicy.FRONTIER, body=sim.model)
    return sim, robot, params, result


@pytest.mark.parametrize("error_deg", [0.0, 6.0, -9.0])
def test_the_heading_drift_since_a_node_is_measured_from_one_view(error_deg: float) -> None:
    _, robot, params, result = _short_run(2)
    last = len(result.graph.nodes) - 1  # the robot stands at its last node
    robot.turn(math.radians(30.0))
    robot.error_rad = math.radians(error_deg)  # the odometry now believes a turn of 30 + error
    drift = heading_drift_rad(robot, result.graph, last, SiftExtractor(params.features), params)
    assert drift is not None
    assert drift == pytest.approx(math.radians(-error_deg), abs=math.radians(1.0))


def test_a_route_is_driven_back_despite_a_heading_error() -> None:
    sim, robot, params, result = _short_run(3)
    first = result.stops[0].observation.panorama[0].truth
    assert first is not None and first.pose is not None
    robot.error_rad = math.radians(12.0)  # the odometry's heading drifted since the robot was at node 1
    outcome = follow_route(robot, result.graph, [2, 1, 0], params)
    assert outcome.reached and not outcome.bumped
    end = sim.true_pose
    assert math.hypot(end.x_m - first.pose.x_m, end.y_m - first.pose.y_m) < 0.2


def _end_error_m(sim: SimRobot, result: object, node: int) -> float:
    truth = result.stops[node].observation.panorama[0].truth  # type: ignore[attr-defined]
    assert truth is not None and truth.pose is not None
    return math.hypot(sim.true_pose.x_m - truth.pose.x_m, sim.true_pose.y_m - truth.pose.y_m)


def test_the_heading_a_turn_drifts_is_measured_after_the_turn() -> None:
    sim, robot, params, result = _short_run(3)
    robot.turn_slip = 0.12  # the route starts with a half turn: 20 deg more than the odometry says
    outcome = follow_route(robot, result.graph, [2, 1, 0], params)
    assert outcome.reached and not outcome.bumped
    assert _end_error_m(sim, result, 0) < 0.2


@pytest.mark.parametrize("locate", [True, False])
def test_a_look_at_each_legs_end_takes_out_the_sideways_drift(locate: bool, monkeypatch: pytest.MonkeyPatch) -> None:
    sim, robot, params, result = _short_run(3)
    before = sim.odometry()
    robot.turn(math.pi / 2.0)  # 0.3 m to the side of node 2, and the odometry never knew
    sim.move(0.3)
    robot.turn(-math.pi / 2.0)
    after = sim.odometry()
    robot.shift_xy = (before.x_m - after.x_m, before.y_m - after.y_m)
    robot.error_rad = before.yaw_rad - after.yaw_rad
    if not locate:  # the look finds nothing (the premise: the odometry alone ends the leg off by the shift)
        monkeypatch.setattr(explore_route, "_locate", lambda *_: None)
    outcome = follow_route(robot, result.graph, [2, 1], params)
    assert outcome.reached and not outcome.bumped
    error = _end_error_m(sim, result, 1)
    assert (error < 0.12) if locate else (error > 0.2)


def test_a_revisit_leg_is_not_driven() -> None:
    sim, robot, params, result = _short_run(2)
    before = sim.travelled_m
    outcome = follow_route(robot, result.graph, [1, 0], params, same_place={(0, 1)})
    assert outcome.reached and outcome.driven_m == 0.0 and sim.travelled_m == before


def _plot(free_m: float) -> PolarRange:
    """A full-circle plot free to ``free_m`` all round."""
    import numpy as np

    n = 360
    return PolarRange(-math.pi, 2 * math.pi / n, np.full(n, free_m, np.float32), 10.0)


def test_a_frontier_blocked_at_its_node_stays_open_for_a_node_that_sees_the_way_free() -> None:
    book = FrontierBook(ExploreParams(), RobotModel().radius_m, seen_m=3.0)
    book.add_stop(Pose2D(0.0, 0.0, 0.0), _plot(0.5), [Frontier(0.0, 2.0, -0.3, 0.3, 0.6)])
    frontier = book.frontiers[0]
    frontier.blocked_at.add(0)
    assert book.open_nodes() == [] and not frontier.open  # nothing else leads there: given up
    frontier.open = True
    book.add_stop(Pose2D(0.0, 1.0, 0.0), _plot(2.2), [])  # node 1 sees the way to the target (1.97 m) free
    assert book.open_nodes() == [1] and book.open_at(1) == [frontier] and book.open_at(0) == []
    # a revisit of node 0's place re-detects the blocked frontier: it is not opened again
    assert book.blocked_here(Pose2D(0.05, 0.0, 0.0), frontier.target_xy)
    assert not book.blocked_here(Pose2D(0.0, 1.0, 0.0), frontier.target_xy)


def test_a_view_free_as_far_as_it_sees_explores_only_targets_well_inside_its_reach() -> None:
    params = ExploreParams(seen_beyond_m=0.5)
    book = FrontierBook(params, RobotModel().radius_m, seen_m=2.0)
    book.add_stop(Pose2D(0.0, 0.0, 0.0), _plot(math.inf), [])  # free as far as seen, all round
    assert book.explored((1.4, 0.0), None)  # 0.6 m inside the reach: seen past
    assert not book.explored((1.6, 0.0), None)  # a corridor's mouth 1.6 m off: what lies beyond is unseen
    nearer = FrontierBook(ExploreParams(seen_beyond_m=0.8), RobotModel().radius_m, seen_m=2.0)
    nearer.add_stop(Pose2D(0.0, 0.0, 0.0), _plot(math.inf), [])
    assert not nearer.explored((1.4, 0.0), None)  # seen_beyond_m 0.8: 0.6 m inside is not enough
    book.add_stop(Pose2D(10.0, 0.0, 0.0), _plot(1.9), [])  # a boundary seen at 1.9 m
    assert book.explored((11.3, 0.0), None)  # 0.6 m short of a boundary that was seen: explored
    assert not book.explored((11.5, 0.0), None)  # 0.4 m short of it: not yet


def test_a_boundary_a_stop_measures_is_not_seen_past_by_a_view_farther_from_it() -> None:
    # corridor-t seed 1: a stop 0.5 m back in the stem saw the floor going on where the stop at the
    # mouth saw it end (the cross corridor's vinyl, not yet learnt); the farther view closed the
    # mouth's frontiers and the run ended "explored" at 52 %
    book = FrontierBook(ExploreParams(), RobotModel().radius_m, seen_m=2.1)
    book.add_stop(Pose2D(0.0, 0.0, 0.0), _plot(math.inf), [])  # free as far as seen, all round
    mouth = Frontier(math.radians(35.0), 1.4, 0.0, 1.2, 1.2)  # the floor ends 1.4 m off at 35 deg
    assert book.explored(book.target_from(Pose2D(0.5, 0.0, 0.0), mouth), None)  # the old rule: seen past
    assert book.add_stop(Pose2D(0.5, 0.0, 0.0), _plot(1.4), [mouth]) == 1  # the nearer view decides: open
    frontier = book.frontiers[0]
    assert frontier.open and frontier.boundary is not None
    assert frontier.boundary[1] == pytest.approx(1.4)
    book.add_stop(Pose2D(0.3, -0.1, 0.0), _plot(math.inf), [])  # farther from the boundary again: still open
    assert frontier.open
    near = Pose2D(0.9, 0.3, 0.0)  # a later stop nearer the boundary sees the floor going on: explored
    book.add_stop(near, _plot(math.inf), [])
    assert not frontier.open
