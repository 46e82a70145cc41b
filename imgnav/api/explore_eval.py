"""``imgnav eval explore RUN|MAP``: recorded explorations scored against a world's ground truth.

This module holds the scoring of explorations already run: :func:`eval_explore_run` scores one MCAP
recording (its frames with ground truth and its commands) on a world's floor, :func:`eval_explore_files`
scores recordings, or the recordings a map names as its sources, collecting each input's failure, and
the reports they give (:class:`RunReport`, :class:`MapSummary`, :class:`ExploreEvaluation`); with them
the coverage target every exploration is scored to (:data:`COVERAGE_TARGET`), which the simulated runs
of :mod:`imgnav.api.explore` share.
"""

from __future__ import annotations

import dataclasses
import json
import math
from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import map_info
from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import command_bumped, read_commands, read_journal
from imgnav.adapters.world_files import load_world
from imgnav.api.replay import ROBOT_KEY, recorded_run
from imgnav.errors import ExitCode, ImgnavError, InputError
from imgnav.evaluation.explore import CoverageFloor, ExploreScore, coverage_floor, score_recording
from imgnav.evaluation.explore_picture import draw_coverage
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.sim.world import World

COVERAGE_TARGET = 0.95  # the must-show: explored when 95 % of the free floor was seen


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
    height_m = _camera_height_m(meta, run)
    collisions = sum(command_bumped(text) for text in read_commands(run))
    try:
        scored = score_recording(session.frames(), floor, height_m, collisions, params.graph, COVERAGE_TARGET)
    except InputError as err:
        raise type(err)(f"{run}: {err}") from err
    s = scored.score
    records, anchors = read_journal(run)  # an exploration's stop log: the stops its robot made
    stops = len(records) if records else scored.stops
    nodes, edges = stops, None
    if map_file is not None:
        nodes, edges = map_file.nodes, map_file.edges
    elif records and (replayed := recorded_run(run, (records, anchors))) is not None:  # ...and the map they make
        graph = replayed.graph()
        nodes, edges = len(graph.nodes), len(graph.edges)
    report = RunReport(run, world, meta.get("world", ""), meta.get("policy", ""), scored.frames, scored.floor_views,
                       stops, nodes, edges, s.travelled_m, s.collisions, s.coverage, s.coverage_reachable,
                       s.metres_to_target, s.target, map_file.path if map_file is not None else None)  # fmt: skip
    return report, s


def _camera_height_m(meta: dict[str, str], run: Path) -> float:
    """The camera height of the robot model the run was recorded with (metadata ``robot_json``), else the
    robot profile's default.

    Raises:
        InputError: the robot model's JSON or the height is not readable (one line, naming ``run``).
    """
    if ROBOT_KEY in meta:
        try:
            robot = json.loads(meta[ROBOT_KEY])
        except ValueError as err:
            msg = f"{run}: metadata {ROBOT_KEY} is not JSON ({err}); record it again"
            raise InputError(msg) from err
        if not isinstance(robot, dict):
            msg = f"{run}: metadata {ROBOT_KEY} is {type(robot).__name__}, not the robot model's table; record it again"
            raise InputError(msg)
        if "camera_height_m" in robot:
            return _height(robot["camera_height_m"], f"{run}: metadata {ROBOT_KEY} camera_height_m")
    # Recordings made before the robot model's JSON was the one place of the height kept it under its own
    # key ("camera_height_m", a repr'd float); they still score with the height they were recorded with.
    text = meta.get("camera_height_m")
    if text is not None:
        return _height(text, f"{run}: metadata camera_height_m")
    return RobotModel().camera_height_m


def _height(value: object, what: str) -> float:
    """``value`` (a JSON number, or the old key's text) as a camera height in metres."""
    try:
        height = float(value) if isinstance(value, str | int | float) and not isinstance(value, bool) else math.nan
    except ValueError:  # text that is no number
        height = math.nan
    if not (math.isfinite(height) and height > 0.0):
        msg = f"{what} is {value!r}, not a positive number of metres"
        raise InputError(msg)
    return height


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


__all__ = ["COVERAGE_TARGET", "MAP_SUFFIXES", "ExploreEvaluation", "MapSummary", "RunReport", "eval_explore_files",
           "eval_explore_run"]  # fmt: skip
