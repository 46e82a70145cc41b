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

import dataclasses
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np

from imgnav.control.anchor import AnchoredRobot, moved
from imgnav.control.drive_check import CheckResult, check_drive
from imgnav.control.explore_frontier import (
    FrontierBook,
    Point,
    TrackedFrontier,
    contact_distance_m,
    free_distance_m,
    seen_range_m,
)
from imgnav.control.explore_route import (
    FOLLOWERS,
    RouteFollower,
    RouteOutcome,
    follow_route,
    servo_route,
)
from imgnav.control.explore_stop import Observation, observe
from imgnav.control.robot import Robot
from imgnav.control.servo_geometry import compose, wrap
from imgnav.errors import ConfigError, NoRouteError
from imgnav.graph.build import SequenceBuilder, Stop
from imgnav.graph.model import EdgeKind, MapGraph, PoseSource
from imgnav.graph.plan import Planner
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.horizon import polar_from_mask
from imgnav.session import Frame, HeadAngles, Pose2D


class ExplorePolicy(StrEnum):
    """How the next motion is chosen."""

    FRONTIER = "frontier"  # [S08] Alg. 1
    RANDOM = "random"  # [M07] III-A


class ExploreEnd(StrEnum):
    """Why a run ended."""

    EXPLORED = "explored"  # no open frontier anywhere
    MAX_STOPS = "max_stops"
    MAX_DISTANCE = "max_distance"


@dataclass(frozen=True, slots=True)
class ExploreStop:
    """One stop of the run: its node and what it saw, with the distance driven so far."""

    node: int
    observation: Observation
    travelled_m: float
    opened: int  # frontiers it opened (0 for the random walk)
    looks: tuple[Frame, ...] = ()  # drive checks' floor views taken since the stop before (imgnav.control.drive_check)


@dataclass(frozen=True, slots=True)
class ExploreResult:
    """A finished exploration: the map and how it went."""

    graph: MapGraph
    stops: tuple[ExploreStop, ...]
    travelled_m: float
    collisions: int
    reason: ExploreEnd
    policy: ExplorePolicy


OnStop = Callable[[ExploreStop, int], None]  # each stop as it is made, with the frontiers still open
MAX_BLOCKED = 3  # a frontier the robot was blocked towards from this many nodes is given up
MAX_LEG_FAILURES = 2  # a driven leg a route failed on this many times is planned over only when nothing else
# leads where the robot must go (a corridor's chain of legs has no way round), and never after twice as many


