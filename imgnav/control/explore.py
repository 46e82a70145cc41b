"""Autonomous exploration over the :class:`Robot` protocol: [S08] Alg. 1 frontiers, or [M07]'s random walk.

Both policies run the same loop: at every stop capture the floor views and the panorama
(:func:`observe`), grow the map on-line (:class:`SequenceBuilder`), then choose a motion.

* ``frontier`` ([S08] Alg. 1, Sect. II-B/D): drive towards the open frontier nearest the heading
  in steps of ``capture.stop_spacing_m``, never farther than the measured range along the way
  less the robot's radius and clearance; each step ends in a stop (a node). When the current stop
  leads to no open frontier, plan back through the graph (:class:`Planner`, [S08] II-D weights)
  to the nearest node with open frontiers and follow the route there (:func:`follow_route`, a
  go-to-pose on odometry; a visual servo can be passed instead). Done when no frontier is open.
* ``random`` ([M07] III-A): 66 % go straight 0.5 m, else turn 50 deg either way; never drive
  into a measured obstacle (the stop's polar plot stands in for [M07]'s sensors).
"""

from __future__ import annotations

import logging
import math
from collections.abc import Callable, Sequence

import numpy as np

from imgnav.control.anchor import AnchoredRobot
from imgnav.control.explore_frontier import TrackedFrontier
from imgnav.control.explore_policy import (
    Backtrack,
    Blocked,
    DriveTo,
    FreeM,
    backtrack_route,
    block,
    decide,
    limit,
    step_at,
)
from imgnav.control.explore_route import (
    FOLLOWERS,
    RouteFollower,
    RouteOutcome,
    follow_route,
    servo_route,
)
from imgnav.control.explore_run import (
    ExploreEnd,
    ExplorePolicy,
    ExploreResult,
    ExploreRun,
    ExploreStop,
    Journal,
)
from imgnav.control.servo_geometry import wrap
from imgnav.errors import ConfigError
from imgnav.params import Params
from imgnav.robot import Robot, RobotModel
from imgnav.session import Pose2D

log = logging.getLogger(__name__)
OnStop = Callable[[ExploreStop, int], None]  # each stop as it is made, with the frontiers still open


def _free(run: ExploreRun, here: ExploreStop) -> FreeM:
    """How far the robot may drive from ``here`` along a bearing: the policy's view of the run."""
    return lambda bearing: run.allowed_m(here.observation, bearing)


def _try_frontier(run: ExploreRun, here: ExploreStop, frontier: TrackedFrontier) -> ExploreStop | None:
    """One step at ``frontier`` (:func:`step_at`), driven with its guards (:func:`_drive_at`); None when blocked."""
    p = run.params
    intent = step_at(run.book, frontier, here.observation.odom, _free(run, here), p.capture.stop_spacing_m,
                     p.explore.min_move_m)  # fmt: skip
    if isinstance(intent, Blocked):
        log.debug("node %d: frontier blocked (%.2f m free)", here.node, intent.free_m)
        block(frontier, here.node)
        return None
    return _drive_at(run, here, intent)


def _drive_at(run: ExploreRun, here: ExploreStop, intent: DriveTo) -> ExploreStop | None:
    """Turn to the frontier and drive the step, guarded by the drive checks; the new stop, or None when a check
    finds the way blocked (the frontier then stays open for other nodes, :func:`block`). One driven at leaves
    the list ([S08] Alg. 1 line 14)."""
    frontier, bearing, step = intent.frontier, intent.bearing_rad, intent.step_m
    frontier.open = False  # [S08] Alg. 1 line 14: the destination leaves the list
    log.debug("node %d: drive %.2f m at the frontier at %+.0f deg", here.node, step, math.degrees(bearing))
    e, g = run.params.explore, run.params.guard
    at_stop, creep = run.robot.odometry(), min(g.creep_m, step / 2.0)
    early = run.check_before_turn(step, creep, bearing) if g.check else None
    if early is not None and early.free_m < min(e.min_move_m, step - early.crept_m - 1e-3):
        log.debug("node %d: the check before the turn sees the way blocked (%.2f m free)", here.node, early.free_m)
        run.move(run.ahead_of(at_stop))  # blocked, not turned: the next frontier's check may back before its turn too
        block(frontier, here.node)
        return None
    run.robot.turn(bearing)
    if g.check:
        seen = early if early is not None else run.check(step, creep)
        rest, step = step - seen.crept_m, seen.free_m
        if step < min(e.min_move_m, rest - 1e-3):  # an obstacle the colours missed: back to the stop, blocked
            log.debug("node %d: the drive check sees an obstacle (%.2f m free): back to the stop", here.node, step)
            run.move(run.ahead_of(at_stop))
            block(frontier, here.node)
            return None
    run.move(step)
    return run.stop(here.node)


