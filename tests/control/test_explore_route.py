"""Backtracking: the visual heading fix, revisit legs, and frontiers blocked from one node but open from another."""

from __future__ import annotations

import dataclasses
import math

import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control.explore import ExplorePolicy, explore
from imgnav.control.explore_frontier import FrontierBook
from imgnav.control.explore_route import follow_route
from imgnav.control.heading import heading_drift_rad
from imgnav.control.robot import Motion, SimRobot
from imgnav.graph.features import SiftExtractor
from imgnav.params import ExploreParams, Params
from imgnav.perception.frontier import Frontier
from imgnav.session import CameraCalibration, Frame, Pose2D
from imgnav.session.polar import PolarRange


class DriftingOdometry:
    """A simulated robot whose odometry heading is off by ``error_rad`` more than the simulator's own
    (the robot interface's layer above is under test: the heading fix)."""

    def __init__(self, robot: SimRobot) -> None:
        self.robot, self.error_rad = robot, 0.0

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        return self.robot.capture(pan_rad, tilt_rad)

    def move(self, distance_m: float) -> Motion:
        return self.robot.move(distance_m)

    def turn(self, angle_rad: float) -> Motion:
        return self.robot.turn(angle_rad)

    def odometry(self) -> Pose2D:
        odom = self.robot.odometry()
        return dataclasses.replace(odom, yaw_rad=odom.yaw_rad + self.error_rad)

    def stop(self) -> None:
        self.robot.stop()


def _short_run(stops: int) -> tuple[SimRobot, DriftingOdometry, Params, object]:
    p = Params()
    params = dataclasses.replace(p, explore=dataclasses.replace(p.explore, max_stops=stops))
    sim = SimRobot(load_world("lab"), seed=0)
    robot = DriftingOdometry(sim)
    result = explore(robot, params, ExplorePolicy.FRONTIER, camera_height_m=sim.camera_height_m)
    return sim, robot, params, result


@pytest.mark.parametrize("error_deg", [0.0, 6.0, -9.0])
def test_the_heading_drift_since_a_node_is_measured_from_one_view(error_deg: float) -> None:
    _, robot, params, result = _short_run(2)
    last = len(result.graph.nodes) - 1  # the robot stands at its last node
    robot.turn(math.radians(30.0))
    robot.error_rad = math.radians(error_deg)  # the odometry now believes a turn of 30 + error
    drift = heading_drift_rad(robot, result.graph, last, SiftExtractor(params.features), params.features)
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
    book = FrontierBook(ExploreParams(), seen_m=3.0)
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
