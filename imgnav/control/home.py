"""[M07] III-C homing: localise, plan to a station node, servo along the route, dock by the marker.

1. Localise a fresh zero-tilt panorama (:meth:`Localiser.localise_panorama`); the aligned views
   give the robot's heading relative to the node (``pan_node - pan_query``).
2. Plan the cheapest route to a station-flagged node ([M07] III-C, :meth:`Planner.route` with
   [M07] learned weights or [S08] travel time); of the station nodes only those whose stored
   views show the marker within ``dock_range_m`` are targets (a station seen from across the
   arena is no place to dock from: obstacles stand between), all of them when none is that near.
3. Servo to each waypoint in turn ([S08] II-D, :class:`imgnav.control.servo.Servo`); the pose
   reached at one waypoint, carried through the edge ``T_next_this``, is the next one's guess.
   The route's first node is reached within the tight ``tolerance_m``: the map's edges are
   straight drives known to be free from their nodes, not from beside them.
   A servo that fails (views lost) triggers a re-localisation and a new plan; one that is
   blocked (the bump sensor stopped the drive) rejoins the map at a node first (:func:`rejoin`):
   a blocked edge is left out of later plans and decays ([M07] III-C). At most ``max_replans``
   new plans.
4. [M07] III-C weights: at each waypoint the edge followed is reinforced (-10) and the other
   edges leaving that waypoint (not the one arrived by) decay (+10), removal above 150
   (:func:`update_weights`), on a copy of the map that is returned (the caller saves it).
5. Dock: find the station's marker (:mod:`imgnav.control.home_marker`), first where the station
   node's stored views saw it, and drive to the point ``robot_radius + stop_gap`` in front of its face.
"""

from __future__ import annotations

import dataclasses
import logging
import math
from collections.abc import Collection
from dataclasses import dataclass

import cv2
import numpy as np

from imgnav.control.home_dock import DockResult, dock, sighting_in_robot
from imgnav.control.home_marker import MarkerGeometry, MarkerSighting, sight_marker
from imgnav.control.servo import Servo, ServoResult, ServoStatus
from imgnav.control.servo_geometry import compose, pose_from_relative, wrap
from imgnav.errors import LocalisationError, NoRouteError
from imgnav.graph.model import EdgeKind, MapGraph
from imgnav.graph.plan import Planner, station_nodes
from imgnav.graph.weights import update_weights
from imgnav.localise.localiser import Localiser
from imgnav.params import HomeParams, Params
from imgnav.robot import Robot, RobotModel
from imgnav.session.calibration import CameraCalibration
from imgnav.session.model import Pose2D

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class HomeResult:
    """How one homing run ended.

    Attributes:
        reached_station_node: the route's last (station) node was reached by servoing.
        docked: the marker approach ended at its stopping point.
        route: the nodes of the (last) planned route.
        servo: every servo result, in order.
        dock: the marker approach, when it ran.
        reason: why it stopped short ("" on success).
        graph: the map with the [M07] weights updated (a copy; the input is unchanged).
        removed_edges: edges removed by the weight update.
    """

    reached_station_node: bool
    docked: bool
    route: tuple[int, ...]
    servo: tuple[ServoResult, ...]
    dock: DockResult | None
    reason: str
    graph: MapGraph
    removed_edges: tuple[tuple[int, int], ...]


def copy_weights(graph: MapGraph) -> MapGraph:
    """The map with its own edge objects (the nodes, views and features are shared, read-only)."""
    edges = {k: dataclasses.replace(e) for k, e in graph.edges.items()}
    return MapGraph(graph.nodes, edges, graph.builder, list(graph.sources), graph.params_json)


def drivable(graph: MapGraph, max_shortcut_m: float, blocked: Collection[tuple[int, int]] = ()) -> MapGraph:
    """The map's edges a straight drive can follow: route edges (driven when mapping) and short others.

    A loop or recognised edge joins two places that look alike, not a path driven between them;
    a long one may cross an obstacle. Edges in ``blocked`` (``(a, b)``, ``a < b``: a drive along
    them bumped) are left out. The edge objects are shared (weight updates show in both).
    """
    edges = {k: e for k, e in graph.edges.items()
             if (e.kind is EdgeKind.ROUTE or e.pose.distance_m <= max_shortcut_m) and k not in blocked}  # fmt: skip
    return MapGraph(graph.nodes, edges, graph.builder, graph.sources, graph.params_json)


def marker_in_node(graph: MapGraph, node: int, calib: CameraCalibration, marker: MarkerGeometry, marker_id: int
                   ) -> MarkerSighting | None:  # fmt: skip
    """The nearest sighting of the station's marker in ``node``'s stored views (its robot frame), or None."""
    best: MarkerSighting | None = None
    for view in graph.nodes[node].views:
        image = cv2.imdecode(np.frombuffer(view.jpeg, np.uint8), cv2.IMREAD_COLOR) if view.jpeg else None
        if image is None:
            continue
        seen = sight_marker(np.asarray(image, np.uint8), calib, view.pan_rad, 0.0, marker, marker_id)
        if seen is not None and (best is None or seen.range_m < best.range_m):
            best = seen
    return best


