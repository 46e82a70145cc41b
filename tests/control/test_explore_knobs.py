"""Every exploration knob, counted, and what each one changes: in milliseconds, on stand-ins, no simulator.

The knobs are ``ExploreParams``, ``GuardParams``, ``CaptureParams`` and the module constants of
``imgnav.control`` named in :data:`CONSTANTS`. A knob shown elsewhere names its test in :data:`SHOWN_IN`;
the others are shown here. The robot here is a stand-in (exact odometry on an empty plane, blank frames),
since the layer under test is the decision, not the sensing.
"""

from __future__ import annotations

import dataclasses
import importlib
import math
from pathlib import Path

import numpy as np
import pytest

from imgnav.control import explore, explore_route
from imgnav.control.anchor import STRAIGHT_RAD, AnchoredRobot
from imgnav.control.drive_check import CheckResult
from imgnav.control.explore_frontier import FrontierBook
from imgnav.control.explore_policy import MAX_LEG_FAILURES, DriveTo, backtrack_route, limit
from imgnav.control.explore_records import ExploreEnd
from imgnav.control.heading import MAX_SPREAD_RAD, agreed_turn_rad
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.params import CaptureParams, ExploreParams, GuardParams, Params
from imgnav.perception.frontier import Frontier
from imgnav.robot import Motion, RobotModel
from imgnav.session import CameraCalibration, Frame, Pose2D
from imgnav.session.polar import PolarRange

CONSTANTS = {  # module -> the exploration constants it holds
    "imgnav.control.explore_policy": ("MAX_BLOCKED", "MAX_LEG_FAILURES"),
    "imgnav.control.explore_frontier": ("CLOSER_M",),
    "imgnav.control.explore_route": ("MAX_CORRECTION_M", "MAX_DETOURS", "DETOUR_TURNS_RAD", "DETOUR_M"),
    "imgnav.control.anchor": ("HERE_M", "STRAIGHT_RAD"),
    "imgnav.control.heading": ("MAX_SPREAD_RAD",),
}
KNOB_AIM = 25  # issue 22: at most 25 exploration knobs in all
TESTS = Path(__file__).parent
SHOWN_IN = {  # a knob shown by a test elsewhere: the file and the test's name
    "explore.reached_radius_m": ("test_explore_policy.py", "test_reached_radius_m_is_how_near_a_node_explores"),
    "explore.seen_beyond_m": ("test_explore_policy.py", "test_seen_beyond_m_is_how_far_past_a_target"),
    "explore.min_move_m": ("test_explore_policy.py", "test_step_at_says_blocked_below_the_smallest_move"),
    "explore.clearance_m": ("test_explore.py", "test_seen_range_and_free_distance_hand_cases"),
    "explore.visual_heading": ("test_explore.py", "test_the_essential_matrix_s_turn_between_stops_keeps_the_heading"),
    "explore.backtrack": ("test_explore.py", "test_servo_route_returns_to_the_first_node_by_look_and_move"),
    "capture.stop_spacing_m": ("test_explore_policy.py", "test_the_frontier_nearest_the_heading_is_driven_at_one"),
    "guard.creep_m": ("test_drive_check.py", "test_a_check_that_backs_the_way_it_came_finds_open_floor"),
    "guard.back_within_rad": ("test_drive_check.py", "test_a_creep_goes_back_along_the_line_from_back_from"),
    "guard.back_from_rad": ("test_drive_check.py", "test_a_creep_goes_back_along_the_line_from_back_from"),
    "guard.seen_obstacle_stops": ("test_drive_check.py", "seen_obstacle_stops"),
    "MAX_BLOCKED": ("test_explore_policy.py", "test_a_frontier_blocked_from_enough_nodes_is_given_up"),
    "CLOSER_M": ("test_explore.py", "test_a_point_the_body_stands_inside_the_clearance_of_blocks_only"),
}


def _knobs() -> list[str]:
    stages = (("explore", ExploreParams), ("guard", GuardParams), ("capture", CaptureParams))
    fields = [f"{stage}.{f.name}" for stage, cls in stages for f in dataclasses.fields(cls)]
    return fields + [name for names in CONSTANTS.values() for name in names]


def test_the_exploration_knobs_are_at_most_the_aim_and_each_constant_exists() -> None:
    for module, names in CONSTANTS.items():
        loaded = importlib.import_module(module)
        assert all(hasattr(loaded, name) for name in names), module
    assert len(_knobs()) <= KNOB_AIM


