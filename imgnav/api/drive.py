"""``imgnav drive``: the same stages as the batch commands, live, against a robot over the serial driver.

The robot is the thin serial driver (``imgnav.adapters.serial_robot``) with a camera source
(anything ``cv2.VideoCapture`` opens); everything it captures and is sent is recorded to MCAP
(``--record``), so ``segment``, ``horizons``, ``graph build`` and ``localise`` can re-process the
run. The driver stops the robot on exit, Ctrl-C and errors; the recording is finalised whatever
ends the run, so what was recorded stays readable.
"""

from __future__ import annotations

import dataclasses
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from imgnav import __version__
from imgnav.adapters.camera_source import CameraSource
from imgnav.adapters.map_store import save_map
from imgnav.adapters.recording_robot import RecordingRobot
from imgnav.adapters.serial_robot import SerialRobot
from imgnav.api.graph import params_json
from imgnav.control.explore import ExplorePolicy, explore
from imgnav.control.robot import Motion, Robot
from imgnav.errors import ConfigError, LocalisationError
from imgnav.localise.index import RetrievalIndex, train_index
from imgnav.params import Params
from imgnav.session import CameraCalibration, Frame, Pose2D, RobotProfile


@dataclass(frozen=True, slots=True)
class DriveStatus:
    """What the live panel shows."""

    action: str
    odom: Pose2D
    frames: int
    motions: int
    elapsed_s: float


OnStatus = Callable[[DriveStatus], None]


class _Watched:
    """Reports every capture and motion to the status callback."""

    def __init__(self, robot: Robot, on_status: OnStatus | None) -> None:
        self.robot, self.on_status = robot, on_status
        self.frames = self.motions = 0
        self.t0 = time.monotonic()
        self.action = "starting"

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def _report(self, action: str, odom: Pose2D) -> None:
        self.action = action
        if self.on_status is not None:
            self.on_status(DriveStatus(action, odom, self.frames, self.motions, time.monotonic() - self.t0))

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        frame = self.robot.capture(pan_rad, tilt_rad)
        self.frames += 1
        self._report(f"capture pan {pan_rad:+.2f} tilt {tilt_rad:+.2f}", frame.odom or self.robot.odometry())
        return frame

    def move(self, distance_m: float) -> Motion:
        self.motions += 1
        motion = self.robot.move(distance_m)
        self._report(f"move {distance_m:+.2f} m" + (" (bumped)" if motion.bumped else ""), motion.odom)
        return motion

    def turn(self, angle_rad: float) -> Motion:
        self.motions += 1
        motion = self.robot.turn(angle_rad)
        self._report(f"turn {angle_rad:+.2f} rad", motion.odom)
        return motion

    def odometry(self) -> Pose2D:
        return self.robot.odometry()

    def stop(self) -> None:
        self.robot.stop()


@dataclass(frozen=True, slots=True)
class DriveRequest:
    """One live run.

    Attributes:
        port: the robot's serial device or a pyserial URL (``imgnav sim serve`` prints one).
        camera: what ``cv2.VideoCapture`` opens: a device index, a file or a URL.
        calibration: the camera's intrinsics.
        profile: the robot's geometry (camera height).
        action: ``explore`` (``goto`` and ``home`` follow the servoing and homing loops).
        map_path: the map to write (explore).
        record: the MCAP file to record into.
        max_stops: a bound on the run (explore).
    """

    port: str
    camera: str
    calibration: CameraCalibration
    profile: RobotProfile = field(default_factory=RobotProfile)
    action: str = "explore"
    map_path: Path | None = None
    record: Path | None = None
    max_stops: int | None = None
    policy: ExplorePolicy = ExplorePolicy.FRONTIER
    params: Params = field(default_factory=Params)


@dataclass(frozen=True, slots=True)
class DriveReport:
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


def drive(request: DriveRequest, on_status: OnStatus | None = None) -> DriveReport:
    """Run one action live; the robot is stopped and the recording finalised however it ends.

    Raises:
        ConfigError: an unknown action.
        DriverError (LinkError, DriverTimeoutError): the link or the camera failed (robot stopped).
    """
    if request.action != "explore":
        msg = f"drive {request.action!r} is not available yet; use 'explore' (goto and home run in the simulator)"
        raise ConfigError(msg)
    params = request.params
    if request.max_stops is not None:
        params = _with_max_stops(params, request.max_stops)
    t0 = time.monotonic()
    camera = CameraSource(request.camera)
    try:
        with SerialRobot(request.port, camera, request.calibration) as serial_robot:
            recorder = RecordingRobot(serial_robot, request.record) if request.record is not None else None
            try:
                robot: Robot = recorder if recorder is not None else serial_robot
                watched = _Watched(robot, on_status)
                result = explore(watched, params, request.policy, camera_height_m=request.profile.camera_height_m)
            finally:
                record = recorder.close() if recorder is not None else None  # first: keep what was recorded
    finally:
        camera.close()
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
                       result.collisions, str(result.reason), map_path, record, watched.frames,
                       time.monotonic() - t0)  # fmt: skip


def _with_max_stops(params: Params, max_stops: int) -> Params:
    return dataclasses.replace(params, explore=dataclasses.replace(params.explore, max_stops=max_stops))


__all__ = ["DriveReport", "DriveRequest", "DriveStatus", "drive"]