class _Run:
    """The state one exploration carries: map, open list, floor model, bookkeeping."""

    def __init__(self, robot: AnchoredRobot, params: Params, camera_height_m: float) -> None:
        self.robot, self.params, self.camera_height_m = robot, params, camera_height_m
        self.graph = MapGraph(builder="sequence")
        self.builder = SequenceBuilder(self.graph, params, robot.calibration)
        seen = seen_range_m(robot.calibration, params.capture.floor_tilt_rad, camera_height_m)
        self.book = FrontierBook(params.explore, seen)
        self.model: FloorModel | None = None
        self.stops: list[ExploreStop] = []
        self.driven: set[tuple[int, int]] = set()  # node pairs the robot drove between in a straight line
        self.same_place: set[tuple[int, int]] = set()  # ...and pairs made at one place (a revisit: no drive)
        self.leg_failures: dict[tuple[int, int], int] = {}  # driven pairs a route failed on, how often
        self.odometry_m = 0.0
        self.collisions = 0
        self.contacts: list[Point] = []  # odometry-frame points where the bump sensor fired
        self.looks: list[Frame] = []  # the drive checks' views since the last stop

    @property
    def travelled_m(self) -> float:
        true_m = getattr(self.robot, "travelled_m", None)
        return float(true_m) if isinstance(true_m, int | float) else self.odometry_m

    def stop(self, linked_from: int | None, same_place: bool = False) -> ExploreStop:
        """Capture a stop, add its node; ``linked_from``: the node it was driven to straight from
        (``same_place``: the robot stands where that node was made, back there by a route)."""
        previous = self.stops[-1].observation if self.stops else None
        obs, self.model = observe(self.robot, self.model, self.params, self.camera_height_m, previous)
        self.builder.add(Stop(list(obs.panorama)))
        node = len(self.graph.nodes) - 1
        if linked_from is not None and not same_place and self.params.explore.visual_heading:
            obs = self.visual_heading(obs, linked_from, node)
        opened = self.book.add_stop(obs.odom, obs.polar, list(obs.frontiers))
        if linked_from is not None and linked_from != node:
            key = (min(linked_from, node), max(linked_from, node))
            if key not in self.graph.edges:
                self.builder.link(self.graph.nodes[linked_from], self.graph.nodes[node], EdgeKind.ROUTE)
            self.driven.add(key)
            if same_place:
                self.same_place.add(key)
        record = ExploreStop(node, obs, self.travelled_m, opened, tuple(self.looks))
        self.looks.clear()
        self.stops.append(record)
        return record

    def visual_heading(self, obs: Observation, came_from: int, node: int) -> Observation:
        """After a drive from ``came_from``, the heading as the two panoramas' essential matrix turns it.

        The sequence builder related the new node to the one it was driven from ([S08] II-C); an
        essential-matrix yaw with ``explore.visual_heading_min_inliers`` inliers replaces the wheels'
        turn since then (the pose stays where the odometry put it), and the stop, its node and its
        frames move to the re-anchored frame.
        """
        edge = self.graph.edges.get((min(came_from, node), max(came_from, node)))
        previous, here = self.graph.nodes[came_from].odom, self.graph.nodes[node].odom
        if edge is None or edge.source is not PoseSource.ESSENTIAL or previous is None or here is None:
            return obs
        if edge.inliers < self.params.explore.visual_heading_min_inliers:
            return obs
        turn = edge.pose.yaw_rad if edge.a == came_from else -edge.pose.yaw_rad
        change = self.robot.anchor(Pose2D(here.x_m, here.y_m, wrap(previous.yaw_rad + turn)))
        self.graph.nodes[node].odom = compose(change, here)
        return dataclasses.replace(obs, odom=compose(change, obs.odom),
                                   floor_views=tuple(moved(f, change) for f in obs.floor_views),
                                   panorama=tuple(moved(f, change) for f in obs.panorama))  # fmt: skip

    def move(self, distance_m: float) -> bool:
        """Drive straight; on a bump back off. Returns whether it bumped."""
        motion = self.robot.move(distance_m)
        self.odometry_m += abs(distance_m)
        if motion.bumped:
            self.bumped(motion.odom, math.copysign(1.0, distance_m))
        return motion.bumped

    def bumped(self, pose: Pose2D, sign: float) -> None:
        """A motion (forwards, ``sign`` +1, or backwards, -1) the bump sensor stopped at ``pose``: count it,
        remember the contact, back off."""
        self.collisions += 1
        self.felt(pose, sign)
        self.robot.move(-sign * self.params.explore.back_off_m)
        self.odometry_m += self.params.explore.back_off_m

    def felt(self, pose: Pose2D, sign: float) -> None:
        """Remember a bump at ``pose`` (driving forwards, ``sign`` +1, or backwards, -1): the body's edge there."""
        reach = sign * self.params.explore.robot_radius_m
        self.contacts.append((pose.x_m + reach * math.cos(pose.yaw_rad), pose.y_m + reach * math.sin(pose.yaw_rad)))

    def limit(self) -> ExploreEnd | None:
        e = self.params.explore
        if len(self.stops) >= e.max_stops:
            return ExploreEnd.MAX_STOPS
        if self.travelled_m >= e.max_distance_m:
            return ExploreEnd.MAX_DISTANCE
        return None

    def allowed_m(self, observation: Observation, bearing_rad: float) -> float:
        """How far a drive along ``bearing_rad`` (the stop's frame) may go: free range less radius and clearance.

        The range is the plot's, cut short by any bump felt earlier in the swept band.
        """
        e = self.params.explore
        half = e.robot_radius_m + e.clearance_m
        free = free_distance_m(observation.polar, bearing_rad, half, self.book.seen_m)
        felt = contact_distance_m(self.contacts, observation.odom, bearing_rad, half)
        return min(free, felt) - half

    def look_ahead(self) -> float:
        """Look straight along the drive (a floor view at pan 0) and return how far it is free.

        The stop's floor views saw the drive's direction at some pan, often near an image edge;
        a view centred on it, segmented with the carried model, catches an obstacle they missed.
        """
        cap, e = self.params.capture, self.params.explore
        frame = self.robot.capture(0.0, cap.floor_tilt_rad)
        result = segment_floor(frame.image, self.model, self.params.floor)
        if result.blocked:
            return 0.0
        calib = frame.calibration or self.robot.calibration
        polar = polar_from_mask(result.mask, calib, HeadAngles(0.0, cap.floor_tilt_rad), self.camera_height_m,
                                self.params.horizon)  # fmt: skip
        half = e.robot_radius_m + e.clearance_m
        return free_distance_m(polar, 0.0, half, self.book.seen_m) - half

    def check(self, distance_m: float, creep_m: float) -> CheckResult:
        """:func:`check_drive` with the run's floor model; a bump while creeping is a collision like any."""
        result = self.look(distance_m, creep_m)
        self.odometry_m += result.crept_m
        if result.bumped:
            self.bumped(self.robot.odometry(), 1.0)
        return result

    def route_check(self, distance_m: float, creep_m: float) -> CheckResult:
        """:func:`check_drive` for a route's follower (which books the distance and any bump itself).

        A bump felt before within the drive's band stops it short without creeping: the drift has brought
        the leg to an obstacle the views missed once already (the follower side-steps it or gives up).
        """
        half = self.book.clearance_m
        felt = contact_distance_m(self.contacts, self.robot.odometry(), 0.0, half) - half
        if felt < distance_m:
            return CheckResult(max(felt, 0.0), 0.0, False)
        return self.look(distance_m, creep_m)

    def look(self, distance_m: float, creep_m: float) -> CheckResult:
        """:func:`check_drive` with the run's floor model, its views kept for the stop's record."""
        result = check_drive(self.robot, self.model, self.params, self.camera_height_m, distance_m, creep_m)
        self.looks.extend(result.views)
        return result

    def ahead_of(self, pose: Pose2D) -> float:
        """How far ``pose`` lies ahead of the robot along its heading (odometry), metres."""
        now = self.robot.odometry()
        return (pose.x_m - now.x_m) * math.cos(now.yaw_rad) + (pose.y_m - now.y_m) * math.sin(now.yaw_rad)

    def result(self, reason: ExploreEnd, policy: ExplorePolicy) -> ExploreResult:
        """The run; checks after the last stop (that led nowhere) go with it."""
        if self.looks and self.stops:
            last = self.stops[-1]
            self.stops[-1] = dataclasses.replace(last, looks=last.looks + tuple(self.looks))
            self.looks.clear()
        return ExploreResult(self.graph, tuple(self.stops), self.travelled_m, self.collisions, reason, policy)


