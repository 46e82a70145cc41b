"""``imgnav graph``: build the topological map from sessions, inspect it, export it."""

from __future__ import annotations

import dataclasses
import json
import math
import time
from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from imgnav import __version__
from imgnav.adapters.frame_sources import InputFailure, iter_inputs
from imgnav.adapters.graph_export import export_graphml, export_json, export_mcap
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import load_map, save_map
from imgnav.adapters.mcap import open_session
from imgnav.api.replay import RecordedRun, recorded_run
from imgnav.errors import InputError, LocalisationError, MappingError
from imgnav.graph.build import BUILDERS, BuildEvent, Stop, StopAssembler
from imgnav.graph.chart import draw_growth
from imgnav.graph.draw import draw_map
from imgnav.graph.model import MapGraph, NodeFlag
from imgnav.graph.panorama import draw_node
from imgnav.graph.summary import graph_stats, growth_curve
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session import CameraCalibration, Frame

OnFrame = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class BuildOptions:
    """How ``graph build`` runs."""

    builder: str = "sequence"
    params: Params = field(default_factory=Params)
    calibration: CameraCalibration | None = None  # for sessions without CameraInfo
    robot: RobotModel = field(default_factory=RobotModel)  # the station marker id flags station nodes
    fov_deg: float | None = None  # no calibration: an ideal pinhole of this horizontal field of view, degrees


@dataclass(frozen=True, slots=True)
class BuildReport:
    """What ``graph build`` made."""

    output: Path
    builder: str
    sessions: tuple[str, ...]
    frames: int  # frames read
    stops: int  # panoramas seen
    nodes: int
    edges: int
    stations: int
    seconds: float
    events: tuple[BuildEvent, ...] = ()
    index_note: str = ""
    replayed: bool = False  # an exploration's recording: its stop log replayed with the run's params
    pose_note: str = ""  # what the edges rest on when the views had no calibration or no odometry

    @property
    def frames_per_s(self) -> float:
        return self.frames / self.seconds if self.seconds > 0 else 0.0


def _frames(run: Path) -> Iterator[Frame]:
    """A session's frames, or a folder's (or one file's) images in name order: no head angles (each a level
    view, its own stop), no odometry, no calibration."""
    if run.suffix.lower() == ".mcap" and not run.is_dir():
        yield from open_session(run).frames()
        return
    for item in iter_inputs([run]):
        if isinstance(item, InputFailure):
            raise InputError(item.message)
        yield item.frame


def _stops(runs: list[Path], counter: list[int], on_frame: OnFrame | None, params: Params) -> Iterator[Stop]:
    assembler = StopAssembler(params.graph)
    for source, run in enumerate(runs):
        for frame in _frames(run):
            counter[0] += 1
            if on_frame is not None:
                on_frame(frame.frame_id)
            done = assembler.push(frame, source)
            if done is not None:
                yield done
    last = assembler.flush()
    if last is not None:
        yield last


