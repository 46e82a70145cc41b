"""Report sections of a map (drawing, statistics, a planned route, relative-pose scores) and of a query run on it."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from imgnav.adapters.map_store import load_map
from imgnav.adapters.mcap import open_session
from imgnav.adapters.world_files import load_world
from imgnav.api.evaluate import eval_relpose
from imgnav.api.graph import format_stat
from imgnav.api.report_model import OnStep, Picture, ReportOptions, Section, SectionKind, Table, safe_name
from imgnav.errors import ImgnavError, NoRouteError
from imgnav.graph.draw import draw_map
from imgnav.graph.layout import layout_nodes
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import Planner, Route
from imgnav.graph.summary import graph_stats
from imgnav.session import Pose2D
from imgnav.sim.topdown import MapLayers
from imgnav.sim.topdown import draw_map as draw_world

ROUTE_TRIES = 50  # far-apart node pairs tried before giving up on a route (pairs in other components fail)


def _source_odometry(graph: MapGraph, notes: list[str]) -> list[Pose2D]:
    """The odometry of the map's source runs that are still here (the trajectory drawn under the map)."""
    track: list[Pose2D] = []
    for source in graph.sources:
        path = Path(source)
        if path.suffix.lower() != ".mcap" or not path.is_file():
            continue
        try:
            track += open_session(path).trajectories()[1]
        except ImgnavError as err:
            notes.append(f"trajectory of {path.name} not drawn: {err}")
    return track


def _sim_world(graph: MapGraph) -> str | None:
    """The world of a map made by ``imgnav explore --sim WORLD`` (its source reads ``sim:WORLD ...``)."""
    for source in graph.sources:
        if source.startswith("sim:"):
            return source.removeprefix("sim:").split(" ", 1)[0] or None
    return None


def _map_pictures(path: Path, graph: MapGraph, notes: list[str]) -> list[Picture]:
    stem = safe_name(path.stem)
    track = _source_odometry(graph, notes)
    caption = "nodes at their odometry poses, edges by kind" + (", source odometry light blue" if track else "")
    pictures = [Picture(f"{stem}-map", draw_map(graph, trajectory=track or None), caption)]
    world_name = _sim_world(graph)
    if world_name is not None:
        try:
            world = load_world(world_name)
        except ImgnavError as err:
            notes.append(f"world {world_name} not drawn: {err}")
        else:
            poses = [n.odom for n in graph.nodes if n.odom is not None]
            layers = MapLayers(odometry=poses, robot=poses[-1] if poses else None)
            pictures.append(Picture(f"{stem}-world", draw_world(world, layers),
                                    f"world '{world_name}' from above, the nodes' odometry path red"))  # fmt: skip
    return pictures


def far_route(graph: MapGraph, weights: str = "s08") -> Route | None:
    """The route between the two nodes farthest apart (as drawn) that a route joins; None: no such pair."""
    if len(graph.nodes) < 2:
        return None
    pos = layout_nodes(graph)
    dist = np.linalg.norm(pos[:, None, :] - pos[None, :, :], axis=2)
    a, b = np.triu_indices(len(graph.nodes), k=1)
    order = np.argsort(-dist[a, b], kind="stable")[:ROUTE_TRIES]
    planner = Planner(graph, weights)
    for k in order:
        try:
            return planner.route(int(a[k]), [int(b[k])])
        except NoRouteError:
            continue
    return None


def _route_section(path: Path, graph: MapGraph) -> list[Section]:
    route = far_route(graph)
    if route is None:
        return [Section(SectionKind.ROUTE, path.name, "no route", ("no two nodes of this map are joined by a route",))]
    rows = ((str(route.source), str(route.target), str(len(route.nodes)), f"{route.cost:.1f}", f"{route.length_m:.2f}",
             " ".join(map(str, route.nodes))),)  # fmt: skip
    table = Table(("from", "to", "waypoints", f"cost ({route.weights})", "length m", "nodes"), rows,
                  f"as 'imgnav plan {path.name} --from {route.source} --to {route.target}'")  # fmt: skip
    picture = Picture(f"{safe_name(path.stem)}-route", draw_map(graph, route=list(route.nodes)),
                      f"route {route.source} -> {route.target}, thick green")  # fmt: skip
    summary = f"{route.source} -> {route.target}: {len(route.nodes)} waypoints, {route.length_m:.1f} m"
    notes = ("between the two nodes farthest apart on the drawing",)
    return [Section(SectionKind.ROUTE, path.name, summary, notes, (table,), (picture,))]


def _relpose_section(path: Path, graph: MapGraph, worst: int) -> list[Section]:
    runs = [Path(s) for s in graph.sources]
    if len(runs) != 1 or not runs[0].is_file():
        return []
    try:
        result = eval_relpose(path, runs[0])
    except ImgnavError as err:
        return [Section(SectionKind.EVALUATION, f"{path.name}: relative poses", "not scored", (str(err),))]
    s = result.summary
    rows = (("edges", str(s.edges)), ("from the essential matrix", f"{s.essential_share:.0%}"),
            ("rotation error median / p90", f"{s.median_rotation_deg:.2f} / {s.p90_rotation_deg:.2f} deg"),
            ("direction error median / p90", f"{s.median_direction_deg:.2f} / {s.p90_direction_deg:.2f} deg"),
            ("scale error median", f"{s.median_abs_scale_m * 100:.1f} cm ({s.median_rel_scale:.1%})"),
            ("edges without truth", str(result.unmatched_edges)))  # fmt: skip
    bad = sorted(result.edges, key=lambda e: -e.rotation_deg)[:worst]
    worst_rows = tuple((f"{e.a}-{e.b}", e.kind, str(e.inliers), f"{e.rotation_deg:.2f}", format_stat(e.direction_deg),
                        f"{e.scale_m * 100:.1f}") for e in bad)  # fmt: skip
    tables = (Table(("score", "value"), rows, f"as 'imgnav eval relpose {path.name} --truth {runs[0].name}'"),
              Table(("edge", "kind", "inliers", "rotation error deg", "direction error deg", "scale error cm"),
                    worst_rows, f"the {len(bad)} worst edges by rotation error"))  # fmt: skip
    summary = f"rotation error median {s.median_rotation_deg:.2f} deg over {s.edges} edges"
    return [Section(SectionKind.EVALUATION, f"{path.name}: relative poses", summary, tables=tables)]


def map_sections(path: Path, opts: ReportOptions, step: OnStep) -> list[Section]:
    """The map's drawing (with the source trajectory, or the simulated world), statistics, a route and scores."""
    step(f"{path.name}: map")
    graph = load_map(path)
    notes: list[str] = []
    pictures = _map_pictures(path, graph, notes)
    stats = graph_stats(graph)
    table = Table(("quantity", "value"), tuple((k, format_stat(v)) for k, v in stats.items()),
                  f"as 'imgnav graph inspect {path.name}'")  # fmt: skip
    sources = ", ".join(graph.sources) or "-"
    summary = f"{stats['nodes']} nodes, {stats['edges']} edges, builder {graph.builder}"
    sections = [Section(SectionKind.MAP, path.name, summary, (f"built from {sources}", *notes), (table,),
                        tuple(pictures))]  # fmt: skip
    step(f"{path.name}: route")
    sections += _route_section(path, graph)
    if opts.evaluate:
        step(f"{path.name}: relative poses")
        sections += _relpose_section(path, graph, opts.worst)
    return sections