def _backtrack(run: ExploreRun, here: ExploreStop, follower: RouteFollower, targets: tuple[int, ...]
               ) -> ExploreStop | None:  # fmt: skip
    """Plan to the nearest of ``targets`` (nodes with open frontiers) and go there; the stop made on arrival,
    or None."""
    route = backtrack_route(run.graph, run.driven, run.leg_failures, here.node, list(targets))
    log.debug("node %d: backtrack %s", here.node, "over no route" if route is None else f"along {route.nodes}")
    if route is None:  # no node an open frontier leads from is reachable over driven legs
        if (moved := _straight_at_nearest(run, here)) is not None:
            return moved
        for f in run.book.frontiers:  # nor is any nearer by a step: give them up
            f.open = False
        run.stuck = True
        return None
    check = run.route_check if run.params.guard.check else None
    outcome = follower(run.robot, run.graph, route.nodes, run.params, same_place=run.same_place, check=check)
    run.odometry_m += outcome.driven_m
    run.collisions += int(outcome.bumped)
    if outcome.bumped:  # the follower backed off straight after the bump: the contact lies ahead of it
        pose, sign = run.robot.odometry(), outcome.bump_sign
        ahead = sign * run.params.explore.clearance_m
        run.felt(Pose2D(pose.x_m + ahead * math.cos(pose.yaw_rad), pose.y_m + ahead * math.sin(pose.yaw_rad),
                        pose.yaw_rad), sign)  # fmt: skip
    if not outcome.reached:
        if outcome.failed_leg is not None:  # failed twice, that leg is planned around (once may be the drift)
            a, b = outcome.failed_leg
            key = (min(a, b), max(a, b))
            run.leg_failures[key] = run.leg_failures.get(key, 0) + 1
        log.debug("route %s broken off (leg %s)", route.nodes, outcome.failed_leg)
        return _stop_where_broken_off(run, route.nodes)
    _anchor_at(run, route.target, outcome.heading_drift_rad)
    pending = [f for f in run.book.frontiers if f.open and f.node == route.target]
    if pending:
        pending[0].open = False  # the destination: on arrival it leaves the list, the new stop re-detects it
        run.robot.turn(run.book.bearing_to(run.robot.odometry(), pending[0]))
    arrived = run.stop(route.target, same_place=True)
    if not run.book.open_at(arrived.node):  # came for frontiers another node saw the way to, but it is not free here
        for f in run.book.frontiers:
            if f.open and f.node != route.target and run.book.leads_to(route.target, f):
                f.blocked_at |= {route.target, arrived.node}
    return arrived


def _straight_at_nearest(run: ExploreRun, here: ExploreStop) -> ExploreStop | None:
    """No driven legs lead to an open frontier: one step straight at the nearest one whose way is free.

    The map's legs are the ones driven, a tree with few cross links, and the one leg back out of a
    branch can fail (an obstacle beside the leg, from every place it is tried) where floor the stops
    saw free may still lead on. The frontiers are tried nearest first, as a frontier step goes
    (:func:`_try_frontier`, checked, blocked after ``MAX_BLOCKED`` nodes); the one driven at stays
    open unless the new stop explores it, since it lies beyond this one step. None when no step
    could be made.
    """
    pose = here.observation.odom
    candidates = [f for f in run.book.frontiers if f.open and here.node not in f.blocked_at]
    candidates.sort(key=lambda f: math.hypot(f.target_xy[0] - pose.x_m, f.target_xy[1] - pose.y_m))
    for frontier in candidates:
        moved = _try_frontier(run, here, frontier)
        if moved is not None:
            frontier.open = not run.book.explored(frontier.target_xy, moved.node, frontier.boundary)
            return moved
    return None


def _anchor_at(run: ExploreRun, node: int, heading_drift_rad: float | None) -> None:
    """A route arrived at ``node``: the robot stands where it was made, facing as the route last measured
    (its odometry heading plus the measured drift; unmeasured, as the odometry says)."""
    here, there = run.robot.odometry(), run.book.poses[node]
    yaw = here.yaw_rad + (heading_drift_rad or 0.0)
    run.robot.anchor(Pose2D(there.x_m, there.y_m, wrap(yaw)))


def _stop_where_broken_off(run: ExploreRun, nodes: Sequence[int]) -> ExploreStop:
    """The stop a route that broke off makes, linked to the nearest of its ``nodes``.

    Within ``explore.min_move_m`` of that node's place it is a revisit (no drive between them); farther (a
    leg broken off halfway, a side-step) the way back to the node is a driven leg, and the next route
    drives it first. Taken for a revisit, the next route's first leg would start from the node's
    place, and the robot would drive it beside its true line by as much as it stands off that place.
    """
    nearest = _nearest(run, nodes)
    return run.stop(nearest, same_place=_distance_to(run, nearest) <= run.params.explore.min_move_m)


