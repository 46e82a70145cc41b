"""``imgnav sim serve``: the simulated robot behind a pseudo-terminal and an MJPEG camera stream.

A driver (``imgnav.adapters.serial_robot.SerialRobot``, or any program speaking the robot line
protocol of :mod:`imgnav.adapters.robot_protocol`) opens the printed ``/dev/pts/N`` and camera
URL exactly as it would a real robot's serial port and camera. ``$STATUS`` reports the robot's
state (moving, speeds, rejected lines, watchdog stops).
"""

from __future__ import annotations

import threading
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from imgnav.adapters.sim_server import LockedServer, MjpegStream, RobotPty, link_path, serve_robot, unlink_path
from imgnav.adapters.world_files import load_world
from imgnav.control.robot import SimRobot
from imgnav.control.robot_server import RobotServer, ServerParams


@dataclass(frozen=True, slots=True)
class ServeRequest:
    """What to serve: a world, the simulator's seed, the HTTP port (0: any free one)."""

    world: str
    seed: int = 0
    http_port: int = 0
    fps: float = 15.0
    port_link: Path | None = None  # also make this symlink to the pty
    server: ServerParams = field(default_factory=ServerParams)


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


def serve_sim(request: ServeRequest, stop: threading.Event,
              on_ready: Callable[[ServeAddresses], None] | None = None) -> ServeReport:  # fmt: skip
    """Serve the simulated robot until ``stop`` is set; the robot is always stopped on return.

    Args:
        request: world, seed, HTTP port, frame rate, server limits.
        stop: set it (from a signal handler, say) to end serving.
        on_ready: called once with the addresses when both endpoints accept connections.

    Raises:
        ConfigError: unknown world, or ``port_link`` cannot be made.
    """
    robot = SimRobot(load_world(request.world), seed=request.seed)
    server = LockedServer(RobotServer(robot, request.server))
    pty = RobotPty()
    try:
        stream = MjpegStream(server.jpeg, request.http_port, request.fps)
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
    return ServeReport(s.executed, s.rejected, s.watchdog_stops, robot.travelled_m)


__all__ = ["ServeAddresses", "ServeReport", "ServeRequest", "serve_sim"]