def build_graph(runs: list[Path], options: BuildOptions | None = None, on_frame: OnFrame | None = None
                ) -> tuple[MapGraph, BuildReport]:  # fmt: skip
    """Build a map from sessions, frame by frame (the same on-line builders ``drive`` uses).

    Raises:
        MappingError: unknown builder, or no panorama (zero-tilt) frames in the sessions.
        SessionError, DamagedSessionError: a session cannot be read.
    """
    opts = options or BuildOptions()
    if opts.builder not in BUILDERS:
        msg = f"unknown builder {opts.builder!r}; choose one of {', '.join(BUILDERS)}"
        raise MappingError(msg)
    if len(runs) == 1 and opts.builder == "sequence" and runs[0].suffix.lower() == ".mcap" and \
            (run := recorded_run(runs[0])) is not None:  # fmt: skip
        return _replayed(run)
    params = opts.params
    graph = MapGraph(builder=opts.builder, sources=[str(r) for r in runs], params_json=params_json(params))
    builder = BUILDERS[opts.builder](graph, params, opts.calibration, opts.robot)
    counter = [0]
    stops = 0
    events = []
    start = time.perf_counter()
    for stop in _stops(runs, counter, on_frame, params):
        stops += 1
        first = stop.frames[0]
        if builder.calibration is None and first.calibration is None and opts.fov_deg is not None:
            height, width = first.image.shape[:2]
            builder.calibration = CameraCalibration.from_fov(width, height, math.radians(opts.fov_deg))
        events += builder.add(stop)
    seconds = time.perf_counter() - start
    if not graph.nodes:
        msg = (f"no panorama views in {', '.join(r.name for r in runs)}: a node needs zero-tilt frames "
               "(head tilt within 1 deg of level); check --image-topic and the head topic")  # fmt: skip
        raise MappingError(msg)
    stations = sum(NodeFlag.STATION in n.flags for n in graph.nodes)
    report = BuildReport(Path(), opts.builder, tuple(str(r) for r in runs), counter[0], stops, len(graph.nodes),
                         len(graph.edges), stations, seconds, tuple(events),
                         pose_note=_pose_note(graph, builder.calibration is not None, opts.fov_deg))  # fmt: skip
    return graph, report


def _pose_note(graph: MapGraph, calibrated: bool, fov_deg: float | None) -> str:
    """One line on what the map's edges rest on, when the views lacked a calibration or odometry ("": both)."""
    odometry = any(n.odom is not None for n in graph.nodes)
    if calibrated and odometry:
        return ""
    if not calibrated and not odometry:
        return (f"a retrieval-only map: no camera calibration and no odometry, so {len(graph.nodes)} nodes in "
                "sequence order and no edges; localise works on it (pass --calib or --fov DEG for relative poses)")
    if not calibrated:
        return "no camera calibration: edges from odometry alone (pass --calib or --fov DEG for the essential matrix)"
    guess = f"an ideal {fov_deg:g} deg pinhole (--fov)" if fov_deg is not None else "the views' calibration"
    return f"no odometry: edges from the essential matrix with {guess}, directions only (distances unknown, 0)"


def _replayed(run: RecordedRun) -> tuple[MapGraph, BuildReport]:
    """An exploration's recording: the map its robot made, from its stop log (with the run's params)."""
    start = time.perf_counter()
    graph = run.graph()
    graph.params_json = params_json(run.params)
    frames = sum(len(s.observation.panorama) for s in run.stops)
    stations = sum(NodeFlag.STATION in n.flags for n in graph.nodes)
    report = BuildReport(Path(), "sequence", (str(run.path),), frames, len(run.stops), len(graph.nodes),
                         len(graph.edges), stations, time.perf_counter() - start, (), replayed=True)  # fmt: skip
    return graph, report


def build_map(runs: list[Path], output: Path, options: BuildOptions | None = None,
              on_frame: OnFrame | None = None) -> BuildReport:  # fmt: skip
    """Build a map and save it to ``output`` (atomically: an existing map survives any failure)."""
    graph, report = build_graph(runs, options, on_frame)
    params = (options or BuildOptions()).params
    index: RetrievalIndex | None = None
    try:
        index = train_index(graph, params.localise)
        note = f"retrieval index of {len(index)} views"
    except LocalisationError as err:  # a tiny map: saved without an index; localise says so
        note = str(err)
    path = save_map(graph, output, tool_version=__version__, index=index)
    return dataclasses.replace(report, output=path, index_note=note)


def params_json(params: Params) -> str:
    """The resolved params as JSON (recorded in the map; enums as their values)."""
    return json.dumps(dataclasses.asdict(params), default=str, sort_keys=True)


@dataclass(frozen=True, slots=True)
class InspectReport:
    """``graph inspect``: the map's statistics and the pictures written."""

    path: Path
    stats: dict[str, Any]
    pictures: tuple[Path, ...]