def marker_range_m(graph: MapGraph, node: int, calib: CameraCalibration, marker: MarkerGeometry, marker_id: int
                   ) -> float:  # fmt: skip
    """The nearest the station's marker appears in ``node``'s stored views (inf when not sighted)."""
    seen = marker_in_node(graph, node, calib, marker, marker_id)
    return math.inf if seen is None else seen.range_m


def dock_targets(graph: MapGraph, calib: CameraCalibration, marker: MarkerGeometry, params: Params,
                 body: RobotModel) -> list[int]:
    """Station nodes ([M07] III-C) from which the marker is near enough to dock: within ``dock_range_m``.

    Every station node when none is that near (or the stored images cannot be read).
    """
    stations = station_nodes(graph)
    ranges = {n: marker_range_m(graph, n, calib, marker, body.station_marker_id) for n in stations}
    near = [n for n in stations if ranges[n] <= params.home.dock_range_m]
    return near or stations


def localise_here(robot: Robot, localiser: Localiser, graph: MapGraph) -> tuple[int, Pose2D] | None:
    """(node, heading guess in its frame) from a fresh panorama at the map's pans, or None."""
    pans = [v.pan_rad for v in graph.nodes[0].views]
    views = [(f"home-{i}", pan, localiser.features(robot.capture(pan, 0.0).image)) for i, pan in enumerate(pans)]
    try:
        answers = localiser.localise_panorama(views)
    except LocalisationError:
        return None
    good = [(a, pan) for a, (_fid, pan, _f) in zip(answers, views, strict=True) if a.localised and a.best is not None]
    if not good:
        return None
    node = good[0][0].best.node if good[0][0].best is not None else 0
    offsets = [wrap(graph.nodes[node].views[a.best.view].pan_rad - pan) for a, pan in good
               if a.best is not None and a.best.node == node]  # fmt: skip
    s, c = sum(math.sin(o) for o in offsets), sum(math.cos(o) for o in offsets)
    return node, Pose2D(0.0, 0.0, math.atan2(s, c))


def home(robot: Robot, graph: MapGraph, localiser: Localiser, marker: MarkerGeometry, params: Params,
         body: RobotModel) -> HomeResult:
    """Drive the robot to the charging station ([M07] III-C), docking by its marker.

    Each try plans from a node (the localised one, or the one a blocked drive rejoined) and
    follows the route; a failed servo re-localises, a blocked one rejoins the map
    (:func:`rejoin`); at most ``1 + params.home.max_replans`` plans.

    Args:
        robot: the robot.
        graph: the map (unchanged; the updated weights come back on the result).
        localiser: answers panoramas against ``graph`` (its index).
        marker: the station marker's metric geometry.
        params: servo, home, graph (weights) and feature params.
        body: the robot model (its radius, head limits, camera height and station marker id).
    """
    hp = params.home
    out = copy_weights(graph)
    servo = Servo(graph, localiser.features, params)
    targets = dock_targets(graph, robot.calibration, marker, params, body)
    results: list[ServoResult] = []
    removed: list[tuple[int, int]] = []
    blocked: set[tuple[int, int]] = set()
    route: tuple[int, ...] = ()
    at: tuple[int, Pose2D] | None = None
    for _try in range(hp.max_replans + 1):
        at = at or localise_here(robot, localiser, graph)
        if at is None:
            return HomeResult(False, False, route, tuple(results), None, "not localised", out, tuple(removed))
        node, guess = at
        usable = drivable(out, hp.max_shortcut_m, blocked)
        try:
            route = Planner(usable, hp.weights).route(node, targets).nodes
        except NoRouteError as err:
            log.info("home: no route from node %d to a station node (%s)", node, err)
            return HomeResult(False, False, route, tuple(results), None, str(err), out, tuple(removed))
        log.info("home: at node %d, route %s", node, list(route))
        k = _follow(robot, servo, out, route, guess, params, results, removed)
        if results[-1].reached:
            result = _dock_from(robot, graph, route[-1], results[-1].pose, marker, hp, body)
            log.info("home: %s", "docked" if result.docked else f"not docked: {result.reason}")
            why = "" if result.docked else result.reason
            return HomeResult(True, result.docked, route, tuple(results), result, why, out, tuple(removed))
        at = None
        log.info("home: servo %s (%s); re-plan", results[-1].status, results[-1].reason)
        if results[-1].status is ServoStatus.BLOCKED:
            known = set(blocked)
            at = rejoin(robot, servo, usable, route, k, results, blocked)
            removed += _decay_blocked(out, blocked - known, params)
    why = f"no route followed in {hp.max_replans + 1} plans: {results[-1].reason if results else 'no servo'}"
    return HomeResult(False, False, route, tuple(results), None, why, out, tuple(removed))


