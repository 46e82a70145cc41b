"""[M07] III-C homing: localise, plan to a station node, servo along the route, dock by the marker.

1. Localise a fresh zero-tilt panorama (:meth:`Localiser.localise_panorama`); the aligned views
   give the robot's heading relative to the node (``pan_node - pan_query``).
2. Plan the cheapest route to a station-flagged node ([M07] III-C, :meth:`Planner.route` with
   [M07] learned weights or [S08] travel time); of the station nodes only those whose stored
   views show the marker within ``dock_range_m`` are targets (a station seen from across the
   arena is no place to dock from: obstacles stand between), all of them when none is that near.
3. Servo to each waypoint in turn ([S08] II-D, :class:`imgnav.control.servo.Servo`); the pose
   reached at one waypoint, carried through the edge ``T_next_this``, is the next one's guess.
   A servo that fails triggers a re-localisation and a new plan (at most ``max_replans``).
4. [M07] III-C weights: at each waypoint the edge followed is reinforced (-10) and the other
   edges leaving that waypoint (not the one arrived by) decay (+10), removal above 150
   (:func:`update_weights`), on a copy of the map that is returned (the caller saves it).
5. Dock: find the station's marker (:mod:`imgnav.control.home_marker`) and drive to the point
   ``robot_radius + stop_gap`` in front of its face.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass

import cv2
import numpy as np

from imgnav.control.home_dock import DockResult, dock
from imgnav.control.home_marker import MarkerGeometry, sight_marker
from imgnav.control.robot import Robot
from imgnav.control.servo import Servo, ServoResult
from imgnav.control.servo_geometry import compose, pose_from_relative, wrap
from imgnav.errors import LocalisationError, NoRouteError
from imgnav.graph.model import EdgeKind, MapGraph
from imgnav.graph.plan import Planner, station_nodes
from imgnav.graph.weights import update_weights
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.session.calibration import CameraCalibration
from imgnav.session.model import Pose2D

MAX_REPLANS = 2  # re-localise and re-plan at most this often after a failed servo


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


def drivable(graph: MapGraph, max_shortcut_m: float) -> MapGraph:
    """The map's edges a straight drive can follow: route edges (driven when mapping) and short others.

    A loop or recognised edge joins two places that look alike, not a path driven between them;
    a long one may cross an obstacle. The edge objects are shared (weight updates show in both).
    """
    edges = {k: e for k, e in graph.edges.items() if e.kind is EdgeKind.ROUTE or e.pose.distance_m <= max_shortcut_m}
    return MapGraph(graph.nodes, edges, graph.builder, graph.sources, graph.params_json)


def marker_range_m(graph: MapGraph, node: int, calib: CameraCalibration, marker: MarkerGeometry, marker_id: int
                   ) -> float:  # fmt: skip
    """The nearest the station's marker appears in ``node``'s stored views (inf when not sighted)."""
    best = math.inf
    for view in graph.nodes[node].views:
        image = cv2.imdecode(np.frombuffer(view.jpeg, np.uint8), cv2.IMREAD_COLOR) if view.jpeg else None
        if image is None:
            continue
        seen = sight_marker(np.asarray(image, np.uint8), calib, view.pan_rad, 0.0, marker, marker_id)
        if seen is not None:
            best = min(best, seen.range_m)
    return best


def dock_targets(graph: MapGraph, calib: CameraCalibration, marker: MarkerGeometry, params: Params) -> list[int]:
    """Station nodes ([M07] III-C) from which the marker is near enough to dock: within ``dock_range_m``.

    Every station node when none is that near (or the stored images cannot be read).
    """
    stations = station_nodes(graph)
    ranges = {n: marker_range_m(graph, n, calib, marker, params.home.station_marker_id) for n in stations}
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


def home(robot: Robot, graph: MapGraph, localiser: Localiser, marker: MarkerGeometry, params: Params) -> HomeResult:
    """Drive the robot to the charging station ([M07] III-C), docking by its marker.

    Args:
        robot: the robot.
        graph: the map (unchanged; the updated weights come back on the result).
        localiser: answers panoramas against ``graph`` (its index).
        marker: the station marker's metric geometry.
        params: servo, home, graph (weights) and feature params.
    """
    hp = params.home
    out = copy_weights(graph)
    servo = Servo(graph, localiser.features, params)
    targets = dock_targets(graph, robot.calibration, marker, params)
    results: list[ServoResult] = []
    removed: list[tuple[int, int]] = []
    route: tuple[int, ...] = ()
    for _try in range(MAX_REPLANS + 1):
        where = localise_here(robot, localiser, graph)
        if where is None:
            return HomeResult(False, False, route, tuple(results), None, "not localised", out, tuple(removed))
        node, guess = where
        try:
            route = Planner(drivable(out, hp.max_shortcut_m), hp.weights).route(node, targets).nodes
        except NoRouteError as err:
            return HomeResult(False, False, route, tuple(results), None, str(err), out, tuple(removed))
        reached, guess = _follow(robot, servo, out, route, guess, params, results, removed)
        if reached:
            result = dock(robot, marker, hp, None)
            why = "" if result.docked else result.reason
            return HomeResult(True, result.docked, route, tuple(results), result, why, out, tuple(removed))
    why = f"servo failed {MAX_REPLANS + 1} times: {results[-1].reason if results else 'no servo'}"
    return HomeResult(False, False, route, tuple(results), None, why, out, tuple(removed))


def _follow(robot: Robot, servo: Servo, graph: MapGraph, route: tuple[int, ...], guess: Pose2D, params: Params,
            results: list[ServoResult], removed: list[tuple[int, int]]) -> tuple[bool, Pose2D]:  # fmt: skip
    """Servo along ``route``, updating ``graph``'s weights; (reached the last node, pose guess there)."""
    sp = params.servo
    for k, node in enumerate(route):
        last = k == len(route) - 1
        result = servo.to_node(robot, node, guess, sp.tolerance_m if last else sp.via_tolerance_m)
        results.append(result)
        if not result.reached:
            return False, result.pose
        if last:
            return True, result.pose
        nxt = route[k + 1]
        arrived = route[k - 1] if k > 0 else None
        offered = [(node, nb) for nb in graph.neighbours(node) if nb not in (nxt, arrived)]
        removed += update_weights(graph, (node, nxt), offered, params.graph)
        edge = servo.graph.edges[(min(node, nxt), max(node, nxt))]
        guess = compose(pose_from_relative(edge.pose_from(nxt)), result.pose)
    return False, guess


__all__ = ["HomeResult", "copy_weights", "dock_targets", "drivable", "marker_range_m", "home", "localise_here"]
