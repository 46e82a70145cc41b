"""Exploration in the simulator (``imgnav explore --sim``, ``imgnav eval explore``): run, record, score, save the map.

``explore_sim`` runs one exploration in process (recording it to MCAP with ``record``);
``compare_policies`` runs both policies (``eval explore --sim``); ``eval_explore_files`` scores
recorded runs, or the runs a map names as its sources, against a world (``eval explore RUN|MAP``).
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from imgnav import __version__
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import map_info, save_map
from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import RecordingRobot, command_bumped, read_commands
from imgnav.adapters.world_files import load_world
from imgnav.api.graph import params_json
from imgnav.api.replay import recorded_run, run_metadata
from imgnav.control.explore import ExploreEnd, ExplorePolicy, ExploreResult, explore
from imgnav.errors import ExitCode, ImgnavError, InputError, LocalisationError
from imgnav.evaluation.explore import CoverageFloor, ExploreScore, coverage_floor, score_exploration, score_recording
from imgnav.evaluation.explore_picture import draw_coverage
from imgnav.localise.index import RetrievalIndex, train_index
from imgnav.params import Params
from imgnav.robot import Robot, RobotModel
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import World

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
        meta = _record_metadata(request, request.robot.camera_height_m)
        meta |= run_metadata(params_json(params), request.robot)  # its stops replay offline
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


def _record_metadata(request: ExploreRequest, camera_height_m: float) -> dict[str, str]:
    """What ``eval explore RUN`` needs to know about a recorded run (MCAP metadata ``imgnav``)."""
    return {"world": request.world, "policy": str(request.policy), "seed": str(request.seed),
            "camera_height_m": repr(camera_height_m), "source": "imgnav explore --sim"}  # fmt: skip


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


def _picture_in(folder: Path | None, name: str) -> Path | None:
    return folder / f"{name}.png" if folder is not None else None


@dataclass(frozen=True, slots=True)
class RunReport:
    """One recorded exploration scored against a world's ground truth (``imgnav eval explore RUN|MAP``)."""

    source: Path  # the recording
    world: str  # the world it is scored against (--world)
    recorded_world: str  # the world the recording says it ran in; "" when it does not say
    policy: str  # from the recording's metadata; "" when it does not say
    frames: int
    floor_views: int  # the tilted frames scored
    stops: int  # the explorer's stops (its stop log), else panoramas grouped as graph build groups them
    nodes: int  # the map's nodes when scored through a map, else those of the map the stop log replays to
    edges: int | None  # ...and its edges; None for a bare recording without a stop log
    travelled_m: float  # the true pose steps between consecutive frames, added up
    collisions: int  # commands whose motion bumped
    coverage: float  # share of all the free floor seen (the primary figure)
    coverage_reachable: float  # share of the floor the robot's body can reach that was seen
    metres_to_target: float  # inf when the target coverage was never reached
    target: float
    map_file: Path | None = None  # the map that named the recording as its source
    picture: Path | None = None  # the coverage picture


@dataclass(frozen=True, slots=True)
class MapSummary:
    """A map given to ``eval explore``: its size and the recordings it was scored through."""

    path: Path
    nodes: int
    edges: int
    sources: tuple[str, ...]
    runs: tuple[Path, ...]  # the sources that are MCAP files on disk


@dataclass(frozen=True, slots=True)
class ExploreEvaluation:
    """``eval explore RUN|MAP...``: the scored runs, the maps, the inputs that failed."""

    runs: tuple[RunReport, ...]
    maps: tuple[MapSummary, ...]
    failures: tuple[InputFailure, ...]
    params: Params | None = None

    @property
    def exit_code(self) -> ExitCode:
        """0 every input scored; 3 some failed but some run was scored; 1 none was."""
        if not self.failures:
            return ExitCode.OK
        return ExitCode.PARTIAL if self.runs else ExitCode.BAD_INPUT


MAP_SUFFIXES = (".h5", ".hdf5")


def eval_explore_files(inputs: list[Path], world: str, params: Params | None = None,
                       pictures: Path | None = None) -> ExploreEvaluation:  # fmt: skip
    """Score recorded explorations (``RUN.mcap``) or maps (``MAP.h5``, through the recordings they name).

    One input: its error is raised. Several: each failure is collected (one line) and the rest scored.
    With ``pictures`` (a folder), each run's coverage is drawn to ``RUN.png`` in it.

    Raises:
        ConfigError: unknown world.
        InputError: (one input) a recording without ground truth or floor views, a map that names no
            recording on disk; SessionError / DamagedSessionError / MappingError: a file cannot be read.
    """
    p = params or Params()
    the_world = load_world(world)
    floor = coverage_floor(the_world, RobotModel().radius_m)
    runs: list[RunReport] = []
    maps: list[MapSummary] = []
    failures: list[InputFailure] = []
    for path in inputs:
        try:
            if path.suffix.lower() in MAP_SUFFIXES:
                summary, scored = _eval_map(path, world, floor, p)
                maps.append(summary)
            else:
                scored = [eval_explore_run(path, world, floor, p)]
            runs += [_drawn(r, the_world, floor, pictures) for r in scored]
        except ImgnavError as err:
            if len(inputs) == 1:
                raise
            failures.append(InputFailure(str(path), str(err)))
    return ExploreEvaluation(tuple(runs), tuple(maps), tuple(failures), p)


