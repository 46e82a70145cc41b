"""``imgnav plan``: a route over the map from a node or image to a node, image or the station.

Holds :class:`PlanReport` and :func:`plan_route` (Dijkstra over the map's edge weights), with the
resolution of a route's ends: a node id, a stored frame id, ``station``, or an image file localised
on the map first.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters.frame_sources import SourcedFrame, iter_inputs
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import load_index, load_map
from imgnav.errors import LocalisationError, MappingError
from imgnav.graph.draw import draw_map
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import Planner, Route, station_nodes
from imgnav.localise.localiser import Localiser
from imgnav.params import Params


@dataclass(frozen=True, slots=True)
class PlanReport:
    """``plan``: the route, its waypoints' frame ids, and how the ends were found."""

    map_path: Path
    route: Route
    frame_ids: tuple[tuple[str, ...], ...]  # per waypoint, its stored images
    start: str  # how the start was given (node, image -> node)
    goal: str
    picture: Path | None
    seconds: float


def _resolve(end: str, loc: Localiser | None, graph: MapGraph, map_path: Path, params: Params) -> tuple[list[int], str]:
    """Node ids for NODE, IMAGE (localised first) or ``station``."""
    if end == "station":
        return station_nodes(graph), "station"
    if end.lstrip("-").isdigit():
        node = int(end)
        if not 0 <= node < len(graph.nodes):
            msg = f"the map has nodes 0..{len(graph.nodes) - 1}; there is no node {node}"
            raise MappingError(msg)
        return [node], f"node {node}"
    found = graph.find_frame(end)
    if found is not None:
        return [found[0]], f"stored image {end} (node {found[0]})"
    path = Path(end)
    if not path.exists():
        msg = f"'{end}' is neither a node id, a stored frame id, 'station' nor an image file"
        raise MappingError(msg)
    localiser = loc or Localiser(graph, load_index(map_path), params)
    frame = next(iter(f for f in iter_inputs([path]) if isinstance(f, SourcedFrame)), None)
    if frame is None:
        msg = f"{path}: not a readable image"
        raise LocalisationError(msg)
    result = localiser.localise(str(path), localiser.features(frame.frame.image))
    if not result.localised or result.best is None:
        score = result.best.score if result.best else 0
        msg = (f"{path.name} is not localised on the map (best score {score} < "
               f"{params.localise.min_score}); use an image taken in the mapped place")  # fmt: skip
        raise LocalisationError(msg)
    return [result.best.node], f"image {path.name} -> node {result.best.node} ({result.best.score} verified)"


def plan_route(map_path: Path, start: str, goal: str, weights: str = "s08", params: Params | None = None,
               png: Path | None = None) -> PlanReport:  # fmt: skip
    """Dijkstra over the map's edge weights from a node or image to a node, image or the station.

    Raises:
        NoRouteError: no route (different components, no station).
        MappingError, LocalisationError: an end cannot be found on the map.
    """
    p = params or Params()
    graph = load_map(map_path)
    t0 = time.perf_counter()
    sources, start_text = _resolve(start, None, graph, map_path, p)
    targets, goal_text = _resolve(goal, None, graph, map_path, p)
    route = Planner(graph, weights).route(sources[0], targets)
    seconds = time.perf_counter() - t0
    frame_ids = tuple(tuple(v.frame_id for v in graph.nodes[n].views) for n in route.nodes)
    picture = write_image(png, draw_map(graph, route=list(route.nodes))) if png is not None else None
    return PlanReport(map_path, route, frame_ids, start_text, goal_text, picture, seconds)


__all__ = ["PlanReport", "plan_route"]