def test_every_knob_is_shown_here_or_by_the_test_it_names() -> None:
    here = Path(__file__).read_text()
    for knob in _knobs():
        if knob in SHOWN_IN:
            file, name = SHOWN_IN[knob]
            assert name in (TESTS / file).read_text(), knob
        else:
            assert f"shows {knob}" in here, f"no test shows what {knob} changes"


# --- the run's limits ------------------------------------------------------------------------------


def test_the_run_ends_at_max_stops_or_max_distance_m() -> None:
    """shows explore.max_stops, shows explore.max_distance_m"""
    p = ExploreParams(max_stops=10, max_distance_m=5.0)
    assert limit(9, 4.9, p) is None
    assert limit(10, 0.0, p) is ExploreEnd.MAX_STOPS
    assert limit(3, 5.0, p) is ExploreEnd.MAX_DISTANCE
    assert limit(3, 5.0, dataclasses.replace(p, max_distance_m=6.0)) is None


# --- backtracking over the legs driven ------------------------------------------------------------------


def _leg(a: int, b: int, length_m: float) -> Edge:
    pose = RelativePose(0.0, 0.0, length_m)
    return Edge(a, b, pose, PoseSource.ODOMETRY, 0, -1, -1, EdgeKind.ROUTE, 0, length_m / 0.3, 100.0)


def _map(legs: list[tuple[int, int, float]]) -> MapGraph:
    graph = MapGraph(builder="sequence")
    for k in range(1 + max(max(a, b) for a, b, _ in legs)):
        graph.add_node(Node(k, (), Pose2D(float(k), 0.0, 0.0), k))
    for a, b, length in legs:
        graph.add_edge(_leg(a, b, length))
    return graph


def test_a_leg_failed_on_max_leg_failures_times_is_planned_over_only_when_nothing_else_leads_there() -> None:
    """shows MAX_LEG_FAILURES"""
    graph = _map([(0, 1, 0.5), (1, 2, 0.5), (0, 3, 0.8), (3, 2, 0.8)])
    driven = set(graph.edges)
    route = backtrack_route(graph, driven, {}, 0, [2])
    assert route is not None and route.nodes == (0, 1, 2)  # the shorter way
    failed = {(1, 2): MAX_LEG_FAILURES - 1}
    assert backtrack_route(graph, driven, failed, 0, [2]).nodes == (0, 1, 2)  # type: ignore[union-attr]
    failed = {(1, 2): MAX_LEG_FAILURES}
    assert backtrack_route(graph, driven, failed, 0, [2]).nodes == (0, 3, 2)  # type: ignore[union-attr]
    chain = {(0, 1), (1, 2)}  # no way round: the failed leg is still planned over...
    assert backtrack_route(graph, chain, failed, 0, [2]).nodes == (0, 1, 2)  # type: ignore[union-attr]
    assert backtrack_route(graph, chain, {(1, 2): 2 * MAX_LEG_FAILURES}, 0, [2]) is None  # ...not twice as often
    assert backtrack_route(graph, {(0, 1)}, {}, 0, [2]) is None  # legs never driven are not planned over


# --- route legs: the side-step and the look at a leg's end ----------------------------------------------

CALIB = CameraCalibration(64, 48, np.array([[60.0, 0.0, 31.5], [0.0, 60.0, 23.5], [0.0, 0.0, 1.0]]), np.zeros(5))


class _Plane:
    """A robot on an empty plane: exact odometry, blank frames (no SIFT), no bumps; it logs its motions."""

    calibration = CALIB

    def __init__(self, pose: Pose2D | None = None) -> None:
        self.pose = pose or Pose2D(0.0, 0.0, 0.0)
        self.log: list[tuple[str, float]] = []

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        return Frame("blank", 0, np.zeros((48, 64, 3), np.uint8), CALIB, odom=self.pose)

    def move(self, distance_m: float) -> Motion:
        p = self.pose
        self.pose = Pose2D(p.x_m + distance_m * math.cos(p.yaw_rad), p.y_m + distance_m * math.sin(p.yaw_rad),
                           p.yaw_rad)  # fmt: skip
        self.log.append(("move", distance_m))
        return Motion(self.pose, False)

    def turn(self, angle_rad: float) -> Motion:
        self.pose = Pose2D(self.pose.x_m, self.pose.y_m, math.remainder(self.pose.yaw_rad + angle_rad, math.tau))
        self.log.append(("turn", angle_rad))
        return Motion(self.pose, False)

    def odometry(self) -> Pose2D:
        return self.pose

    def stop(self) -> None:
        self.log.append(("stop", 0.0))