def _try_frontier(run: _Run, here: ExploreStop, frontier: TrackedFrontier) -> ExploreStop | None:
    """Turn towards ``frontier`` and drive one step at it; the new stop, or None when blocked.

    A blocked frontier stays open for other nodes that see the way to it free (at most
    ``MAX_BLOCKED`` nodes are tried); one driven at leaves the list ([S08] Alg. 1 line 14).
    """
    obs = here.observation
    bearing = run.book.bearing_to(obs.odom, frontier)
    dist = math.hypot(frontier.target_xy[0] - obs.odom.x_m, frontier.target_xy[1] - obs.odom.y_m)
    step = min(run.params.capture.stop_spacing_m, dist, run.allowed_m(obs, bearing))
    if step < run.params.explore.min_move_m:
        frontier.blocked_at.add(here.node)
        frontier.open = len(frontier.blocked_at) < MAX_BLOCKED
        return None
    frontier.open = False  # [S08] Alg. 1 line 14: the destination leaves the list
    run.robot.turn(bearing)
    e = run.params.explore
    if e.look_ahead:
        step = min(step, run.look_ahead())
        if step < e.min_move_m:
            return None
    if e.check_drive:
        at_stop = run.robot.odometry()
        creep = min(e.check_creep_m, step / 2.0)
        rest, step = step - creep, run.check(step, creep).free_m
        if step < min(e.min_move_m, rest - 1e-3):  # an obstacle the colours missed: back to the stop, blocked
            run.move(run.ahead_of(at_stop))
            frontier.blocked_at.add(here.node)
            frontier.open = len(frontier.blocked_at) < MAX_BLOCKED
            return None
    run.move(step)
    return run.stop(here.node)


