"""``imgnav eval home``: build (or load) a map of a simulated world, home from random starts, score.

The map, when none is given, comes from a recorded route through the world that passes the
station (:data:`ROUTES`; [M07]'s random walk rarely brings the robot near enough to dock from).
"""

from __future__ import annotations

import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from imgnav.adapters.map_store import load_index, load_map
from imgnav.adapters.world_files import load_world
from imgnav.api.graph import BuildOptions, build_graph
from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.errors import InputError, LocalisationError, MappingError
from imgnav.evaluation.home import HomeEval, evaluate_homing, sample_starts
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import station_nodes
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import RobotModel

# a lap of the aibo-arena pen that passes in front of the station (4.45, 3.55, facing -135 deg)
ROUTES: dict[str, tuple[tuple[float, float], ...]] = {
    "aibo-arena": ((3.0, 1.5), (4.3, 1.5), (4.3, 2.2), (3.95, 2.45), (3.9, 3.1), (3.6, 3.55), (2.4, 3.55),
                   (1.6, 3.5), (1.6, 2.5), (1.65, 1.55)),
}  # fmt: skip
START_REGIONS: dict[str, tuple[float, float, float, float]] = {
    "aibo-arena": (1.2, 1.1, 4.8, 3.9),  # inside the pen's boards
}


@dataclass(frozen=True, slots=True)
class HomeRequest:
    """What ``eval home`` runs."""

    world: str = "aibo-arena"
    starts: int = 20
    seed: int = 0
    map_path: Path | None = None
    map_stops: int = 40
    params: Params = field(default_factory=Params)
    robot: RobotModel = field(default_factory=RobotModel)


@dataclass(frozen=True, slots=True)
class HomeReport:
    """The evaluation and where its map came from."""

    evaluation: HomeEval
    map_source: str
    nodes: int
    station_nodes: int
    seconds: float


def _built_map(request: HomeRequest, folder: Path) -> MapGraph:
    route = ROUTES.get(request.world)
    csv_path: Path | None = None
    if route is not None:
        csv_path = folder / "route.csv"
        csv_path.write_text("x_m,y_m\n" + "".join(f"{x},{y}\n" for x, y in route))
    run = folder / "map-run.mcap"
    record_to_file(RecordRequest(request.world, stops=request.map_stops, seed=request.seed, route=csv_path), run)
    graph, _report = build_graph([run], BuildOptions(params=request.params, robot=request.robot))
    return graph


def eval_home(request: HomeRequest) -> HomeReport:
    """Home from ``request.starts`` seeded random starts and score the final positions.

    Raises:
        InputError: unknown world or start region, or no station in the world.
        MappingError: the map has no station node.
    """
    start_time = time.perf_counter()
    world = load_world(request.world)
    region = START_REGIONS.get(request.world)
    if region is None:
        x0, y0, x1, y1 = world.bounds()
        region = (x0, y0, x1, y1)
    index: RetrievalIndex | None = None
    if request.map_path is not None:
        graph, source = load_map(request.map_path), str(request.map_path)
        try:
            index = load_index(request.map_path)
        except (LocalisationError, MappingError):
            index = None
    else:
        with tempfile.TemporaryDirectory(prefix="imgnav-home-") as tmp:
            graph = _built_map(request, Path(tmp))
        source = f"built: {request.world} route, {request.map_stops} stops, seed {request.seed}"
    if not station_nodes(graph):
        msg = f"the map ({source}) has no station node; build it from a run that sees the station's marker"
        raise MappingError(msg)
    if index is None:
        index = train_index(graph, request.params.localise)
    localiser = Localiser(graph, index, request.params)
    if request.starts < 1:
        msg = f"--starts must be at least 1, got {request.starts}"
        raise InputError(msg)
    starts = sample_starts(world, region, request.starts, np.random.default_rng(request.seed))
    evaluation = evaluate_homing(world, graph, localiser, starts, request.params, request.seed, request.robot)
    return HomeReport(evaluation, source, len(graph.nodes), len(station_nodes(graph)),
                      time.perf_counter() - start_time)  # fmt: skip


__all__ = ["ROUTES", "START_REGIONS", "HomeReport", "HomeRequest", "eval_home"]
