"""The serial driver on a real pseudo-terminal against a scripted robot: replies, retry, timeouts, STOP."""

from __future__ import annotations

import os
import select
import threading
import time
from collections.abc import Callable, Iterator

import cv2
import numpy as np
import pytest
from numpy.typing import NDArray

from imgnav.adapters.camera_source import CameraSource
from imgnav.adapters.robot_protocol import encode_reply, parse_command
from imgnav.adapters.serial_robot import LinkParams, SerialRobot
from imgnav.adapters.sim_server import MjpegStream, RobotPty
from imgnav.control.robot_messages import (
    Ack,
    Command,
    Done,
    ErrorCode,
    ErrorReply,
    Heartbeat,
    MoveBy,
    OdomReport,
    OdomRequest,
    PointHead,
    Reply,
    StopNow,
)
from imgnav.errors import DriverError, DriverTimeoutError, LinkError
from imgnav.session import CameraCalibration

CALIB = CameraCalibration.from_fov(320, 240, 0.87)
Answer = Callable[[Command], Reply | None]
Make = Callable[[Answer], tuple["ScriptedRobot", SerialRobot, "FakeCamera"]]
FAST = LinkParams(reply_timeout_s=0.3, motion_timeout_s=0.3, frame_timeout_s=0.5, settle_s=0.0)


class FakeCamera:
    """Frames on demand; ``fail`` makes the next read raise this instead."""

    def __init__(self) -> None:
        self.fail: BaseException | None = None
        self.closed = False

    def frame_after(self, t_s: float, timeout_s: float) -> NDArray[np.uint8]:
        if self.fail is not None:
            raise self.fail
        return np.zeros((240, 320, 3), np.uint8)

    def close(self) -> None:
        self.closed = True


class ScriptedRobot:
    """Reads commands on the pty master in a thread; ``answer`` decides the reply (None: stay silent)."""

    def __init__(self, answer: Callable[[Command], Reply | None]) -> None:
        self.pty = RobotPty()
        self.answer = answer
        self.seen: list[Command] = []
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._loop)
        self._thread.start()

    def kinds(self) -> list[type[Command]]:
        return [type(c) for c in self.seen if not isinstance(c, Heartbeat)]

    def _loop(self) -> None:
        buffer = b""
        while not self._stop.is_set():
            if select.select([self.pty.master_fd], [], [], 0.01)[0]:
                buffer += os.read(self.pty.master_fd, 4096)
            *lines, buffer = buffer.split(b"\n")
            for line in lines:
                command = parse_command(line)
                self.seen.append(command)
                reply = self.answer(command)
                if reply is not None:
                    os.write(self.pty.master_fd, encode_reply(reply))

    def close(self) -> None:
        self._stop.set()
        self._thread.join()
        self.pty.close()


def _obedient(command: Command) -> Reply | None:
    if isinstance(command, MoveBy | PointHead):
        return Done(command.seq, 1.0, 2.0, 0.5, False)
    if isinstance(command, OdomRequest):
        return OdomReport(command.seq, 1.0, 2.0, 0.5, False)
    return Ack(command.seq)


@pytest.fixture
def robot_with() -> Iterator[Make]:
    made: list[tuple[ScriptedRobot, SerialRobot]] = []

    def make(answer: Answer) -> tuple[ScriptedRobot, SerialRobot, FakeCamera]:
        scripted = ScriptedRobot(answer)
        camera = FakeCamera()
        driver = SerialRobot(scripted.pty.path, camera, CALIB, FAST)
        made.append((scripted, driver))
        return scripted, driver, camera

    yield make
    for scripted, driver in made:
        driver.close()
        time.sleep(0.05)  # let the STOP of close() be read
        scripted.close()