def _dock_from(robot: Robot, graph: MapGraph, node: int, pose: Pose2D, marker: MarkerGeometry, hp: HomeParams,
               body: RobotModel) -> DockResult:  # fmt: skip
    """Dock from station node ``node`` with the robot at ``pose`` there.

    [M07] III-C: at the last vertex the station is seen; where its stored views saw the marker,
    carried to the robot's pose, is where the head looks first.
    """
    seen = marker_in_node(graph, node, robot.calibration, marker, body.station_marker_id)
    if seen is None:
        return dock(robot, marker, hp, body, None)
    here = sighting_in_robot(seen, pose)
    return dock(robot, marker, hp, body, math.atan2(here.y_m, here.x_m), here.range_m)


def rejoin(robot: Robot, servo: Servo, graph: MapGraph, route: tuple[int, ...], k: int, results: list[ServoResult],
           blocked: set[tuple[int, int]]) -> tuple[int, Pose2D] | None:  # fmt: skip
    """After the drive to ``route[k]`` bumped: the node to plan from next and the pose there, or None.

    [S08] II-D's look-and-move drives straight at the waypoint; an edge of the map is a drive known
    to be free *from its node*. So when the drive left the route's first node (reached within the
    tight tolerance) the edge itself is blocked: it joins ``blocked`` and the robot replans from
    that node. Otherwise the robot was off the map's edges (an unmapped start, or a waypoint
    reached loosely): it servos, within the tight tolerance, to the blocked node's neighbours in
    ``graph`` nearest first (at most ``rejoin_nodes``), and replans from the first one reached.

    Args:
        robot, servo: as for :func:`home`.
        graph: the drivable map (its neighbours are the candidates).
        route, k: the route followed and the index of the waypoint the drive to bumped.
        results: the servo results so far (the blocked one last); the rejoin servos are appended.
        blocked: edges found blocked (updated).
    """
    target, pose = route[k], results[-1].pose
    if k == 1:
        blocked.add((min(route[0], target), max(route[0], target)))
        return route[0], pose_in(servo.graph, route[0], target, pose)
    sp, hp = servo.params.servo, servo.params.home
    choices = sorted(graph.neighbours(target), key=lambda nb: _distance_m(pose_in(servo.graph, nb, target, pose)))
    for nb in choices[: hp.rejoin_nodes]:
        result = servo.to_node(robot, nb, pose_in(servo.graph, nb, target, pose), sp.tolerance_m)
        results.append(result)
        if result.reached:
            return nb, result.pose
        pose = pose_in(servo.graph, target, nb, result.pose)
    return None


def pose_in(graph: MapGraph, frame: int, node: int, pose: Pose2D) -> Pose2D:
    """A pose given in ``node``'s robot frame, in its neighbour ``frame``'s (through the edge ``T_frame_node``)."""
    edge = graph.edges[(min(frame, node), max(frame, node))]
    return compose(pose_from_relative(edge.pose_from(frame)), pose)


def _distance_m(pose: Pose2D) -> float:
    return math.hypot(pose.x_m, pose.y_m)


def _decay_blocked(graph: MapGraph, edges: set[tuple[int, int]], params: Params) -> list[tuple[int, int]]:
    """[M07] III-C: an edge offered but not followed decays (+10); a newly blocked one could not be followed."""
    present = [e for e in sorted(edges) if e in graph.edges]
    return update_weights(graph, None, present, params.graph) if present else []


def _follow(robot: Robot, servo: Servo, graph: MapGraph, route: tuple[int, ...], guess: Pose2D, params: Params,
            results: list[ServoResult], removed: list[tuple[int, int]]) -> int:  # fmt: skip
    """Servo along ``route``, updating ``graph``'s weights; the index of the last waypoint servoed to.

    The first node is where the robot joins the map, so it is reached within the tight
    ``tolerance_m`` (the edges are free drives from the nodes); the intermediate ones within
    ``via_tolerance_m``.
    """
    sp = params.servo
    for k, node in enumerate(route):
        last = k == len(route) - 1
        result = servo.to_node(robot, node, guess, sp.tolerance_m if last or k == 0 else sp.via_tolerance_m)
        results.append(result)
        if not result.reached or last:
            return k
        nxt = route[k + 1]
        arrived = route[k - 1] if k > 0 else None
        offered = [(node, nb) for nb in graph.neighbours(node) if nb not in (nxt, arrived)]
        removed += update_weights(graph, (node, nxt), offered, params.graph)
        guess = pose_in(servo.graph, nxt, node, result.pose)
    return len(route) - 1


__all__ = ["HomeResult", "copy_weights", "dock_targets", "drivable", "home", "localise_here", "marker_in_node",
           "marker_range_m", "pose_in", "rejoin"]  # fmt: skip