def _drawn(scored: tuple[RunReport, ExploreScore], world: World, floor: CoverageFloor,
           pictures: Path | None) -> RunReport:  # fmt: skip
    report, score = scored
    picture = _picture_in(pictures, report.source.stem)
    if picture is None:
        return report
    return dataclasses.replace(report, picture=write_image(picture, draw_coverage(world, floor, score)))


def eval_explore_run(run: Path, world: str, floor: CoverageFloor, params: Params,
                     map_file: MapSummary | None = None) -> tuple[RunReport, ExploreScore]:  # fmt: skip
    """Score one recording (frames with ground truth, commands) on ``floor``; see :func:`score_recording`.

    Raises:
        InputError: no ground truth, or no floor views. SessionError: the file cannot be read.
    """
    session = open_session(run)
    if not session.info().has_ground_truth:
        msg = (f"{run}: no ground truth (/ground_truth/pose): eval explore scores simulator runs; "
               "record one with 'imgnav explore --sim WORLD --record RUN.mcap'")  # fmt: skip
        raise InputError(msg)
    meta = session.metadata.get("imgnav", {})
    collisions = sum(command_bumped(text) for text in read_commands(run))
    try:
        scored = score_recording(session.frames(), floor, _camera_height_m(meta, run), collisions, params.graph,
                                 COVERAGE_TARGET)  # fmt: skip
    except InputError as err:
        raise type(err)(f"{run}: {err}") from err
    s = scored.score
    stops, nodes, edges = scored.stops, scored.stops, None
    if (replayed := recorded_run(run)) is not None:  # an exploration's stop log: the stops and map its robot made
        graph = replayed.graph()
        stops, nodes, edges = len(replayed.stops), len(graph.nodes), len(graph.edges)
    if map_file is not None:
        nodes, edges = map_file.nodes, map_file.edges
    report = RunReport(run, world, meta.get("world", ""), meta.get("policy", ""), scored.frames, scored.floor_views,
                       stops, nodes, edges, s.travelled_m, s.collisions, s.coverage, s.coverage_reachable,
                       s.metres_to_target, s.target, map_file.path if map_file is not None else None)  # fmt: skip
    return report, s


def _camera_height_m(meta: dict[str, str], run: Path) -> float:
    """The recorded camera height (``explore --record`` writes it), else the robot profile's default."""
    text = meta.get("camera_height_m")
    if text is None:
        return RobotModel().camera_height_m
    try:
        return float(text)
    except ValueError as err:
        msg = f"{run}: metadata camera_height_m is {text!r}, not a number of metres"
        raise InputError(msg) from err


def _eval_map(path: Path, world: str, floor: CoverageFloor,
              params: Params) -> tuple[MapSummary, list[tuple[RunReport, ExploreScore]]]:  # fmt: skip
    """A map's size, and each MCAP source it names that exists (as given, or beside the map) scored."""
    info = map_info(path)
    found = [r for r in (_on_disk(s, path) for s in info.sources) if r is not None]
    summary = MapSummary(path, info.node_count, info.edge_count, tuple(info.sources), tuple(found))
    if not found:
        named = ", ".join(repr(s) for s in info.sources) or "none"
        msg = (f"{path}: names no recording on disk (sources: {named}); pass the run recorded with --record "
               "('imgnav explore --sim WORLD --record RUN.mcap -o MAP.h5', then 'eval explore RUN.mcap')")  # fmt: skip
        raise InputError(msg)
    return summary, [eval_explore_run(run, world, floor, params, summary) for run in found]


def _on_disk(source: str, map_path: Path) -> Path | None:
    for candidate in (Path(source), map_path.parent / source):
        if candidate.suffix.lower() == ".mcap" and candidate.is_file():
            return candidate
    return None


__all__ = ["COVERAGE_TARGET", "MAP_SUFFIXES", "ExploreEvaluation", "ExploreReport", "ExploreRequest",
           "InputFailure", "MapSummary", "RunReport", "check_picture_path", "compare_policies", "eval_explore_files",
           "eval_explore_run", "explore_sim"]  # fmt: skip
