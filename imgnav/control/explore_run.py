"""The state one exploration carries ([S08] Alg. 1, [M07] III-A): the map, the open list, the floor model,
the drives and their checks, the bookkeeping. The run's records (:class:`ExploreStop`, :class:`ExploreResult`,
the :class:`Journal` it logs to) live in :mod:`imgnav.control.explore_records`.

The policies' decisions live in :mod:`imgnav.control.explore`; this module is what they act through.
"""

from __future__ import annotations

import dataclasses
import logging
import math

from imgnav.control.anchor import STRAIGHT_RAD, AnchoredRobot, moved
from imgnav.control.drive_check import CheckResult, check_drive, check_drive_before_turn, creep_back
from imgnav.control.explore_frontier import (
    FrontierBook,
    Point,
    contact_distance_m,
    free_distance_m,
    near_range_m,
    seen_range_m,
)
from imgnav.control.explore_records import (
    ExploreEnd,
    ExplorePolicy,
    ExploreResult,
    ExploreStop,
    Journal,
    frame_ids,
)
from imgnav.control.servo_geometry import compose, wrap
from imgnav.graph.build import SequenceBuilder, Stop
from imgnav.graph.model import EdgeKind, MapGraph, PoseSource
from imgnav.params import Params
from imgnav.perception.floor import FloorModel
from imgnav.perception.stop import Observation, moved_observation, observe
from imgnav.robot import RobotModel
from imgnav.session import Frame, Pose2D
from imgnav.session.journal import IDENTITY, StopRecord

log = logging.getLogger(__name__)


