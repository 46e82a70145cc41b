"""The I/O of ``imgnav sim serve``: a pseudo-terminal speaking the robot protocol and an MJPEG stream.

* :class:`RobotPty` opens a pseudo-terminal (``os.openpty``) in raw mode; a driver opens the
  slave path (``/dev/pts/N``) as if it were a serial port. The server keeps its own slave fd
  open, so a driver that exits (or is killed) does not hang up the master.
* :func:`serve_robot` reads lines from the master, decodes them with
  :mod:`imgnav.adapters.robot_protocol`, hands them to a
  :class:`~imgnav.control.robot_server.RobotServer` and writes the replies, ticking the server
  every ``tick_s`` (the VEL integrator and the watchdog) whether or not lines arrive.
* :class:`MjpegStream` serves ``http://127.0.0.1:PORT/stream.mjpg``: ``multipart/x-mixed-replace``
  JPEG frames of the simulated camera at the current head pose, which OpenCV's FFMPEG backend
  opens with ``cv2.VideoCapture(url)``. A frame is re-rendered only when the robot or its head
  moved. ``fail_after`` cuts the stream for good after that many frames (a camera lost mid-run,
  for fault tests): open connections are closed and new ones refused.

All calls into the server go through one lock, since the stream renders from its own threads.
"""

from __future__ import annotations

import contextlib
import os
import select
import threading
import time
import tty
from collections.abc import Callable
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from pathlib import Path

import cv2

from imgnav.adapters.robot_protocol import MAX_LINE_BYTES, ProtocolError, encode_reply, parse_command
from imgnav.adapters.robot_protocol import rejected_from_error as _rejected
from imgnav.control.robot_messages import ErrorCode, Rejected, Reply, StopNow
from imgnav.control.robot_server import RobotServer
from imgnav.errors import ConfigError, LinkError


class RobotPty:
    """A raw-mode pseudo-terminal: the server side holds the master, a driver opens :attr:`path`."""

    def __init__(self) -> None:
        self.master_fd, self._slave_fd = os.openpty()
        tty.setraw(self._slave_fd)
        self.path = os.ttyname(self._slave_fd)
        os.set_blocking(self.master_fd, False)

    def close(self) -> None:
        for fd in (self.master_fd, self._slave_fd):
            with contextlib.suppress(OSError):
                os.close(fd)


class LockedServer:
    """A :class:`RobotServer` behind a lock, with the line I/O the pty loop needs."""

    def __init__(self, server: RobotServer, clock: Callable[[], float] = time.monotonic,
                 on_event: Callable[[str], None] | None = None) -> None:  # fmt: skip
        self.server = server
        self.clock = clock
        self.on_event = on_event  # told of every $STOP executed (a log line for the operator)
        self.lock = threading.Lock()
        self.stops = 0  # $STOP commands executed
        self._jpeg: tuple[int, bytes] | None = None

    def answer(self, line: bytes) -> Reply:
        """Decode one line and execute it, or count it as rejected; the reply to send back."""
        with self.lock:
            now_s = self.clock()
            try:
                command = parse_command(line)
            except ProtocolError as err:
                return self.server.reject(_rejected(err), now_s)
            reply = self.server.handle(command, now_s)
            if isinstance(command, StopNow):
                self.stops += 1
                if self.on_event is not None:
                    self.on_event(f"stop: $STOP (seq {command.seq}) received, motors off")
            return reply

    def reject(self, rejected: Rejected) -> Reply:
        with self.lock:
            return self.server.reject(rejected, self.clock())

    def tick(self) -> None:
        with self.lock:
            self.server.tick(self.clock())

    def jpeg(self, quality: int = 85) -> bytes:
        """The current camera view as JPEG, re-rendered only when the robot or head moved."""
        with self.lock:
            if self._jpeg is None or self._jpeg[0] != self.server.generation:
                image = self.server.capture().image
                ok, data = cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, quality])
                if not ok:
                    msg = "the simulated camera frame could not be JPEG-encoded"
                    raise LinkError(msg)
                self._jpeg = (self.server.generation, data.tobytes())
            return self._jpeg[1]


def serve_robot(pty: RobotPty, server: LockedServer, stop: threading.Event, tick_s: float = 0.02) -> None:
    """Answer protocol lines on the pty master until ``stop`` is set; the robot is stopped on return."""
    buffer = bytearray()
    try:
        while not stop.is_set():
            ready, _, _ = select.select([pty.master_fd], [], [], tick_s)
            if ready:
                buffer = _answer_lines(pty, server, buffer + _read(pty.master_fd))
            server.tick()
    finally:
        with server.lock:
            server.server.shutdown()


def _read(fd: int) -> bytes:
    try:
        return os.read(fd, 4096)
    except (BlockingIOError, InterruptedError):
        return b""
    except OSError:  # EIO: no slave open (cannot happen while we hold one); wait for the next tick
        time.sleep(0.02)
        return b""


