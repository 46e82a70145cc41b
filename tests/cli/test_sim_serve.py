"""End to end on a real pseudo-terminal: ``imgnav sim serve lab``, the serial driver, the MJPEG camera,
and a driver killed mid-VEL whose robot the watchdog stops."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import textwrap
import time
from collections.abc import Iterator

import pytest
import serial

from imgnav.adapters.camera_source import CameraSource
from imgnav.adapters.robot_protocol import ProtocolError, encode_command, parse_reply
from imgnav.adapters.serial_robot import SerialRobot
from imgnav.control.robot_messages import StatusReport, StatusRequest
from imgnav.sim.camera import Camera

ENV = {**os.environ, "NO_COLOR": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}

DRIVER = textwrap.dedent("""
    import sys, time
    import numpy as np
    from imgnav.adapters.serial_robot import SerialRobot
    from imgnav.sim.camera import Camera

    class NoCamera:
        def frame_after(self, t_s, timeout_s): return np.zeros((240, 320, 3), np.uint8)
        def close(self): pass

    robot = SerialRobot(sys.argv[1], NoCamera(), Camera.default().calibration)
    robot.velocity(0.2, 0.0)
    print("moving" if robot.status().moving else "not moving", flush=True)
    time.sleep(60)
""")


@pytest.fixture
def served() -> Iterator[tuple[str, str, subprocess.Popen[str]]]:
    process = subprocess.Popen([sys.executable, "-m", "imgnav_cli.main", "sim", "serve", "lab", "--seed", "2"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)  # fmt: skip
    try:
        assert process.stdout is not None
        robot_line, camera_line = process.stdout.readline(), process.stdout.readline()
        assert robot_line.startswith("robot: /dev/pts/"), robot_line
        assert camera_line.startswith("camera: http://127.0.0.1:"), camera_line
        yield robot_line.split(": ", 1)[1].strip(), camera_line.split(": ", 1)[1].strip(), process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
        try:
            process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()


def _status(port: serial.Serial, seq: int) -> StatusReport:
    """``$STATUS`` over raw pyserial: no heartbeats, so the watchdog is not fed."""
    port.write(encode_command(StatusRequest(seq)))
    deadline = time.monotonic() + 2.0
    buffer = b""
    while time.monotonic() < deadline:
        buffer += port.read(max(1, port.in_waiting))
        *lines, buffer = buffer.split(b"\n")
        for line in lines:
            try:
                reply = parse_reply(line)
            except ProtocolError:
                continue
            if isinstance(reply, StatusReport) and reply.seq == seq:
                return reply
    raise AssertionError("no STATUS reply")


def test_serve_capture_move_odom(served: tuple[str, str, subprocess.Popen[str]]) -> None:
    robot_path, camera_url, process = served
    with SerialRobot(robot_path, CameraSource(camera_url), Camera.default().calibration) as robot:
        frame = robot.capture(0.0, 0.35)
        assert frame.image.shape == (240, 320, 3)
        assert frame.image.std() > 5  # a rendered view, not a blank
        start = robot.odometry()
        motion = robot.move(0.5)
        assert not motion.bumped
        odom = robot.odometry()
        assert odom == motion.odom
        assert abs(odom.x_m - start.x_m - 0.5) < 0.05
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=10)
    assert process.returncode == 0, err
    assert "watchdog" in err and "rejected" in err


def test_killed_driver_mid_vel_is_stopped_by_the_watchdog(served: tuple[str, str, subprocess.Popen[str]]) -> None:
    robot_path, _, _ = served
    driver = subprocess.Popen([sys.executable, "-c", DRIVER, robot_path], stdout=subprocess.PIPE, text=True, env=ENV)
    try:
        assert driver.stdout is not None
        assert driver.stdout.readline().strip() == "moving"
        time.sleep(0.3)  # heartbeats keep it going
    finally:
        driver.send_signal(signal.SIGKILL)
        driver.communicate(timeout=10)
    killed_s = time.monotonic()
    with serial.serial_for_url(robot_path, baudrate=115200, timeout=0.02) as port:
        port.reset_input_buffer()
        seq = 1
        while (report := _status(port, seq)).moving:
            assert time.monotonic() - killed_s < 2.0, "the robot is still moving 2 s after its driver died"
            seq += 1
            time.sleep(0.02)
        stopped_s = time.monotonic() - killed_s
    assert report.watchdog_stops == 1
    assert stopped_s < 0.5


def test_serve_starts_where_asked_and_reports_the_truth_on_exit() -> None:
    args = [sys.executable, "-m", "imgnav_cli.main", "sim", "serve", "aibo-arena", "--start", "2.5,2.0,90"]
    process = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    assert process.stdout is not None
    assert process.stdout.readline().startswith("robot: /dev/pts/")
    process.send_signal(signal.SIGINT)
    _, err = process.communicate(timeout=10)
    assert process.returncode == 0, err
    truth = err.strip().splitlines()[-1]
    assert truth.startswith("truth: x 2.500 y 2.000 yaw 90.0; station gap "), truth
    assert "0 stop commands" in err


def test_serve_rejects_a_bad_start_pose() -> None:
    r = subprocess.run([sys.executable, "-m", "imgnav_cli.main", "sim", "serve", "lab", "--start", "1,2"],
                       capture_output=True, text=True, env=ENV, timeout=30, check=False)  # fmt: skip
    assert r.returncode == 1 and r.stderr.startswith("error: --start must be X,Y,YAW_DEG"), r.stderr