def _nearest(run: ExploreRun, nodes: Sequence[int]) -> int:
    """The node of ``nodes`` nearest the robot's odometry pose (where a broken-off route left it)."""
    return min(nodes, key=lambda n: _distance_to(run, n))


def _distance_to(run: ExploreRun, node: int) -> float:
    """How far the robot's odometry pose lies from where ``node`` was made, metres."""
    pose, there = run.robot.odometry(), run.book.poses[node]
    return math.hypot(there.x_m - pose.x_m, there.y_m - pose.y_m)


def _frontier_step(run: ExploreRun, here: ExploreStop, follower: RouteFollower) -> ExploreStop | None:
    """One decision of [S08] Alg. 1 (:func:`decide`) acted on: the next stop, or None when nothing is left."""
    p = run.params
    while True:
        intent = decide(run.book, here.node, here.observation.odom, _free(run, here), p.capture.stop_spacing_m,
                        p.explore.min_move_m)  # fmt: skip
        if isinstance(intent, DriveTo):
            if (moved := _drive_at(run, here, intent)) is not None:
                return moved
            continue  # a guard found the way blocked: decide again
        if isinstance(intent, Backtrack):
            return _backtrack(run, here, follower, intent.targets)
        return None


def _random_step(run: ExploreRun, here: ExploreStop, rng: np.random.Generator) -> ExploreStop:
    """[M07] III-A: straight ``straight_m`` with ``straight_probability``, else turn; never into a measured obstacle."""
    walk = run.params.random_walk
    go_straight = rng.random() < walk.straight_probability
    turn_left = rng.random() < 0.5  # [M07] III-A: left or right, no preference
    if go_straight and run.allowed_m(here.observation, 0.0) >= walk.straight_m:
        run.move(walk.straight_m)
        return run.stop(here.node)
    run.robot.turn(walk.turn_rad if turn_left else -walk.turn_rad)
    return run.stop(here.node)


def explore(robot: Robot, params: Params | None = None, policy: ExplorePolicy = ExplorePolicy.FRONTIER, *,
            body: RobotModel | None = None, rng: np.random.Generator | None = None,
            follower: RouteFollower | None = None, on_stop: OnStop | None = None,
            journal: Journal | None = None) -> ExploreResult:  # fmt: skip
    """Explore until nothing is left or a limit is hit; the map grows at every stop ([S08] Alg. 1).

    Args:
        robot: any :class:`Robot` (simulated in process, or the serial driver).
        params: all stage parameters; ``explore`` holds the limits and safety margins.
        policy: ``frontier`` ([S08] Alg. 1) or ``random`` ([M07] III-A).
        body: the robot model (default: :class:`RobotModel`'s defaults, the simulator's robot).
        rng: the random walk's draws (default: seed 0).
        follower: how a backtracking route is driven (default: ``explore.backtrack`` of :data:`FOLLOWERS`).
        on_stop: called after every stop with it and the number of frontiers still open (a live panel).
        journal: logs every stop and re-anchoring (a recording keeps them, so it replays to this run).

    Returns:
        The map, the stops and the run's distance, collisions and end reason.

    Raises:
        ConfigError: an unknown policy.
    """
    p = params or Params()
    try:
        chosen = ExplorePolicy(policy)
    except ValueError as err:
        msg = f"unknown exploration policy {policy!r}; choose one of {', '.join(ExplorePolicy)}"
        raise ConfigError(msg) from err
    draws = rng or np.random.default_rng(0)
    if follower is None:
        if p.explore.backtrack not in FOLLOWERS:
            msg = f"unknown explore.backtrack {p.explore.backtrack!r}; choose one of {', '.join(FOLLOWERS)}"
            raise ConfigError(msg)
        follower = FOLLOWERS[p.explore.backtrack]
    anchored = AnchoredRobot(robot, journal.anchored if journal is not None else None)
    run = ExploreRun(anchored, p, body or RobotModel(), journal)
    here: ExploreStop | None = run.stop(None)
    while here is not None:
        if on_stop is not None:
            on_stop(here, sum(f.open for f in run.book.frontiers))
        if (reason := limit(len(run.stops), run.travelled_m, p.explore)) is not None:
            log.info("exploration ends: %s after %d stops", reason, len(run.stops))
            return run.result(reason, chosen)
        if chosen is ExplorePolicy.FRONTIER:
            here = _frontier_step(run, here, follower)
        else:
            here = _random_step(run, here, draws)
    robot.stop()
    end = ExploreEnd.NO_ROUTE if run.stuck else ExploreEnd.EXPLORED
    log.info("exploration ends: %s after %d stops", end, len(run.stops))
    return run.result(end, chosen)


__all__ = ["FOLLOWERS", "ExploreEnd", "ExplorePolicy", "ExploreResult", "ExploreStop", "OnStop", "RouteFollower",
           "RouteOutcome", "explore", "follow_route", "servo_route"]