def _check_free_at(robot: _Plane, free_turns: set[int] | None, log: list[float]):
    """A stand-in drive check: a side-step's look is free only at the headings (degrees) given (None: all);
    a leg's own look always finds an obstacle 0.05 m ahead. It creeps as a check does."""

    def check(distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult:
        robot.move(creep_m)
        if unknown:
            turned = round(math.degrees(robot.pose.yaw_rad))
            log.append(turned)
            return CheckResult(1.0 if free_turns is None or turned in free_turns else 0.0, creep_m, False)
        return CheckResult(0.05, creep_m, False)

    return check


def test_a_side_step_tries_detour_turns_rad_in_turn_and_drives_detour_m_the_first_way_free() -> None:
    """shows DETOUR_TURNS_RAD, shows DETOUR_M"""
    robot, looks = _Plane(), list[float]()
    _, found, bump = explore_route._detour(robot, _check_free_at(robot, {50}, looks), Params())
    assert looks == [25, -25, 50] and found and bump == 0.0
    assert robot.log[-1] == ("move", explore_route.DETOUR_M)
    assert math.degrees(robot.pose.yaw_rad) == pytest.approx(50.0)
    robot, looks = _Plane(), list[float]()
    _, found, _ = explore_route._detour(robot, _check_free_at(robot, set(), looks), Params())
    assert not found and looks == [25, -25, 50, -50]
    assert robot.pose.yaw_rad == pytest.approx(0.0) and math.hypot(robot.pose.x_m, robot.pose.y_m) < 1e-9


def test_a_leg_found_blocked_is_side_stepped_at_most_max_detours_times() -> None:
    """shows MAX_DETOURS"""
    graph = _map([(0, 1, 2.0)])
    graph.nodes[1].odom = Pose2D(2.0, 0.0, 0.0)
    robot, looks = _Plane(), list[float]()
    outcome = explore_route.follow_route(robot, graph, [0, 1], Params(), check=_check_free_at(robot, None, looks))
    assert not outcome.reached and outcome.failed_leg == (0, 1)
    assert len(looks) == explore_route.MAX_DETOURS  # each side-step found its first turn free, then no more


class _Servo:
    """A stand-in servo whose look finds the robot at ``found`` (the leg's end node's frame)."""

    def __init__(self, found: Pose2D | None) -> None:
        self.found = found

    def look(self, robot: object, node: int, guess: Pose2D) -> tuple[Pose2D | None, None, int, float]:
        return self.found, None, 0, 0.0


def test_a_look_at_a_leg_s_end_farther_than_max_correction_m_from_the_belief_is_a_wrong_solution() -> None:
    """shows MAX_CORRECTION_M"""
    leg = (Pose2D(0.0, 0.0, 0.0), Pose2D(1.0, 0.0, 0.0))  # the belief: 1 m short of b, facing it
    near = Pose2D(-1.0, 0.3, 0.0)  # 0.3 m to the side of the belief
    fix = explore_route._locate(_Plane(), _Servo(near), 1, leg, 0.0, Params())  # type: ignore[arg-type]
    assert fix is not None and fix[1] == pytest.approx(math.hypot(1.0, 0.3))
    far = Pose2D(-1.0, explore_route.MAX_CORRECTION_M + 0.05, 0.0)
    assert explore_route._locate(_Plane(), _Servo(far), 1, leg, 0.0, Params()) is None  # type: ignore[arg-type]


# --- the anchored robot's straight line, and the heading a view agrees on ---------------------------


def test_a_move_is_straight_on_from_the_last_within_here_m_and_straight_rad() -> None:
    """shows HERE_M, shows STRAIGHT_RAD"""
    from imgnav.control.anchor import HERE_M

    plane = _Plane()
    robot = AnchoredRobot(plane)  # type: ignore[arg-type]
    robot.move(0.1)
    robot.turn(STRAIGHT_RAD / 2.0)  # less than STRAIGHT_RAD: still straight on
    robot.move(0.1)
    assert robot.turn_since_move(1.0, 0.19) is not None  # one line of 0.2 m
    robot.turn(2.0 * STRAIGHT_RAD)  # more: a new line
    robot.move(0.1)
    assert robot.turn_since_move(1.0, 0.15) is None and robot.turn_since_move(1.0, 0.1) is not None
    p = plane.pose  # the odometry shifts sideways by less than HERE_M (a turn in place): it stands there still
    plane.pose = Pose2D(p.x_m, p.y_m + HERE_M / 2.0, p.yaw_rad)
    assert robot.turn_since_move(1.0, 0.1) is not None
    plane.pose = Pose2D(p.x_m, p.y_m + 2.0 * HERE_M, p.yaw_rad)  # by more: it no longer stands where it ended
    assert robot.turn_since_move(1.0, 0.1) is None


def test_a_view_s_matches_give_a_turn_only_when_they_agree_within_max_spread_rad() -> None:
    """shows MAX_SPREAD_RAD"""
    rng = np.random.default_rng(0)
    tight = 0.1 + rng.normal(0.0, MAX_SPREAD_RAD / 4.0, 200)
    turn = agreed_turn_rad(tight)
    assert turn is not None and turn == pytest.approx(0.1, abs=MAX_SPREAD_RAD / 4.0)
    loose = 0.1 + rng.normal(0.0, 4.0 * MAX_SPREAD_RAD, 200)
    assert agreed_turn_rad(loose) is None


# --- the guarded drive ---------------------------------------------------------------------------------


class _Run:
    """A stand-in exploration run for :func:`explore._drive_at`: it logs the guards' calls; its check finds the
    way free ``free_m``."""

    def __init__(self, guard: GuardParams, free_m: float) -> None:
        self.params = dataclasses.replace(Params(), guard=guard)
        self.robot, self.free_m, self.calls = _Plane(), free_m, list[str]()

    def check_before_turn(self, step: float, creep: float, bearing: float) -> None:
        self.calls.append("check_before_turn")

    def check(self, step: float, creep: float) -> CheckResult:
        self.calls.append(f"check creep {creep:.2f}")
        self.robot.move(creep)
        return CheckResult(self.free_m, creep, False)

    def move(self, distance_m: float) -> bool:
        self.calls.append(f"move {distance_m:.2f}")
        self.robot.move(distance_m)
        return False

    def ahead_of(self, pose: Pose2D) -> float:
        now = self.robot.pose
        return (pose.x_m - now.x_m) * math.cos(now.yaw_rad) + (pose.y_m - now.y_m) * math.sin(now.yaw_rad)

    def stop(self, linked_from: int) -> str:
        self.calls.append("stop")
        return "the new stop"


def _intent() -> DriveTo:
    book = FrontierBook(ExploreParams(), RobotModel().radius_m, seen_m=3.0)
    plot = PolarRange(-math.pi, 2 * math.pi / 360, np.full(360, 2.0, np.float32), 10.0)
    book.add_stop(Pose2D(0.0, 0.0, 0.0), plot, [Frontier(0.0, 2.0, -0.3, 0.3, 0.6)])
    return DriveTo(book.frontiers[0], 0.0, 0.5)


def test_the_guarded_drive_checks_every_drive_with_check_and_creeps_creep_m() -> None:
    """shows guard.check"""
    here = explore.ExploreStop(0, None, 0.0, 0, ())  # type: ignore[arg-type]
    run = _Run(GuardParams(), free_m=0.4)
    assert explore._drive_at(run, here, _intent()) == "the new stop"  # type: ignore[arg-type]
    assert run.calls == ["check_before_turn", "check creep 0.10", "move 0.40", "stop"]
    blocked = _Run(GuardParams(), free_m=0.02)  # an obstacle the colours missed: back to the stop, blocked
    intent = _intent()
    assert explore._drive_at(blocked, here, intent) is None  # type: ignore[arg-type]
    assert blocked.calls == ["check_before_turn", "check creep 0.10", "move -0.10"] and 0 in intent.frontier.blocked_at
    blind = _Run(GuardParams(check=False), free_m=0.02)  # no check: the step is driven as the stop measured it
    assert explore._drive_at(blind, here, _intent()) == "the new stop"  # type: ignore[arg-type]
    assert blind.calls == ["move 0.50", "stop"]
