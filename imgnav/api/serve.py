"""``imgnav sim serve``: the simulated robot behind a pseudo-terminal and an MJPEG camera stream.

A driver (``imgnav.adapters.serial_robot.SerialRobot``, or any program speaking the robot line
protocol of :mod:`imgnav.adapters.robot_protocol`) opens the printed ``/dev/pts/N`` and camera
URL exactly as it would a real robot's serial port and camera. ``$STATUS`` reports the robot's
state (moving, speeds, rejected lines, watchdog stops); every ``$STOP`` executed and a cut camera
stream are reported as they happen (``on_event``), and the report ends with the simulator's
ground truth (final pose, the gap to the charging station) for tests and evaluation.
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from imgnav.adapters.sim_server import LockedServer, MjpegStream, RobotPty, link_path, serve_robot, unlink_path
from imgnav.adapters.world_files import load_world
from imgnav.control.robot_server import RobotServer, ServerParams
from imgnav.errors import ConfigError
from imgnav.evaluation.home import station_gap_m
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot

OnEvent = Callable[[str], None]


@dataclass(frozen=True, slots=True)
class ServeRequest:
    """What to serve: a world, the simulator's seed, the HTTP port (0: any free one).

    Attributes:
        start: the robot's true start pose, world frame (default: the world's ``start``).
        camera_fails_after: cut the camera stream for good after this many frames (a fault test).
    """

    world: str
    seed: int = 0
    http_port: int = 0
    fps: float = 15.0
    port_link: Path | None = None  # also make this symlink to the pty
    server: ServerParams = field(default_factory=ServerParams)
    start: Pose2D | None = None
    camera_fails_after: int | None = None


@dataclass(frozen=True, slots=True)
class ServeAddresses:
    """Where a driver connects."""

    robot: str  # the pty slave, /dev/pts/N
    camera: str  # http://127.0.0.1:PORT/stream.mjpg


@dataclass(frozen=True, slots=True)
class ServeReport:
    """What happened while serving."""

    commands: int
    rejected: int
    watchdog_stops: int
    travelled_m: float
    stops: int = 0  # $STOP commands executed
    final_pose: Pose2D | None = None  # ground truth, world frame
    station_gap_m: float | None = None  # robot centre to the station's front-face centre minus its radius


def serve_sim(request: ServeRequest, stop: threading.Event, on_ready: Callable[[ServeAddresses], None] | None = None,
              on_event: OnEvent | None = None) -> ServeReport:  # fmt: skip
    """Serve the simulated robot until ``stop`` is set; the robot is always stopped on return.

    Args:
        request: world, seed, HTTP port, frame rate, server limits, start pose, camera fault.
        stop: set it (from a signal handler, say) to end serving.
        on_ready: called once with the addresses when both endpoints accept connections.
        on_event: told (one line each) of every ``$STOP`` executed and of the camera stream being cut.

    Raises:
        ConfigError: unknown world, ``port_link`` cannot be made, or ``camera_fails_after`` < 1.
    """
    if request.camera_fails_after is not None and request.camera_fails_after < 1:
        msg = f"--camera-fails-after must be at least 1 frame, got {request.camera_fails_after}"
        raise ConfigError(msg)
    world = load_world(request.world)
    robot = SimRobot(world, start=request.start, seed=request.seed)
    server = LockedServer(RobotServer(robot, request.server), on_event=on_event)

    def lost(frames: int) -> None:
        if on_event is not None:
            on_event(f"camera: stream cut after {frames} frames (--camera-fails-after)")

    pty = RobotPty()
    try:
        stream = MjpegStream(server.jpeg, request.http_port, request.fps, request.camera_fails_after, lost)
        try:
            if request.port_link is not None:
                link_path(request.port_link, pty.path)
            if on_ready is not None:
                on_ready(ServeAddresses(pty.path, stream.url))
            serve_robot(pty, server, stop)
        finally:
            stream.close()
            if request.port_link is not None:
                unlink_path(request.port_link)
    finally:
        server.server.shutdown()
        pty.close()
    s = server.server
    radius_m = robot.params.body.radius_m
    gap = station_gap_m(robot.true_pose, world.station, radius_m) if world.station is not None else None
    return ServeReport(s.executed, s.rejected, s.watchdog_stops, robot.travelled_m, server.stops, robot.true_pose,
                       gap)  # fmt: skip


__all__ = ["OnEvent", "ServeAddresses", "ServeReport", "ServeRequest", "serve_sim"]