def test_commands_and_replies(robot_with: Make) -> None:
    scripted, driver, camera = robot_with(_obedient)
    motion = driver.move(0.5)
    assert motion.odom.x_m == 1.0 and not motion.bumped
    assert driver.odometry().yaw_rad == 0.5
    frame = driver.capture(0.1, 0.2)
    assert frame.image.shape == (240, 320, 3)
    assert frame.head is not None and frame.head.tilt_rad == 0.2
    assert frame.calibration is CALIB
    driver.close()
    assert camera.closed
    time.sleep(0.05)
    assert scripted.kinds() == [MoveBy, OdomRequest, PointHead, StopNow]
    with pytest.raises(LinkError, match="closed"):
        driver.move(1.0)


def test_heartbeats_are_sent_every_third_of_the_watchdog(robot_with: Make) -> None:
    scripted, _driver, _ = robot_with(_obedient)
    time.sleep(0.6)
    beats = [c for c in scripted.seen if isinstance(c, Heartbeat)]
    assert 2 <= len(beats) <= 5


def test_a_lost_reply_is_retried_once_with_the_same_seq(robot_with: Make) -> None:
    moves: list[int] = []

    def first_lost(command: Command) -> Reply | None:
        if isinstance(command, MoveBy):
            moves.append(command.seq)
            if len(moves) == 1:
                return None
        return _obedient(command)

    _, driver, _ = robot_with(first_lost)
    assert driver.move(0.2).odom.y_m == 2.0
    assert len(moves) == 2 and moves[0] == moves[1]


def test_no_reply_raises_a_one_line_timeout_and_stops(robot_with: Make) -> None:
    scripted, driver, _ = robot_with(lambda c: None if isinstance(c, MoveBy) else _obedient(c))
    with pytest.raises(DriverTimeoutError, match="did not answer") as caught:
        driver.move(0.2)
    assert "\n" not in str(caught.value)
    time.sleep(0.05)
    assert scripted.kinds() == [MoveBy, MoveBy, StopNow]


def test_a_rejected_command_is_a_driver_error(robot_with: Make) -> None:
    _, driver, _ = robot_with(lambda c: ErrorReply(c.seq, ErrorCode.RANGE, "distance_m 99 outside +-10"))
    with pytest.raises(DriverError, match="range: distance_m 99"):
        driver.move(99.0)


def test_keyboard_interrupt_sends_stop(robot_with: Make) -> None:
    scripted, driver, camera = robot_with(_obedient)
    camera.fail = KeyboardInterrupt()
    with pytest.raises(KeyboardInterrupt):
        driver.capture(0.0, 0.0)
    time.sleep(0.05)
    assert scripted.kinds()[-1] is StopNow


def test_a_lost_camera_stops_the_robot_and_says_so(robot_with: Make) -> None:
    scripted, driver, camera = robot_with(_obedient)
    camera.fail = LinkError("camera stream lost: 5 reads from 'x' failed in a row")
    with pytest.raises(LinkError, match=r"^camera stream lost: .*; the robot was stopped$"):
        driver.capture(0.0, 0.0)
    time.sleep(0.05)
    assert StopNow in scripted.kinds()


def test_a_bad_port_is_one_link_error() -> None:
    with pytest.raises(LinkError, match="cannot be opened"):
        SerialRobot("/dev/no-such-robot", FakeCamera(), CALIB)


def test_camera_source_reads_an_mjpeg_stream() -> None:
    image = np.zeros((240, 320, 3), np.uint8)
    image[:, :160] = 255
    jpeg = cv2.imencode(".jpg", image)[1].tobytes()
    stream = MjpegStream(lambda: jpeg, fps=30.0)
    camera = CameraSource(stream.url)
    try:
        frame = camera.frame_after(time.monotonic(), 3.0)
        assert frame.shape == (240, 320, 3)
        assert frame[:, :150].mean() > 200 and frame[:, 170:].mean() < 50
    finally:
        camera.close()
        stream.close()


def test_camera_source_bad_source_is_a_link_error() -> None:
    with pytest.raises(LinkError, match="cannot be opened"):
        CameraSource("/no/such/video.avi")
