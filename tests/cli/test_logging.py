"""Logging (issue 22, item 5): ``-v``/``-vv``/``--log-level`` on the root command, rich lines on stderr.

The default shows warnings only (the other CLI tests check that stderr holds nothing else); a
live run at debug level logs every line exchanged with the robot; a log line written while a
progress bar is up clears the bar first, and the bar comes back after it.
"""

from __future__ import annotations

import contextlib
import fcntl
import json
import logging
import os
import pty
import signal
import struct
import subprocess
import sys
import termios
from collections.abc import Iterator
from pathlib import Path

import pytest
from cli_runner import imgnav
from imgnav_cli.logs import LogLevelError, level_from_options

from imgnav.errors import ExitCode

ENV = {**os.environ, "NO_COLOR": "1", "COLUMNS": "200", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


@pytest.mark.parametrize(("verbose", "name", "level"), [
    (0, None, logging.WARNING), (1, None, logging.INFO), (2, None, logging.DEBUG), (3, None, logging.DEBUG),
    (0, "debug", logging.DEBUG), (0, "ERROR", logging.ERROR), (2, "warning", logging.WARNING)])  # fmt: skip
def test_level_from_options(verbose: int, name: str | None, level: int) -> None:
    assert level_from_options(verbose, name) == level


def test_an_unknown_level_is_a_log_level_error() -> None:
    with pytest.raises(LogLevelError, match="debug, info, warning, error, critical; got 'loud'"):
        level_from_options(0, "loud")


def test_an_unknown_level_is_one_line_and_a_usage_error() -> None:
    result = imgnav("--log-level", "loud", "sim", "worlds")
    assert result.returncode == ExitCode.USAGE
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith("error: --log-level must be one of debug, info")
    assert "'loud'" in lines[0]


def test_verbose_flags_are_accepted_and_leave_stdout_alone() -> None:
    result = imgnav("-vv", "sim", "worlds", "--json")
    assert result.returncode == 0, result.stderr
    assert any(world["name"] == "lab" for world in json.loads(result.stdout))


@contextlib.contextmanager
def _served_robot(tmp_path: Path) -> Iterator[tuple[str, str, Path]]:
    """``imgnav sim serve lab``: the robot's pty, the camera URL and the simulated camera's calibration."""
    from imgnav.adapters.config_files import save_calibration
    from imgnav.sim.camera import Camera

    calib = tmp_path / "camera.yaml"
    save_calibration(Camera.default().calibration, calib)
    server = subprocess.Popen([sys.executable, "-m", "imgnav_cli.main", "sim", "serve", "lab", "--seed", "3"],
                              stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)  # fmt: skip
    try:
        assert server.stdout is not None
        robot, camera = server.stdout.readline(), server.stdout.readline()
        assert robot.startswith("robot: "), robot
        yield robot.split(": ", 1)[1].strip(), camera.split(": ", 1)[1].strip(), calib
    finally:
        server.send_signal(signal.SIGTERM)
        try:
            server.communicate(timeout=20)
        except subprocess.TimeoutExpired:
            server.kill()
            server.communicate()


def test_debug_level_logs_every_line_exchanged_with_the_robot(tmp_path: Path) -> None:
    with _served_robot(tmp_path) as (port, camera, calib):
        result = imgnav("--log-level", "debug", "drive", "explore", "--port", port, "--camera", camera,
                        "--calib", calib, "--max-stops", "1")  # fmt: skip
    assert result.returncode == 0, result.stderr
    assert "1 stops" in result.stdout and "DEBUG" not in result.stdout
    debug = [line for line in result.stderr.splitlines() if " DEBUG " in line]
    sent = [line for line in debug if "imgnav.adapters.serial_robot: sent $" in line]
    received = [line for line in debug if "imgnav.adapters.serial_robot: received $" in line]
    assert any("sent $HEAD," in line for line in sent), result.stderr
    assert any("received $DONE," in line for line in received), result.stderr
    assert any("sent $HB," in line for line in sent)  # heartbeats too: every line
    assert len(received) >= 15  # a reply to each of the first stop's 15 head moves, at least


_BAR_AND_LOG = """
import logging
from imgnav_cli.logs import configure_logging
from imgnav_cli.progress import progress_bar
configure_logging(logging.DEBUG)
with progress_bar("work", unit="frame") as progress:
    progress(1, 4)
    logging.getLogger("imgnav.test").debug("halfway there")
    progress(2, 4)
"""


def test_a_log_line_clears_the_progress_bar_and_the_bar_comes_back() -> None:
    parent, child = pty.openpty()  # stderr a terminal of 100 columns: tqdm draws its bar
    fcntl.ioctl(child, termios.TIOCSWINSZ, struct.pack("HHHH", 30, 100, 0, 0))
    env = {k: v for k, v in ENV.items() if k != "COLUMNS"}
    process = subprocess.Popen([sys.executable, "-c", _BAR_AND_LOG], stderr=child, env=env)
    os.close(child)
    chunks = []
    with contextlib.suppress(OSError):  # EIO once the child has gone
        while chunk := os.read(parent, 4096):
            chunks.append(chunk)
    os.close(parent)
    assert process.wait(timeout=60) == 0
    screen = b"".join(chunks).decode()
    before, found, after = screen.partition("halfway there")
    assert found, screen
    line = before.rsplit("\n", 1)[-1].rsplit("\r", 1)[-1]  # what is left of the log line's row on screen
    assert "DEBUG" in line and "work:" not in line, screen
    assert "work:" in before and "work:" in after  # the bar was up before and is redrawn after
