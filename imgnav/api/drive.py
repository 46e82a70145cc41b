"""``imgnav drive``: the same stages as the batch commands, live, against a robot over the serial driver.

The robot is the thin serial driver (``imgnav.adapters.serial_robot``) with a camera source
(anything ``cv2.VideoCapture`` opens); everything it captures and is sent is recorded to MCAP
(``--record``), so ``segment``, ``horizons``, ``graph build`` and ``localise`` can re-process the
run. The driver stops the robot on exit, Ctrl-C and errors; the recording is finalised whatever
ends the run, so what was recorded stays readable.

One function per action: :func:`drive_explore` ([S08] Alg. 1, writes a map),
:func:`drive_goto` ([S08] II-D servoing to a node or an image's node) and :func:`drive_home`
([M07] III-C homing; saves the map with its learned edge weights, atomically). :func:`drive`
dispatches on ``request.action``.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable, Iterator
from contextlib import contextmanager
from dataclasses import dataclass, field
from pathlib import Path

from imgnav import __version__
from imgnav.adapters.camera_source import CameraSource
from imgnav.adapters.map_store import load_index, load_map, save_map
from imgnav.adapters.recording_robot import RecordingRobot
from imgnav.adapters.serial_robot import SerialRobot
from imgnav.api.drive_route import RouteRun, goal_node, goto, home_run, marker_geometry
from imgnav.api.drive_status import DriveStatus, OnStatus, Watched
from imgnav.api.graph import params_json
from imgnav.api.replay import run_metadata
from imgnav.control.explore import ExplorePolicy, ExploreStop, explore
from imgnav.errors import ConfigError, LocalisationError, MappingError
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import station_nodes
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import Robot, RobotModel
from imgnav.session import CameraCalibration

ACTIONS = ("explore", "goto", "home")
DEFAULT_MARKER = "aibo-arena"  # the simulator's station marker (imgnav.sim draws it)


@dataclass(frozen=True, slots=True)
class DriveRequest:
    """One live run.

    Attributes:
        port: the robot's serial device or a pyserial URL (``imgnav sim serve`` prints one).
        camera: what ``cv2.VideoCapture`` opens: a device index, a file or a URL.
        calibration: the camera's intrinsics.
        profile: the robot model (camera height, floor tilt and pans, radius, head limits, station marker).
        action: ``explore``, ``goto`` or ``home``.
        map_path: explore: the map to write; goto and home: the map to drive on (home rewrites it).
        record: the MCAP file to record into.
        max_stops: a bound on the run (explore).
        target: goto: a node id or an image of the place to go to.
        marker: home: the station marker, ``W,H,Z`` metres or a world with a station.
    """

    port: str
    camera: str
    calibration: CameraCalibration
    profile: RobotModel = field(default_factory=RobotModel)
    action: str = "explore"
    map_path: Path | None = None
    record: Path | None = None
    max_stops: int | None = None
    policy: ExplorePolicy = ExplorePolicy.FRONTIER
    params: Params = field(default_factory=Params)
    target: str | None = None
    marker: str = DEFAULT_MARKER


@dataclass(frozen=True, slots=True)
class DriveReport:
    """How a live run ended.

    ``arrived`` is True for explore; for goto and home it says whether the goal (the station
    node) was reached; ``docked`` is home's marker approach. ``reached`` counts waypoints reached.
    """

    action: str
    stops: int
    nodes: int
    travelled_m: float
    collisions: int
    reason: str
    map_path: Path | None
    record: Path | None
    frames: int
    seconds: float
    goal: str = ""
    arrived: bool = True
    docked: bool | None = None
    route: tuple[int, ...] = ()
    reached: int = 0
    removed_edges: tuple[tuple[int, int], ...] = ()


class _Link:
    """The serial robot, its camera and the recorder; :attr:`record` is set once finalised."""

    record: Path | None = None
    robot: Watched
    journal: RecordingRobot | None = None  # the recorder, where there is one: the explorer logs its decisions there


@contextmanager
def _linked(request: DriveRequest, on_status: OnStatus | None) -> Iterator[_Link]:
    """Open the camera and the serial robot (and the recorder); stop, finalise and close however it ends."""
    link = _Link()
    camera = CameraSource(request.camera)
    try:
        with SerialRobot(request.port, camera, request.calibration) as serial_robot:
            meta = run_metadata(params_json(request.params), request.profile)  # a recorded explore run replays
            recorder = RecordingRobot(serial_robot, request.record, meta) if request.record is not None else None
            try:
                robot: Robot = recorder if recorder is not None else serial_robot
                link.robot, link.journal = Watched(robot, on_status), recorder
                yield link
            finally:
                link.record = recorder.close() if recorder is not None else None  # first: keep what was recorded
    finally:
        camera.close()


def drive(request: DriveRequest, on_status: OnStatus | None = None) -> DriveReport:
    """Run one action live; the robot is stopped and the recording finalised however it ends.

    Raises:
        ConfigError: an unknown action, or a goal missing or given where none is taken.
        MappingError: goto/home without a readable map, or home on a map without a station node.
        LocalisationError: goto IMAGE whose image is not on the map.
        DriverError (LinkError, DriverTimeoutError): the link or the camera failed (robot stopped).
    """
    actions: dict[str, Callable[[DriveRequest, OnStatus | None], DriveReport]] = {
        "explore": drive_explore, "goto": drive_goto, "home": drive_home}  # fmt: skip
    run = actions.get(request.action)
    if run is None:
        msg = f"unknown drive action {request.action!r}; choose one of {', '.join(ACTIONS)}"
        raise ConfigError(msg)
    if (request.target is None) == (request.action == "goto"):
        msg = ("drive goto needs a TARGET (a node id or an image)" if request.action == "goto"
               else f"drive {request.action} takes no TARGET (only goto does)")  # fmt: skip
        raise ConfigError(msg)
    return run(request, on_status)


def drive_explore(request: DriveRequest, on_status: OnStatus | None = None) -> DriveReport:
    """[S08] Alg. 1 live; writes the map (with its index when it is big enough for one) to ``map_path``."""
    params = request.params
    if request.max_stops is not None:
        params = dataclasses.replace(params, explore=dataclasses.replace(params.explore, max_stops=request.max_stops))
    t0 = time.monotonic()
    with _linked(request, on_status) as link:
        watched = link.robot

        def stopped(stop: ExploreStop, frontiers_left: int) -> None:
            watched.nodes, watched.frontiers_left = stop.node + 1, frontiers_left
            watched.phase = f"stop {stop.node + 1}"
            watched.report("")

        watched.phase = "stop 1"
        result = explore(watched, params, request.policy, body=request.profile, on_stop=stopped,
                         journal=link.journal)  # fmt: skip
    map_path = None
    if request.map_path is not None:
        graph = result.graph
        graph.params_json = params_json(params)
        graph.sources = [str(request.record) if request.record else f"drive {request.port}"]
        index: RetrievalIndex | None = None
        try:
            index = train_index(graph, params.localise)
        except LocalisationError:
            index = None  # a tiny map: saved without an index; localise says so
        map_path = save_map(graph, request.map_path, tool_version=__version__, index=index)
    return DriveReport(request.action, len(result.stops), len(result.graph.nodes), result.travelled_m,
                       result.collisions, str(result.reason), map_path, link.record, watched.frames,
                       time.monotonic() - t0)  # fmt: skip


def _open_map(request: DriveRequest) -> tuple[Path, MapGraph, RetrievalIndex, Localiser]:
    if request.map_path is None:
        msg = f"drive {request.action} needs --map MAP.h5 (a map from 'drive explore' or 'graph build')"
        raise ConfigError(msg)
    graph = load_map(request.map_path)
    try:
        index = load_index(request.map_path)
    except MappingError:
        index = train_index(graph, request.params.localise)  # a map saved without one
    return request.map_path, graph, index, Localiser(graph, index, request.params)


def drive_goto(request: DriveRequest, on_status: OnStatus | None = None) -> DriveReport:
    """Servo ([S08] II-D) to ``request.target``: a node id, or the node an image localises to."""
    t0 = time.monotonic()
    _path, graph, _index, localiser = _open_map(request)
    goal, goal_text = goal_node(request.target or "", graph, localiser)  # before the robot is touched
    with _linked(request, on_status) as link:
        link.robot.nodes = len(graph.nodes)
        run = goto(link.robot, graph, localiser, goal, goal_text, request.params)
    return _route_report(request, run, graph, None, link, time.monotonic() - t0)


def drive_home(request: DriveRequest, on_status: OnStatus | None = None) -> DriveReport:
    """Home ([M07] III-C) to the map's station nodes and dock; save the map with the updated weights."""
    t0 = time.monotonic()
    path, graph, index, localiser = _open_map(request)
    if not station_nodes(graph):
        msg = f"{path.name} has no station node; build it from a run that sees the station's marker"
        raise MappingError(msg)
    marker = marker_geometry(request.marker)
    with _linked(request, on_status) as link:
        link.robot.nodes = len(graph.nodes)
        run = home_run(link.robot, graph, localiser, marker, request.params, request.profile)
    saved = save_map(run.graph, path, tool_version=__version__, index=index) if run.graph is not None else None
    return _route_report(request, run, graph, saved, link, time.monotonic() - t0)


def _route_report(request: DriveRequest, run: RouteRun, graph: MapGraph, saved: Path | None, link: _Link,
                  seconds: float) -> DriveReport:  # fmt: skip
    w = link.robot
    return DriveReport(request.action, 0, len(graph.nodes), w.travelled_m, w.collisions, run.reason, saved, link.record,
                       w.frames, seconds, run.goal, run.arrived, run.docked, run.route, run.reached,
                       run.removed_edges)  # fmt: skip


__all__ = ["ACTIONS", "DEFAULT_MARKER", "DriveReport", "DriveRequest", "DriveStatus", "drive", "drive_explore",
           "drive_goto", "drive_home"]
