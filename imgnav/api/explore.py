"""Exploration in the simulator (``imgnav explore --sim``, ``imgnav eval explore``): run, score, save the map."""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from imgnav import __version__
from imgnav.adapters.map_store import save_map
from imgnav.adapters.world_files import load_world
from imgnav.api.graph import params_json
from imgnav.control.explore import ExploreEnd, ExplorePolicy, ExploreResult, explore
from imgnav.control.robot import SimRobot
from imgnav.errors import InputError, LocalisationError
from imgnav.evaluation.explore import score_exploration
from imgnav.localise.index import RetrievalIndex, train_index
from imgnav.params import Params

COVERAGE_TARGET = 0.95  # the must-show: explored when 95 % of the free floor was seen


@dataclass(frozen=True, slots=True)
class ExploreRequest:
    """One simulated exploration.

    Attributes:
        world: a built-in world name or a world TOML path.
        policy: ``frontier`` ([S08] Alg. 1) or ``random`` ([M07] III-A).
        seed: sensor, encoder and random-walk seed.
        max_stops: overrides ``params.explore.max_stops`` when given.
        params: all stage parameters.
        output: the map file to write (HDF5, with the retrieval index); None: no file.
    """

    world: str
    policy: ExplorePolicy = ExplorePolicy.FRONTIER
    seed: int = 0
    max_stops: int | None = None
    params: Params = field(default_factory=Params)
    output: Path | None = None


@dataclass(frozen=True, slots=True)
class ExploreReport:
    """What an exploration did and how well (coverage from the simulator's ground truth)."""

    world: str
    policy: str
    seed: int
    reason: ExploreEnd
    stops: int
    nodes: int
    edges: int
    travelled_m: float
    collisions: int
    coverage: float
    metres_to_target: float  # inf when the target coverage was never reached
    target: float
    output: Path | None = None
    index_note: str = ""
    params: Params | None = None  # the resolved parameters, recorded with every result


def _resolved(request: ExploreRequest) -> Params:
    p = request.params
    if request.max_stops is None:
        return p
    if request.max_stops < 1:
        msg = f"--max-stops must be at least 1, got {request.max_stops}"
        raise InputError(msg)
    return dataclasses.replace(p, explore=dataclasses.replace(p.explore, max_stops=request.max_stops))


def explore_sim(request: ExploreRequest) -> ExploreReport:
    """Explore a simulated world in process, score the coverage, and save the map if asked.

    Raises:
        ConfigError: unknown world or policy.
        InputError: a bad limit.
        MappingError: the map file cannot be written.
    """
    params = _resolved(request)
    world = load_world(request.world)
    robot = SimRobot(world, seed=request.seed)
    rng = np.random.default_rng(request.seed)
    result = explore(robot, params, ExplorePolicy(request.policy), camera_height_m=robot.camera_height_m, rng=rng)
    score = score_exploration(result, world, robot.camera_height_m, COVERAGE_TARGET)
    output, note = None, ""
    if request.output is not None:
        output, note = _save(result, params, request, request.output)
    return ExploreReport(request.world, str(result.policy), request.seed, result.reason, len(result.stops),
                         len(result.graph.nodes), len(result.graph.edges), score.travelled_m, score.collisions,
                         score.coverage, score.metres_to_target, score.target, output, note, params)  # fmt: skip


def _save(result: ExploreResult, params: Params, request: ExploreRequest, output: Path) -> tuple[Path, str]:
    graph = result.graph
    graph.params_json = params_json(params)
    graph.sources = [f"sim:{request.world} explore {result.policy} seed {request.seed}"]
    index: RetrievalIndex | None = None
    try:
        index = train_index(graph, params.localise)
        note = f"retrieval index of {len(index)} views"
    except LocalisationError as err:  # a tiny map: saved without an index; localise says so
        note = str(err)
    return save_map(graph, output, tool_version=__version__, index=index), note


def compare_policies(world: str, seed: int = 0, max_stops: int | None = None,
                     params: Params | None = None) -> list[ExploreReport]:  # fmt: skip
    """Both policies in one world with one seed: the ``imgnav eval explore`` table's rows."""
    p = params or Params()
    return [explore_sim(ExploreRequest(world, policy, seed, max_stops, p)) for policy in ExplorePolicy]


__all__ = ["COVERAGE_TARGET", "ExploreReport", "ExploreRequest", "compare_policies", "explore_sim"]
