"""Exploration in the simulator (``imgnav explore --sim``, ``imgnav eval explore``): run, record, score, save the map.

This module holds the simulated runs: ``explore_sim`` runs one exploration in process (recording it
to MCAP with ``record``), scores its coverage and saves the map; ``compare_policies`` runs both
policies (``eval explore --sim``); with them the request and report of a run and the check of a
picture path. It re-exports the scoring of recorded runs from :mod:`imgnav.api.explore_eval`
(``eval_explore_files`` scores recorded runs, or the runs a map names as its sources, against a
world: ``eval explore RUN|MAP``), so callers import everything from here.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from imgnav import __version__
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import save_map
from imgnav.adapters.recording_robot import RecordingRobot
from imgnav.adapters.world_files import load_world
from imgnav.api.explore_eval import (
    COVERAGE_TARGET,
    MAP_SUFFIXES,
    ExploreEvaluation,
    MapSummary,
    RunReport,
    _picture_in,
    eval_explore_files,
    eval_explore_run,
)
from imgnav.api.graph import params_json
from imgnav.api.replay import run_metadata
from imgnav.control.explore import ExploreEnd, ExplorePolicy, ExploreResult, explore
from imgnav.errors import InputError, LocalisationError
from imgnav.evaluation.explore import coverage_floor, score_exploration
from imgnav.evaluation.explore_picture import draw_coverage
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.params import Params
from imgnav.robot import Robot, RobotModel
from imgnav.sim.sim_robot import SimRobot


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
        record: the MCAP file to record every frame (with ground truth) and command to; None: none.
        picture: the PNG to draw the coverage in (seen / missed floor, the path); None: none.
        robot: the robot model the simulated robot is built from.
    """

    world: str
    policy: ExplorePolicy = ExplorePolicy.FRONTIER
    seed: int = 0
    max_stops: int | None = None
    params: Params = field(default_factory=Params)
    output: Path | None = None
    record: Path | None = None
    picture: Path | None = None
    robot: RobotModel = field(default_factory=RobotModel)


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
    coverage: float  # share of all the free floor seen (the primary figure)
    coverage_reachable: float  # share of the floor the robot's body can reach that was seen
    metres_to_target: float  # inf when the target coverage was never reached
    target: float
    output: Path | None = None
    index_note: str = ""
    params: Params | None = None  # the resolved parameters, recorded with every result
    record: Path | None = None  # the MCAP recording of the run
    frames_recorded: int = 0
    picture: Path | None = None  # the coverage picture


PICTURE_SUFFIXES = (".png", ".jpg", ".jpeg")


def check_picture_path(path: Path | None) -> None:
    """Refuse a picture path that cannot be written as an image before a long run, not after it.

    Raises:
        InputError: not a .png / .jpg path.
    """
    if path is not None and path.suffix.lower() not in PICTURE_SUFFIXES:
        msg = f"--picture {path}: give a .png or .jpg file to draw the coverage in"
        raise InputError(msg)


def _resolved(request: ExploreRequest) -> Params:
    check_picture_path(request.picture)
    p = request.params
    if request.max_stops is None:
        return p
    if request.max_stops < 1:
        msg = f"--max-stops must be at least 1, got {request.max_stops}"
        raise InputError(msg)
    return dataclasses.replace(p, explore=dataclasses.replace(p.explore, max_stops=request.max_stops))


def explore_sim(request: ExploreRequest) -> ExploreReport:
    """Explore a simulated world in process, score the coverage, and save the map (and recording) if asked.

    With ``record``, every frame (ground truth included) and command goes to that MCAP file,
    finalised however the run ends, and the map's ``sources`` name it.

    Raises:
        ConfigError: unknown world or policy.
        InputError: a bad limit.
        SessionError: the recording cannot be written.
        MappingError: the map file cannot be written.
    """
    params = _resolved(request)
    world = load_world(request.world)
    sim = SimRobot(world, seed=request.seed, model=request.robot)
    rng = np.random.default_rng(request.seed)
    recorder = None
    if request.record is not None:
        meta = _record_metadata(request)
        meta |= run_metadata(params_json(params), request.robot)  # its stops replay offline, eval reads its height
        recorder = RecordingRobot(sim, request.record, meta)
    robot: Robot = recorder if recorder is not None else sim
    try:
        result = explore(robot, params, ExplorePolicy(request.policy), body=request.robot, rng=rng, journal=recorder)
    finally:
        record = recorder.close() if recorder is not None else None
    floor = coverage_floor(world, request.robot.radius_m)
    score = score_exploration(result, world, request.robot.camera_height_m, COVERAGE_TARGET, floor=floor)
    score = dataclasses.replace(score, collisions=sim.collisions, bumps=tuple(sim.bumps))  # every motion it stopped
    output, note = None, ""
    if request.output is not None:
        output, note = _save(result, params, request, request.output)
    picture = write_image(request.picture, draw_coverage(world, floor, score)) if request.picture else None
    return ExploreReport(request.world, str(result.policy), request.seed, result.reason, len(result.stops),
                         len(result.graph.nodes), len(result.graph.edges), score.travelled_m, score.collisions,
                         score.coverage, score.coverage_reachable, score.metres_to_target, score.target, output,
                         note, params, record, recorder.frames if recorder is not None else 0, picture)  # fmt: skip


def _record_metadata(request: ExploreRequest) -> dict[str, str]:
    """What ``eval explore RUN`` needs to know about a recorded run (MCAP metadata ``imgnav``), besides the
    robot model (camera height included) and params that :func:`imgnav.api.replay.run_metadata` adds."""
    return {"world": request.world, "policy": str(request.policy), "seed": str(request.seed),
            "source": "imgnav explore --sim"}  # fmt: skip


def _save(result: ExploreResult, params: Params, request: ExploreRequest, output: Path) -> tuple[Path, str]:
    graph = result.graph
    graph.params_json = params_json(params)
    if request.record is not None:  # eval explore MAP finds the run (and its ground truth) through it
        graph.sources = [str(request.record)]
    else:
        graph.sources = [f"sim:{request.world} explore {result.policy} seed {request.seed}"]
    index: RetrievalIndex | None = None
    try:
        index = train_index(graph, params.localise)
        note = f"retrieval index of {len(index)} views"
    except LocalisationError as err:  # a tiny map: saved without an index; localise says so
        note = str(err)
    return save_map(graph, output, tool_version=__version__, index=index), note


def compare_policies(world: str, seed: int = 0, max_stops: int | None = None, params: Params | None = None,
                     pictures: Path | None = None) -> list[ExploreReport]:  # fmt: skip
    """Both policies in one world with one seed: the ``imgnav eval explore`` table's rows.

    With ``pictures`` (a folder), each run's coverage is drawn to ``WORLD-POLICY-seedS.png`` in it.
    """
    p = params or Params()
    return [explore_sim(ExploreRequest(world, policy, seed, max_stops, p, picture=_picture_in(
        pictures, f"{Path(world).stem}-{policy}-seed{seed}"))) for policy in ExplorePolicy]


__all__ = ["COVERAGE_TARGET", "MAP_SUFFIXES", "ExploreEvaluation", "ExploreReport", "ExploreRequest",
           "InputFailure", "MapSummary", "RunReport", "check_picture_path", "compare_policies", "eval_explore_files",
           "eval_explore_run", "explore_sim"]  # fmt: skip
