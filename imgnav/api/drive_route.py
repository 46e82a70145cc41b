"""``imgnav drive goto`` and ``drive home``: the servoing and homing loops, live.

* goto ([S08] II-D): the goal is a node id, or an image localised against the map
  (:func:`goal_node`). The robot localises its current view (a zero-tilt panorama,
  :func:`~imgnav.control.home.localise_here`), plans the fastest route ([S08] travel-time weights
  over the drivable edges) and servos to each waypoint in turn (:meth:`Servo.to_node`); a servo
  that fails triggers a re-localisation and a new plan, at most ``MAX_REPLANS`` times, then the
  run stops with the last servo's reason. The pose reached at one waypoint, carried through the
  edge, is the next one's guess (as in homing).
* home ([M07] III-C): :func:`imgnav.control.home.home` itself, exactly as ``eval home`` runs it
  (plan to the station nodes, servo, dock by the marker, [M07] weights updated on a copy of the
  map, which the caller saves).

The marker's metric geometry is given as ``W,H,Z`` (metres: width, height, centre height) or as
a world whose station's marker is used as the simulator draws it (:func:`marker_geometry`).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters.image_files import read_image
from imgnav.adapters.world_files import load_world
from imgnav.api.drive_status import Watched
from imgnav.control.home import MAX_REPLANS, drivable, home, localise_here
from imgnav.control.home_marker import MarkerGeometry
from imgnav.control.servo import Servo
from imgnav.control.servo_geometry import compose, pose_from_relative
from imgnav.errors import ConfigError, LocalisationError, MappingError, NoRouteError
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import Planner, RouteWeights
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session import Pose2D
from imgnav.sim.station_marker import marker_from_station


@dataclass(frozen=True, slots=True)
class RouteRun:
    """How a goto or home run ended.

    Attributes:
        goal: what was asked ("node 7", "image door.png -> node 7", "station").
        arrived: the goal node (home: the route's station node) was reached by servoing.
        docked: home: the marker approach ended at its stopping point; None for goto.
        route: the nodes of the last planned route.
        reached: waypoints reached (goto: of the last route; home: over all routes tried).
        reason: why it stopped short ("" on success).
        graph: home: the map with the [M07] weights updated; None for goto (the map is unchanged).
        removed_edges: home: edges removed by the weight update (weight above 150).
    """

    goal: str
    arrived: bool
    docked: bool | None
    route: tuple[int, ...]
    reached: int
    reason: str
    graph: MapGraph | None = None
    removed_edges: tuple[tuple[int, int], ...] = ()


def marker_geometry(spec: str) -> MarkerGeometry:
    """The station marker's geometry from ``W,H,Z`` (metres) or a world with a station.

    Raises:
        ConfigError: neither three numbers nor a world with a ``[station]``.
    """
    parts = spec.split(",")
    if len(parts) == 3:
        try:
            width_m, height_m, centre_m = (float(v) for v in parts)
        except ValueError:
            msg = f"--marker '{spec}': W,H,Z must be three numbers (metres: width, height, centre height)"
            raise ConfigError(msg) from None
        if min(width_m, height_m, centre_m) <= 0.0:
            msg = f"--marker '{spec}': width, height and centre height must be positive metres"
            raise ConfigError(msg)
        return MarkerGeometry(width_m, height_m, centre_m)
    station = load_world(spec).station
    if station is None:
        msg = f"--marker '{spec}': that world has no [station]; pass W,H,Z in metres or a world with one"
        raise ConfigError(msg)
    return marker_from_station(station)


def goal_node(target: str, graph: MapGraph, localiser: Localiser) -> tuple[int, str]:
    """(node id, how it was found) for a node id or an image localised against the map.

    Raises:
        MappingError: a node id the map does not have.
        ConfigError: neither a node id nor an image file.
        InputError: the image cannot be read.
        LocalisationError: the image is not localised on the map.
    """
    if target.lstrip("-").isdigit():
        node = int(target)
        if not 0 <= node < len(graph.nodes):
            msg = f"the map has nodes 0..{len(graph.nodes) - 1}; there is no node {node}"
            raise MappingError(msg)
        return node, f"node {node}"
    path = Path(target)
    if not path.is_file():
        msg = f"goto '{target}': neither a node id nor an image file; pass a node id or an image of the mapped place"
        raise ConfigError(msg)
    answer = localiser.localise(str(path), localiser.features(read_image(path).image))
    if not answer.localised or answer.best is None:
        score = answer.best.score if answer.best is not None else 0
        msg = (f"{path.name} is not localised on the map (best score {score} < "
               f"{localiser.params.localise.min_score}); use an image taken in the mapped place")  # fmt: skip
        raise LocalisationError(msg)
    return answer.best.node, f"image {path.name} -> node {answer.best.node}"


def goto(robot: Watched, graph: MapGraph, localiser: Localiser, goal: int, goal_text: str, params: Params) -> RouteRun:
    """Localise, plan and servo to ``goal``; re-localise and re-plan after a failed servo.

    Never raises for a lost view or a missing route: the run stops with the reason.
    """
    servo = Servo(graph, localiser.features, params)
    usable = drivable(graph, params.home.max_shortcut_m)
    route: tuple[int, ...] = ()
    reached, why = 0, ""
    for attempt in range(MAX_REPLANS + 1):
        robot.phase = "localising" + (f" (re-plan {attempt} of {MAX_REPLANS})" if attempt else "")
        where = localise_here(robot, localiser, graph)
        if where is None:
            why = "not localised: no panorama view matched the map"
            return RouteRun(goal_text, False, None, route, reached, why)
        node, guess = where
        try:
            route = Planner(usable, RouteWeights.S08).route(node, [goal]).nodes
        except NoRouteError as err:
            return RouteRun(goal_text, False, None, route, reached, str(err))
        reached, why = _follow(robot, servo, usable, route, guess, params)
        if reached == len(route):
            return RouteRun(goal_text, True, None, route, reached, "")
    why = f"servo failed {MAX_REPLANS + 1} times: {why}"
    return RouteRun(goal_text, False, None, route, reached, why)


def _follow(robot: Watched, servo: Servo, graph: MapGraph, route: tuple[int, ...], guess: Pose2D, params: Params
            ) -> tuple[int, str]:  # fmt: skip
    """Servo along ``route``; (waypoints reached, the failed servo's reason or "")."""
    sp = params.servo
    for k, node in enumerate(route):
        robot.phase = f"waypoint {k + 1} of {len(route)} (node {node})"
        robot.report("servo")
        last = k == len(route) - 1
        result = servo.to_node(robot, node, guess, sp.tolerance_m if last else sp.via_tolerance_m)
        if not result.reached:
            return k, result.reason
        if not last:
            nxt = route[k + 1]
            edge = graph.edges[(min(node, nxt), max(node, nxt))]
            guess = compose(pose_from_relative(edge.pose_from(nxt)), result.pose)
    return len(route), ""


def home_run(robot: Watched, graph: MapGraph, localiser: Localiser, marker: MarkerGeometry, params: Params,
             body: RobotModel) -> RouteRun:  # fmt: skip
    """[M07] III-C homing by :func:`imgnav.control.home.home`; the updated map rides on the result."""
    robot.phase = "homing (localise, plan to the station, servo, dock)"
    result = home(robot, graph, localiser, marker, params, body)
    reached = sum(s.reached for s in result.servo)
    return RouteRun("station", result.reached_station_node, result.docked, result.route, reached, result.reason,
                    result.graph, result.removed_edges)  # fmt: skip


__all__ = ["RouteRun", "goal_node", "goto", "home_run", "marker_geometry"]
