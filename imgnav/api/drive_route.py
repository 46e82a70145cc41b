"""``imgnav drive goto`` and ``drive home``: the servoing and homing runs, live.

The loops that drive the robot live in :mod:`imgnav.control`; this module finds the goal, calls
them and turns what they return into a :class:`RouteRun`.

* goto ([S08] II-D): the goal is a node id, or an image localised against the map
  (:func:`goal_node`). :func:`imgnav.control.goto.goto` localises a zero-tilt panorama, plans the
  fastest route ([S08] travel-time weights over the drivable edges) and servos to each waypoint
  in turn; a servo that fails triggers a re-localisation and a new plan, at most
  :data:`~imgnav.control.goto.MAX_REPLANS` times, then the run stops with the last servo's reason.
  Each phase ("localising", "waypoint 2 of 5 (node 7)") is shown on the live panel.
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
from imgnav.control.goto import goto as goto_node
from imgnav.control.home import home
from imgnav.control.home_marker import MarkerGeometry
from imgnav.errors import ConfigError, LocalisationError, MappingError
from imgnav.graph.model import MapGraph
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import RobotModel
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
    """[S08] II-D goto by :func:`imgnav.control.goto.goto`, each phase shown on the live panel.

    Never raises for a lost view or a missing route: the run stops with the reason.
    """

    def shown(phase: str, doing: str) -> None:
        robot.phase = phase
        if doing:
            robot.report(doing)

    result = goto_node(robot, graph, localiser, goal, params, on_phase=shown)
    return RouteRun(goal_text, result.arrived, None, result.route, result.reached, result.reason)


def home_run(robot: Watched, graph: MapGraph, localiser: Localiser, marker: MarkerGeometry, params: Params,
             body: RobotModel) -> RouteRun:  # fmt: skip
    """[M07] III-C homing by :func:`imgnav.control.home.home`; the updated map rides on the result."""
    robot.phase = "homing (localise, plan to the station, servo, dock)"
    result = home(robot, graph, localiser, marker, params, body)
    reached = sum(s.reached for s in result.servo)
    return RouteRun("station", result.reached_station_node, result.docked, result.route, reached, result.reason,
                    result.graph, result.removed_edges)  # fmt: skip


__all__ = ["RouteRun", "goal_node", "goto", "home_run", "marker_geometry"]