class ExploreRun:
    """The state one exploration carries: map, open list, floor model, bookkeeping."""

    def __init__(self, robot: AnchoredRobot, params: Params, body: RobotModel, journal: Journal | None = None) -> None:
        self.robot, self.params, self.body, self.journal = robot, params, body, journal
        self.graph = MapGraph(builder="sequence")
        self.builder = SequenceBuilder(self.graph, params, robot.calibration, body)
        sight = (robot.calibration, body.floor_tilt_rad, body.camera_height_m)
        self.book = FrontierBook(params.explore, body.radius_m, seen_range_m(*sight), near_range_m(*sight))
        self.model: FloorModel | None = None
        self.stops: list[ExploreStop] = []
        self.driven: set[tuple[int, int]] = set()  # node pairs the robot drove between in a straight line
        self.same_place: set[tuple[int, int]] = set()  # ...and pairs made at one place (a revisit: no drive)
        self.leg_failures: dict[tuple[int, int], int] = {}  # driven pairs a route failed on, how often
        self.odometry_m = 0.0
        self.collisions = 0
        self.contacts: list[Point] = []  # odometry-frame points where the bump sensor fired
        self.seen: list[tuple[int, Point]] = []  # odometry-frame obstacle points drive checks saw, with places then
        self.places = 0  # stops made so far at a new place (explore.min_move_m or more from the stop before)
        self.looks: list[Frame] = []  # the drive checks' views since the last stop
        self.stuck = False  # it gave up open frontiers no driven leg led to

    @property
    def travelled_m(self) -> float:
        true_m = getattr(self.robot, "travelled_m", None)
        return float(true_m) if isinstance(true_m, int | float) else self.odometry_m

    def stop(self, linked_from: int | None, same_place: bool = False) -> ExploreStop:
        """Capture a stop, add its node; ``linked_from``: the node it was driven to straight from
        (``same_place``: the robot stands where that node was made, back there by a route)."""
        previous = self.stops[-1].observation if self.stops else None
        checks = () if same_place else tuple(self.looks)  # (a route's arrival re-anchors: its looks' poses are old)
        robot = self.robot
        obs, self.model = observe(robot.capture, robot.odometry(), robot.calibration, self.model, self.params,
                                  self.body, previous, checks)  # fmt: skip
        self.builder.add(Stop(list(obs.panorama)))
        node = len(self.graph.nodes) - 1
        taken, change = obs, IDENTITY
        if linked_from is not None and not same_place and self.params.explore.visual_heading:
            obs, change = self.visual_heading(obs, linked_from, node)
        opened = self.book.add_stop(obs.odom, obs.polar, list(obs.frontiers))
        if linked_from is not None and linked_from != node:
            key = (min(linked_from, node), max(linked_from, node))
            if key not in self.graph.edges:
                self.builder.link(self.graph.nodes[linked_from], self.graph.nodes[node], EdgeKind.ROUTE)
            self.driven.add(key)
            if same_place:
                self.same_place.add(key)
        new_place = previous is None or math.hypot(obs.odom.x_m - previous.odom.x_m,
                                                   obs.odom.y_m - previous.odom.y_m) >= self.params.explore.min_move_m
        self.places += int(new_place)
        record = ExploreStop(node, obs, self.travelled_m, opened, tuple(self.looks))
        o = obs.odom
        log.info("stop %d at (%.2f, %.2f, %+.0f deg): %d frontiers, %d new%s", node, o.x_m, o.y_m,
                 math.degrees(o.yaw_rad), len(obs.frontiers), opened, ", a new floor learnt" if obs.new_floor else "")
        if self.journal is not None:
            views = (frame_ids(taken.floor_views), frame_ids(taken.panorama), frame_ids(checks))
            self.journal.stopped(StopRecord(node, *views, taken.odom, linked_from, same_place, change))
        self.looks.clear()
        self.stops.append(record)
        return record

    def visual_heading(self, obs: Observation, came_from: int, node: int) -> tuple[Observation, Pose2D]:
        """After a drive from ``came_from``, the heading as the two panoramas' essential matrix turns it.

        The sequence builder related the new node to the one it was driven from ([S08] II-C); an
        essential-matrix yaw with ``graph.loop_min_inliers`` inliers ([S08] II-C's strong match) replaces the wheels'
        turn since then (the pose stays where the odometry put it), and the stop, its node and its
        frames move to the re-anchored frame. Returns the observation and the change of frame (identity: none).
        """
        edge = self.graph.edges.get((min(came_from, node), max(came_from, node)))
        previous, here = self.graph.nodes[came_from].odom, self.graph.nodes[node].odom
        if edge is None or edge.source is not PoseSource.ESSENTIAL or previous is None or here is None:
            return obs, IDENTITY
        if edge.inliers < self.params.graph.loop_min_inliers:
            return obs, IDENTITY
        turn = edge.pose.yaw_rad if edge.a == came_from else -edge.pose.yaw_rad
        change = self.robot.anchor(Pose2D(here.x_m, here.y_m, wrap(previous.yaw_rad + turn)))
        self.graph.nodes[node].odom = compose(change, here)
        return moved_observation(obs, lambda f: moved(f, change), compose(change, obs.odom)), change

    def move(self, distance_m: float) -> bool:
        """Drive straight; on a bump back off. Returns whether it bumped."""
        motion = self.robot.move(distance_m)
        self.odometry_m += abs(distance_m)
        if motion.bumped:
            self.bumped(motion.odom, math.copysign(1.0, distance_m))
        return motion.bumped

    def bumped(self, pose: Pose2D, sign: float) -> None:
        """A motion (forwards, ``sign`` +1, or backwards, -1) the bump sensor stopped at ``pose``: count it,
        remember the contact, back off the clearance."""
        self.collisions += 1
        self.felt(pose, sign)
        self.robot.move(-sign * self.params.explore.clearance_m)
        self.odometry_m += self.params.explore.clearance_m

    def felt(self, pose: Pose2D, sign: float) -> None:
        """Remember a bump at ``pose`` (driving forwards, ``sign`` +1, or backwards, -1): the body's edge there."""
        reach = sign * self.body.radius_m
        self.contacts.append((pose.x_m + reach * math.cos(pose.yaw_rad), pose.y_m + reach * math.sin(pose.yaw_rad)))

    def allowed_m(self, observation: Observation, bearing_rad: float) -> float:
        """How far a drive along ``bearing_rad`` (the stop's frame) may go: free range less radius and clearance.

        The range is the plot's, cut short by any bump felt earlier in the swept band, or any obstacle
        point a recent drive check saw there (:meth:`obstacles`).
        """
        e = self.params.explore
        half = self.body.radius_m + e.clearance_m
        free = free_distance_m(observation.polar, bearing_rad, half, self.book.seen_m, self.book.near_m)
        felt = contact_distance_m(self.obstacles(), observation.odom, bearing_rad, half, self.keep_m)
        return min(free, felt) - half

    @property
    def keep_m(self) -> float:
        """How near a drive may bring the body to a point it already stands inside the clearance of
        (:func:`contact_distance_m`): the radius and half the clearance."""
        return self.body.radius_m + self.params.explore.clearance_m / 2.0

    def obstacles(self) -> list[Point]:
        """What bounds a drive besides the plot: every felt bump, and the obstacle points the drive checks saw
        since the stop before this one (``guard.seen_obstacle_stops``; a stop within ``explore.min_move_m`` of
        the one before, where a route broke off, counts as none: revisits at one place must not age away an
        obstacle a check saw there, or the robot creeps into it on the next try).

        A check stops its drive radius and clearance short of the point it saw, but the point's range is
        a parallax estimate, a few centimetres off, so a stop may end that near the obstacle; the next
        drive's own check starts with a creep, which must not be the first thing to find it. Kept only a short
        while, since a false point would block free floor for good and drift moves old ones.
        """
        recent = self.places - self.params.guard.seen_obstacle_stops + 1
        return self.contacts + [point for made, point in self.seen if made >= recent]

    def check(self, distance_m: float, creep_m: float) -> CheckResult:
        """:func:`check_drive` with the run's floor model; a bump while creeping is a collision like any."""
        return self._booked(self.look(distance_m, creep_m, unknown=True))

    def _booked(self, result: CheckResult) -> CheckResult:
        """A frontier step's check: its travel counted, a bump while creeping a collision like any."""
        self.odometry_m += abs(result.crept_m) + 2.0 * result.backed_m
        if result.bumped:
            self.bumped(self.robot.odometry(), result.bump_sign)
        return result

    def check_before_turn(self, distance_m: float, creep_m: float, turn_rad: float) -> CheckResult | None:
        """A frontier step's check before it turns ``turn_rad`` (:func:`check_drive_before_turn`), where the robot
        drove straight here, has not turned since, and turns ``back_from_rad`` to ``back_within_rad``; else None
        (the step turns, then checks). No turn of the check's own: turning away and back costs heading."""
        g = self.params.guard
        turned = self.robot.turn_since_move(g.back_within_rad, creep_m)
        if turned is None or abs(turned) > STRAIGHT_RAD or not creep_back(turn_rad, g):
            return None
        return self._booked(self._kept(check_drive_before_turn(self.robot, self.model, self.params,
                                                               self.body, distance_m, creep_m, turn_rad,
                                                               unknown=True)))  # fmt: skip

    def route_check(self, distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult:
        """:func:`check_drive` for a route's follower (which books the distance and any bump itself).

        A bump felt before within the drive's band stops it short without creeping: the drift has brought
        the leg to an obstacle the views missed once already (the follower side-steps it or gives up); so
        does an obstacle point a recent check saw (:meth:`obstacles`). ``unknown``: a side-step off the
        leg, checked as a frontier step is (:func:`check_drive`).
        """
        half = self.book.clearance_m
        felt = contact_distance_m(self.obstacles(), self.robot.odometry(), 0.0, half, self.keep_m) - half
        if felt < distance_m:
            return CheckResult(max(felt, 0.0), 0.0, False)
        return self.look(distance_m, creep_m, unknown)

    def look(self, distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult:
        """:func:`check_drive` with the run's floor model, its views kept for the stop's record; it creeps
        back along the way the robot came, where it turned off it by ``guard.back_from_rad`` to
        ``back_within_rad`` since."""
        g = self.params.guard
        back = self.robot.turn_since_move(g.back_within_rad, creep_m)
        back = back if back is not None and creep_back(back, g) else None
        return self._kept(check_drive(self.robot, self.model, self.params, self.body, distance_m, creep_m,
                                      unknown, back))  # fmt: skip

    def _kept(self, result: CheckResult) -> CheckResult:
        """A check's views kept for the stop's record, its obstacle points for later drives."""
        self.looks.extend(result.views)
        self.seen.extend((self.places, point) for point in result.obstacles)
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


__all__ = ["ExploreEnd", "ExplorePolicy", "ExploreResult", "ExploreRun", "ExploreStop", "Journal"]
