"""The frontier policy on synthetic polar plots: pure decisions, no robot, no simulator (milliseconds)."""

from __future__ import annotations

import dataclasses
import math

import numpy as np

from imgnav.control.explore_frontier import FrontierBook
from imgnav.control.explore_policy import MAX_BLOCKED, Backtrack, Blocked, Done, DriveTo, block, decide, step_at
from imgnav.params import ExploreParams, FrontierParams
from imgnav.perception.frontier import detect_frontiers
from imgnav.robot import RobotModel
from imgnav.session import Pose2D
from imgnav.session.polar import PolarRange

STEP = math.radians(1.0)
SPACING, MIN_MOVE = 0.5, ExploreParams().min_move_m


def _plot(free: list[tuple[float, float]], wall_m: float = 0.1) -> PolarRange:
    """Obstacles all round at ``wall_m`` (nearer than a frontier's 0.25 m), free as far as seen (inf) between each
    (from, to) pair of bearings in degrees."""
    angles = np.radians(np.arange(-180.0, 180.0, 1.0))
    ranges = np.full(angles.shape, wall_m, dtype=np.float32)
    for lo, hi in free:
        ranges[(angles >= math.radians(lo)) & (angles <= math.radians(hi))] = np.inf
    return PolarRange(-math.pi, STEP, ranges, 10.0)


def _book(*stops: tuple[Pose2D, PolarRange]) -> FrontierBook:
    book = FrontierBook(ExploreParams(), RobotModel().radius_m, seen_m=2.0)
    for pose, polar in stops:
        book.add_stop(pose, polar, detect_frontiers(polar, FrontierParams()))
    return book


def _free_everywhere(_bearing: float) -> float:
    return 5.0


def test_the_frontier_nearest_the_heading_is_driven_at_one_stop_spacing() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([(-20.0, 20.0), (120.0, 170.0)])))
    intent = decide(book, 0, here, _free_everywhere, SPACING, MIN_MOVE)
    assert isinstance(intent, DriveTo)
    assert abs(intent.bearing_rad) < math.radians(2.0)  # ahead, not the one behind on the left
    assert intent.step_m == SPACING


def test_a_step_is_no_longer_than_the_way_is_free() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([(-20.0, 20.0)])))
    intent = decide(book, 0, here, lambda _b: 0.3, SPACING, MIN_MOVE)
    assert isinstance(intent, DriveTo) and intent.step_m == 0.3


def test_a_blocked_frontier_is_recorded_and_the_next_one_taken() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([(-20.0, 20.0), (120.0, 170.0)])))

    def ahead_blocked(bearing: float) -> float:
        return 0.02 if abs(bearing) < math.radians(30.0) else 5.0

    intent = decide(book, 0, here, ahead_blocked, SPACING, MIN_MOVE)
    assert isinstance(intent, DriveTo) and intent.bearing_rad > math.radians(100.0)  # the one on the left
    ahead = next(f for f in book.frontiers if 0 in f.blocked_at)
    assert ahead.open  # blocked from one node only: still open for nodes that see the way to it free


def test_a_frontier_blocked_from_enough_nodes_is_given_up() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([(-20.0, 20.0)])))
    frontier = book.frontiers[0]
    for node in range(MAX_BLOCKED):
        assert frontier.open
        block(frontier, node)
    assert not frontier.open


def test_step_at_says_blocked_below_the_smallest_move() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([(-20.0, 20.0)])))
    intent = step_at(book, book.frontiers[0], here, lambda _b: MIN_MOVE / 2, SPACING, MIN_MOVE)
    assert isinstance(intent, Blocked) and intent.free_m == MIN_MOVE / 2


def test_nothing_open_here_backtracks_to_a_node_with_an_open_frontier() -> None:
    first, second = Pose2D(0.0, 0.0, 0.0), Pose2D(0.0, 0.5, math.pi / 2)
    book = _book((first, _plot([(60.0, 100.0)])), (second, _plot([])))  # the second stop sees walls all round
    assert [(f.node, f.open) for f in book.frontiers] == [(0, True)]  # beyond the second's walls: still open
    assert decide(book, 1, second, _free_everywhere, SPACING, MIN_MOVE) == Backtrack((0,))


def test_no_open_frontier_anywhere_is_done() -> None:
    here = Pose2D(0.0, 0.0, 0.0)
    book = _book((here, _plot([])))
    assert decide(book, 0, here, _free_everywhere, SPACING, MIN_MOVE) == Done()


def test_reached_radius_m_is_how_near_a_node_explores_a_target() -> None:
    """``explore.reached_radius_m``: a target this near a node is explored; a smaller radius leaves it open."""
    here = Pose2D(0.0, 0.0, 0.0)
    walls = _plot([])  # sees nothing beyond: only the radius can explore a target
    target = (0.3, 0.0)
    book = _book((here, walls))
    assert book.explored(target, None)  # 0.3 m <= the default 0.40 m
    small = FrontierBook(dataclasses.replace(ExploreParams(), reached_radius_m=0.2), RobotModel().radius_m, 2.0)
    small.add_stop(here, walls, [])
    assert not small.explored(target, None)


def test_seen_beyond_m_is_how_far_past_a_target_a_view_must_see_floor() -> None:
    """``explore.seen_beyond_m``: a boundary at least this far beyond the target explores it; nearer does not."""
    here = Pose2D(0.0, 0.0, 0.0)
    plot = _plot([])
    plot.ranges_m[np.abs(plot.angles_rad) < math.radians(5.0)] = 1.5  # floor ahead ends 1.5 m out
    target = (0.9, 0.0)
    book = _book((here, plot))
    assert book.explored(target, None)  # 0.9 + 0.5 <= 1.5
    strict = FrontierBook(dataclasses.replace(ExploreParams(), seen_beyond_m=0.7), RobotModel().radius_m, 2.0)
    strict.add_stop(here, plot, [])
    assert not strict.explored(target, None)  # 0.9 + 0.7 > 1.5