def inspect_map(path: Path, png: Path | None = None, node: int | None = None,
                growth_png: Path | None = None) -> InspectReport:  # fmt: skip
    """Statistics of a map; optionally its drawing, one node's panorama and neighbours, the growth plot."""
    graph = load_map(path)
    stats = graph_stats(graph)
    pictures = []
    if node is not None and not 0 <= node < len(graph.nodes):
        msg = f"{path.name} has nodes 0..{len(graph.nodes) - 1}; there is no node {node}"
        raise MappingError(msg)
    if png is not None:
        pictures.append(write_image(png, draw_map(graph)))
    if node is not None:
        target = (png.with_name(f"{png.stem}-node{node:04d}.png") if png is not None
                  else path.with_name(f"{path.stem}-node{node:04d}.png"))  # fmt: skip
        pictures.append(write_image(target, draw_node(graph, node)))
        stats["node"] = _node_summary(graph, node)
    if growth_png is not None:
        times, vertices, edges = growth_curve(graph)
        pictures.append(write_image(growth_png, draw_growth(times, vertices, edges)))
        stats["growth"] = _growth_samples(times, vertices, edges)
    return InspectReport(path, stats, tuple(pictures))


def _growth_samples(times: Any, vertices: Any, edges: Any) -> list[dict[str, float]]:
    """Vertices and edges at each quarter of the run's time ([M07] Fig. 7 in numbers)."""
    if len(times) == 0:
        return []
    samples = []
    for q in (0.25, 0.5, 0.75, 1.0):
        t = q * float(times[-1])
        i = max(int(np.searchsorted(times, t, side="right")) - 1, 0)
        samples.append({"time_s": round(t, 1), "vertices": int(vertices[i]), "edges": int(edges[i])})
    return samples


def _node_summary(graph: MapGraph, node: int) -> dict[str, Any]:
    n = graph.nodes[node]
    odom = None if n.odom is None else {"x_m": n.odom.x_m, "y_m": n.odom.y_m, "yaw_rad": n.odom.yaw_rad}
    return {
        "node": node, "frame_ids": [v.frame_id for v in n.views], "keypoints": [len(v.features) for v in n.views],
        "odom": odom, "flags": sorted(str(f) for f in n.flags), "neighbours": graph.neighbours(node),
    }  # fmt: skip


def growth_table(events: Iterable[BuildEvent]) -> list[tuple[int, int, int]]:
    """(stop, vertices, edges) after each stop: the data of [M07] Fig. 7."""
    rows, vertices, edges = [], 0, 0
    for i, event in enumerate(events):
        vertices += int(event.added)
        edges += len(event.edges)
        rows.append((i, vertices, edges))
    return rows




EXPORTERS = {"graphml": export_graphml, "json": export_json, "mcap": export_mcap}


def export_map(path: Path, fmt: str, output: Path | None = None) -> Path:
    """Write the map as GraphML, JSON (no images or descriptors) or an MCAP SceneUpdate (Foxglove draws it)."""
    if fmt not in EXPORTERS:
        msg = f"unknown export format {fmt!r}; choose one of {', '.join(EXPORTERS)}"
        raise MappingError(msg)
    target = output or path.with_suffix(f".{fmt}")
    return EXPORTERS[fmt](load_map(path), target)



def format_stat(value: Any) -> str:
    """One map statistic as table text: floats to 3 significant digits, NaN and None as "-", lists cut at 12."""
    if value is None:
        return "-"
    if isinstance(value, float):
        return "-" if math.isnan(value) else f"{value:.3g}"
    if isinstance(value, dict):
        return ", ".join(f"{k} {format_stat(v)}" for k, v in value.items())
    if isinstance(value, list | tuple):
        shown = ", ".join(format_stat(v) for v in value[:12])
        return shown + (f" ... ({len(value)})" if len(value) > 12 else "")
    return str(value)


__all__ = ["BuildOptions", "BuildReport", "InspectReport", "build_graph", "build_map", "export_map", "format_stat",
           "growth_table", "inspect_map", "params_json"]  # fmt: skip