def _backtrack(run: _Run, here: ExploreStop, follower: RouteFollower) -> ExploreStop | None:
    """Plan to the nearest node with open frontiers and go there; the stop made on arrival, or None."""
    targets = [n for n in run.book.open_nodes() if n != here.node]
    if not targets:
        return None
    route = None
    for tries in (MAX_LEG_FAILURES, 2 * MAX_LEG_FAILURES):  # legs failed on twice only when nothing else leads there
        legs = {k: e for k, e in run.graph.edges.items() if k in run.driven and run.leg_failures.get(k, 0) < tries}
        try:
            route = Planner(MapGraph(run.graph.nodes, legs), run.params.explore.route_weights).route(here.node, targets)
            break
        except NoRouteError:
            continue
    if route is None:  # no node an open frontier leads from is reachable over driven legs: give them up
        for f in run.book.frontiers:  # (none leads from here: the frontier step tried them all)
            f.open = False
        return None
    check = run.route_check if run.params.explore.check_drive else None
    outcome = follower(run.robot, run.graph, route.nodes, run.params, same_place=run.same_place, check=check)
    run.odometry_m += outcome.driven_m
    run.collisions += int(outcome.bumped)
    if outcome.bumped:  # the follower backed off straight after the bump: the contact lies ahead of it
        pose = run.robot.odometry()
        ahead = run.params.explore.back_off_m
        run.felt(Pose2D(pose.x_m + ahead * math.cos(pose.yaw_rad), pose.y_m + ahead * math.sin(pose.yaw_rad),
                        pose.yaw_rad), 1.0)  # fmt: skip
    if not outcome.reached:
        if outcome.failed_leg is not None:  # failed twice, that leg is planned around (once may be the drift)
            a, b = outcome.failed_leg
            key = (min(a, b), max(a, b))
            run.leg_failures[key] = run.leg_failures.get(key, 0) + 1
        return run.stop(_nearest(run, route.nodes), same_place=True)
    if run.params.explore.anchor_arrivals:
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


def _anchor_at(run: _Run, node: int, heading_drift_rad: float | None) -> None:
    """A route arrived at ``node``: the robot stands where it was made, facing as the route last measured
    (its odometry heading plus the measured drift; unmeasured, as the odometry says)."""
    here, there = run.robot.odometry(), run.book.poses[node]
    yaw = here.yaw_rad + (heading_drift_rad or 0.0)
    run.robot.anchor(Pose2D(there.x_m, there.y_m, wrap(yaw)))


def _nearest(run: _Run, nodes: Sequence[int]) -> int:
    """The node of ``nodes`` nearest the robot's odometry pose (where a broken-off route left it)."""
    pose = run.robot.odometry()
    return min(nodes, key=lambda n: math.hypot(run.book.poses[n].x_m - pose.x_m, run.book.poses[n].y_m - pose.y_m))


def _frontier_step(run: _Run, here: ExploreStop, follower: RouteFollower) -> ExploreStop | None:
    """One decision of [S08] Alg. 1: the next stop, or None when nothing is left to explore."""
    while candidates := run.book.open_at(here.node):
        candidates.sort(key=lambda f: abs(run.book.bearing_to(here.observation.odom, f)))
        moved = _try_frontier(run, here, candidates[0])
        if moved is not None:
            return moved
    return _backtrack(run, here, follower)


def _random_step(run: _Run, here: ExploreStop, rng: np.random.Generator) -> ExploreStop:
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
            camera_height_m: float = 0.40, rng: np.random.Generator | None = None,
            follower: RouteFollower | None = None, on_stop: OnStop | None = None) -> ExploreResult:  # fmt: skip
    """Explore until nothing is left or a limit is hit; the map grows at every stop ([S08] Alg. 1).

    Args:
        robot: any :class:`Robot` (simulated in process, or the serial driver).
        params: all stage parameters; ``explore`` holds the limits and safety margins.
        policy: ``frontier`` ([S08] Alg. 1) or ``random`` ([M07] III-A).
        camera_height_m: h, the camera centre above the floor, metres.
        rng: the random walk's draws (default: seed 0).
        follower: how a backtracking route is driven (default: ``explore.backtrack`` of :data:`FOLLOWERS`).
        on_stop: called after every stop with it and the number of frontiers still open (a live panel).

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
    run = _Run(AnchoredRobot(robot), p, camera_height_m)
    here: ExploreStop | None = run.stop(None)
    while here is not None:
        if on_stop is not None:
            on_stop(here, sum(f.open for f in run.book.frontiers))
        if (reason := run.limit()) is not None:
            return run.result(reason, chosen)
        if chosen is ExplorePolicy.FRONTIER:
            here = _frontier_step(run, here, follower)
        else:
            here = _random_step(run, here, draws)
    robot.stop()
    return run.result(ExploreEnd.EXPLORED, chosen)


__all__ = ["FOLLOWERS", "ExploreEnd", "ExplorePolicy", "ExploreResult", "ExploreStop", "OnStop", "RouteFollower",
           "RouteOutcome", "explore", "follow_route", "servo_route"]
