"""The serial driver: :class:`~imgnav.robot.Robot` over the robot line protocol and a camera.

The only module that imports pyserial. The port is opened with ``serial.serial_for_url``, so a
device path (``/dev/ttyUSB0``, the ``/dev/pts/N`` that ``imgnav sim serve`` prints) and a
pyserial URL (``socket://host:port``, ``rfc2217://...``) both work. The wire format is
:mod:`imgnav.adapters.robot_protocol`; frames come from a
:class:`~imgnav.adapters.camera_source.FrameStream`.

The driver is thin on purpose: another robot base that speaks a different protocol is one new
module next to this one implementing the same :class:`~imgnav.robot.Robot` methods.

Safety: a background thread sends ``$HB`` every ``watchdog_s / 3``; a request whose reply does
not come within its timeout is sent once more with the same sequence number (the robot answers
a repeat without executing it twice), then :class:`DriverTimeoutError`. ``$STOP`` is sent on
:meth:`SerialRobot.close` (also via the context manager and ``atexit``) and whenever a call
fails, KeyboardInterrupt included. A lost camera stream stops the robot and raises
:class:`LinkError`.

Every line sent and received is logged at DEBUG (``imgnav -vv drive ...``), a resent request at INFO.
"""

from __future__ import annotations

import atexit
import contextlib
import logging
import threading
import time
from collections.abc import Iterator
from dataclasses import dataclass
from types import TracebackType
from typing import Any

import serial

from imgnav.adapters.camera_source import FrameStream
from imgnav.adapters.robot_protocol import ProtocolError, encode_command, parse_reply
from imgnav.control.robot_messages import (
    SEQ_MAX,
    Ack,
    Command,
    Done,
    ErrorReply,
    Heartbeat,
    MoveBy,
    OdomReport,
    OdomRequest,
    PointHead,
    Reply,
    StatusReport,
    StatusRequest,
    StopNow,
    TurnBy,
    Velocity,
)
from imgnav.errors import DriverError, DriverTimeoutError, LinkError
from imgnav.robot import Motion
from imgnav.session import CameraCalibration, Frame, HeadAngles, Pose2D

log = logging.getLogger(__name__)


@dataclass(frozen=True, slots=True)
class LinkParams:
    """Serial settings and timeouts of the driver."""

    baudrate: int = 115200
    reply_timeout_s: float = 1.0  # ODOM, VEL, STOP, STATUS
    motion_timeout_s: float = 30.0  # MOVE, TURN, HEAD are answered when the motion is done
    watchdog_s: float = 0.5  # the robot's watchdog; heartbeats go every third of it
    frame_timeout_s: float = 3.0  # wait this long for a camera frame
    settle_s: float = 0.2  # frames that arrive sooner after the head stopped may predate it