def _answer_lines(pty: RobotPty, server: LockedServer, buffer: bytearray) -> bytearray:
    *lines, rest = buffer.split(b"\n")
    for line in lines:
        _write(pty.master_fd, encode_reply(server.answer(bytes(line))))
    if len(rest) > MAX_LINE_BYTES:  # a line that never ends: drop it as garbage
        _write(pty.master_fd, encode_reply(server.reject(Rejected(ErrorCode.GARBAGE, "line too long"))))
        return bytearray()
    return bytearray(rest)


def _write(fd: int, data: bytes) -> None:
    with contextlib.suppress(BlockingIOError, InterruptedError, OSError):
        os.write(fd, data)  # a reply nobody reads is dropped rather than blocking the robot


class MjpegStream:
    """An MJPEG-over-HTTP server on 127.0.0.1 in a thread; :attr:`url` is what ``cv2.VideoCapture`` opens."""

    def __init__(self, jpeg: Callable[[], bytes], port: int = 0, fps: float = 15.0, fail_after: int | None = None,
                 on_lost: Callable[[int], None] | None = None) -> None:  # fmt: skip
        """Serve ``jpeg()`` frames at ``fps``; after ``fail_after`` frames (all clients together) cut the stream.

        ``on_lost`` is called once, with the number of frames sent, when the stream is cut.
        """
        self._stop = threading.Event()
        budget = _FrameBudget(fail_after, on_lost)
        handler = _handler_for(jpeg, 1.0 / fps, self._stop, budget)
        self._http = ThreadingHTTPServer(("127.0.0.1", port), handler)
        self.url = f"http://127.0.0.1:{self._http.server_address[1]}/stream.mjpg"
        self._thread = threading.Thread(target=self._http.serve_forever, kwargs={"poll_interval": 0.05},
                                        name="mjpeg-server", daemon=True)  # fmt: skip
        self._thread.start()

    def close(self) -> None:
        """Stop streaming, stop the server and wait for its thread."""
        self._stop.set()
        self._http.shutdown()
        self._http.server_close()
        self._thread.join()


class _FrameBudget:
    """Counts the frames sent; once ``limit`` are out, the stream is cut (``on_lost`` told once)."""

    def __init__(self, limit: int | None, on_lost: Callable[[int], None] | None) -> None:
        self.limit, self.on_lost = limit, on_lost
        self.sent = 0
        self.cut = False
        self._lock = threading.Lock()

    def take(self) -> bool:
        """Whether one more frame may be sent (counting it)."""
        with self._lock:
            if self.limit is not None and self.sent >= self.limit:
                if not self.cut:
                    self.cut = True
                    if self.on_lost is not None:
                        self.on_lost(self.sent)
                return False
            self.sent += 1
            return True


def _handler_for(jpeg: Callable[[], bytes], period_s: float, stop: threading.Event, budget: _FrameBudget
                 ) -> type[BaseHTTPRequestHandler]:  # fmt: skip
    class _Handler(BaseHTTPRequestHandler):
        timeout = 5.0  # a client that stops reading cannot hold the server's shutdown forever

        def do_GET(self) -> None:
            if self.path.split("?")[0] != "/stream.mjpg":
                self.send_error(404, "the camera stream is /stream.mjpg")
                return
            if budget.cut:
                self.send_error(503, "the camera stream was cut (--camera-fails-after)")
                return
            self.send_response(200)
            self.send_header("Content-Type", "multipart/x-mixed-replace; boundary=frame")
            self.send_header("Cache-Control", "no-cache")
            self.end_headers()
            with contextlib.suppress(OSError):  # the client went away (broken pipe, reset, timeout)
                while not stop.is_set() and budget.take():
                    data = jpeg()
                    head = f"--frame\r\nContent-Type: image/jpeg\r\nContent-Length: {len(data)}\r\n\r\n"
                    self.wfile.write(head.encode("ascii") + data + b"\r\n")
                    self.wfile.flush()
                    stop.wait(period_s)

        def log_message(self, format: str, *args: object) -> None:
            """Quiet: the CLI's stdout carries only the two addresses."""

    return _Handler


def link_path(link: Path, target: str) -> None:
    """Make ``link`` a symlink to ``target`` (the pty path), replacing an older symlink.

    Raises:
        ConfigError: ``link`` exists and is not a symlink, or cannot be created.
    """
    if link.exists() and not link.is_symlink():
        msg = f"--port-link {link}: exists and is not a symlink; pass a new path"
        raise ConfigError(msg)
    try:
        link.unlink(missing_ok=True)
        link.symlink_to(target)
    except OSError as err:
        msg = f"--port-link {link}: cannot be created ({err.strerror}); check that its folder exists"
        raise ConfigError(msg) from err


def unlink_path(link: Path) -> None:
    """Remove the symlink made by :func:`link_path` (if it is still one)."""
    if link.is_symlink():
        with contextlib.suppress(OSError):
            link.unlink()


__all__ = ["LockedServer", "MjpegStream", "RobotPty", "serve_robot", "link_path", "unlink_path"]