class SerialRobot:
    """A robot on a serial link (or pyserial URL) with a camera stream; use it as a context manager."""

    def __init__(self, port: str, camera: FrameStream, calibration: CameraCalibration,
                 params: LinkParams | None = None) -> None:  # fmt: skip
        self.port_name = port
        self.params = params or LinkParams()
        self._camera = camera
        self._calibration = calibration
        try:
            self._port: Any = serial.serial_for_url(port, baudrate=self.params.baudrate, timeout=0.02)
        except (serial.SerialException, ValueError, OSError) as err:
            msg = f"robot port '{port}' cannot be opened ({err}); pass the robot's serial device or a pyserial URL"
            raise LinkError(msg) from err
        self._port.reset_input_buffer()
        self._request_lock = threading.Lock()
        self._write_lock = threading.Lock()
        self._seq = 0
        self._buffer = bytearray()
        self._frames = 0
        self._closed = False
        self._closing = threading.Event()
        self._heartbeat = threading.Thread(target=self._heartbeat_loop, name="robot-heartbeat", daemon=True)
        self._heartbeat.start()
        atexit.register(self.close)

    @property
    def calibration(self) -> CameraCalibration:
        return self._calibration

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        """Point the head, wait for it, and take the first camera frame that arrived after it settled."""
        with self._stop_on_failure():
            done = self._request(PointHead(self._next_seq(), pan_rad, tilt_rad), self.params.motion_timeout_s)
            settled_s = time.monotonic() + self.params.settle_s
            try:
                image = self._camera.frame_after(settled_s, self.params.settle_s + self.params.frame_timeout_s)
            except LinkError as err:
                self._send_stop()
                msg = f"{err}; the robot was stopped"
                raise LinkError(msg) from err
            assert isinstance(done, Done)
            self._frames += 1
            return Frame(f"{self._frames:06d}", time.time_ns(), image, self._calibration, HeadAngles(pan_rad, tilt_rad),
                         Pose2D(done.x_m, done.y_m, done.yaw_rad))  # fmt: skip

    def move(self, distance_m: float) -> Motion:
        with self._stop_on_failure():
            return _motion(self._request(MoveBy(self._next_seq(), distance_m), self.params.motion_timeout_s))

    def turn(self, angle_rad: float) -> Motion:
        with self._stop_on_failure():
            return _motion(self._request(TurnBy(self._next_seq(), angle_rad), self.params.motion_timeout_s))

    def velocity(self, v_mps: float, w_radps: float) -> None:
        """Drive continuously (the robot's watchdog stops it if this driver goes silent)."""
        with self._stop_on_failure():
            self._request(Velocity(self._next_seq(), v_mps, w_radps), self.params.reply_timeout_s)

    def odometry(self) -> Pose2D:
        with self._stop_on_failure():
            reply = self._request(OdomRequest(self._next_seq()), self.params.reply_timeout_s)
            assert isinstance(reply, OdomReport)
            return Pose2D(reply.x_m, reply.y_m, reply.yaw_rad)

    def status(self) -> StatusReport:
        """The robot's state and counters (``$STATUS``)."""
        with self._stop_on_failure():
            reply = self._request(StatusRequest(self._next_seq()), self.params.reply_timeout_s)
            assert isinstance(reply, StatusReport)
            return reply

    def stop(self) -> None:
        with self._stop_on_failure():
            self._request(StopNow(self._next_seq()), self.params.reply_timeout_s)

    def close(self) -> None:
        """Stop the heartbeats, send STOP, close the port and the camera (idempotent, never raises)."""
        if self._closed:
            return
        self._closed = True
        atexit.unregister(self.close)
        self._closing.set()
        self._heartbeat.join()
        self._send_stop()
        with contextlib.suppress(serial.SerialException, OSError):
            self._port.close()
        self._camera.close()

    def __enter__(self) -> SerialRobot:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None) -> None:
        self.close()

    @contextlib.contextmanager
    def _stop_on_failure(self) -> Iterator[None]:
        """Any failure (KeyboardInterrupt included) sends STOP before it propagates."""
        if self._closed:
            msg = f"robot link '{self.port_name}' is closed; open a new SerialRobot"
            raise LinkError(msg)
        try:
            yield
        except BaseException:
            self._send_stop()
            raise

    def _send_stop(self) -> None:
        """Best effort: one STOP line, no wait for its reply (the reply path may be what failed)."""
        with contextlib.suppress(LinkError):
            self._write(encode_command(StopNow(self._next_seq())))

    def _next_seq(self) -> int:
        with self._write_lock:
            self._seq = self._seq % SEQ_MAX + 1
            return self._seq

    def _write(self, line: bytes) -> None:
        try:
            with self._write_lock:
                self._port.write(line)
                self._port.flush()
        except (serial.SerialException, OSError) as err:
            msg = f"robot link '{self.port_name}' failed while writing ({err}); check the cable"
            raise LinkError(msg) from err
        log.debug("sent %s", _shown(line))

    def _request(self, command: Command, timeout_s: float) -> Reply:
        name = type(command).__name__
        line = encode_command(command)
        expected = _REPLY_KINDS[type(command)]
        with self._request_lock:
            for attempt in range(2):
                if attempt:
                    log.info("no reply to %s within %g s; sending it again", _shown(line), timeout_s)
                self._write(line)
                reply = self._await_reply(command.seq, expected, timeout_s)
                if reply is not None:
                    break
            else:
                msg = (f"robot on '{self.port_name}' did not answer {line.decode().strip()} within {timeout_s:g} s "
                       "(sent twice); check that the robot is on and the port is right")  # fmt: skip
                raise DriverTimeoutError(msg)
        if isinstance(reply, ErrorReply):
            msg = f"robot rejected {name} (seq {command.seq}): {reply.code.value}: {reply.text}"
            raise DriverError(msg)
        return reply

    def _await_reply(self, seq: int, expected: type[Reply], timeout_s: float) -> Reply | None:
        """The ``expected`` reply (or an error) with number ``seq``, or None at the deadline; others are dropped."""
        deadline = time.monotonic() + timeout_s
        while time.monotonic() < deadline:
            for line in self._read_lines():
                try:
                    reply = parse_reply(line)
                except ProtocolError:
                    continue  # a garbled reply: the retry will ask again
                if reply.seq == seq and isinstance(reply, expected | ErrorReply):
                    return reply
        return None

    def _read_lines(self) -> list[bytes]:
        try:
            chunk: bytes = self._port.read(max(1, self._port.in_waiting))
        except (serial.SerialException, OSError) as err:
            msg = f"robot link '{self.port_name}' failed while reading ({err}); check the cable"
            raise LinkError(msg) from err
        self._buffer.extend(chunk)
        *lines, rest = self._buffer.split(b"\n")
        self._buffer = bytearray(rest[-400:])
        received = [bytes(line) for line in lines]
        for line in received:
            log.debug("received %s", _shown(line))
        return received

    def _heartbeat_loop(self) -> None:
        period_s = self.params.watchdog_s / 3.0
        while not self._closing.wait(period_s):
            try:
                self._write(encode_command(Heartbeat(self._next_seq())))
            except LinkError:
                return  # the link is gone: the robot's watchdog stops it; the next request reports it


_REPLY_KINDS: dict[type[Command], type[Reply]] = {
    Velocity: Ack, MoveBy: Done, TurnBy: Done, PointHead: Done,
    OdomRequest: OdomReport, StopNow: Ack, Heartbeat: Ack, StatusRequest: StatusReport,
}  # fmt: skip


def _shown(line: bytes) -> str:
    """A protocol line as text for the log: without its line ending, unprintable bytes escaped."""
    return line.rstrip(b"\r\n").decode("ascii", "backslashreplace")


def _motion(reply: Reply) -> Motion:
    assert isinstance(reply, Done)
    return Motion(Pose2D(reply.x_m, reply.y_m, reply.yaw_rad), reply.bumped)


__all__ = ["LinkParams", "SerialRobot"]
