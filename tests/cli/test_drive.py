"""``imgnav drive explore`` end to end: ``imgnav sim serve`` on a pseudo-terminal and an MJPEG camera,
the serial driver, the exploration loop; the recording and the map it writes; a lost robot mid-run."""

from __future__ import annotations

import os
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from cli_runner import imgnav

from imgnav.adapters.config_files import save_calibration
from imgnav.adapters.map_store import load_map
from imgnav.adapters.mcap import open_session
from imgnav.sim.camera import Camera

ENV = {**os.environ, "NO_COLOR": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


@pytest.fixture
def served(tmp_path: Path) -> Iterator[tuple[str, str, Path, subprocess.Popen[str]]]:
    calib = tmp_path / "camera.yaml"
    save_calibration(Camera.default().calibration, calib)  # the simulated camera's intrinsics
    process = subprocess.Popen([sys.executable, "-m", "imgnav_cli.main", "sim", "serve", "lab", "--seed", "3"],
                               stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)  # fmt: skip
    try:
        assert process.stdout is not None
        robot_line, camera_line = process.stdout.readline(), process.stdout.readline()
        assert robot_line.startswith("robot: /dev/pts/"), robot_line
        yield robot_line.split(": ", 1)[1].strip(), camera_line.split(": ", 1)[1].strip(), calib, process
    finally:
        if process.poll() is None:
            process.send_signal(signal.SIGTERM)
        try:
            process.communicate(timeout=10)
        except subprocess.TimeoutExpired:
            process.kill()
            process.communicate()


def test_drive_explore_records_a_session_and_writes_a_map(served: tuple[str, str, Path, subprocess.Popen[str]],
                                                          tmp_path: Path) -> None:  # fmt: skip
    port, camera, calib, _process = served
    record, map_file = tmp_path / "run.mcap", tmp_path / "map.h5"
    r = imgnav("drive", "explore", "--port", port, "--camera", camera, "--calib", calib, "--max-stops", "3",
               "--map", map_file, "--record", record)  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert "3 stops" in r.stdout
    session = open_session(record)
    frames = list(session.frames())
    assert len(frames) == 3 * 11  # per stop: 3 floor views and an 8-view panorama
    assert all(f.calibration is not None and f.head is not None and f.odom is not None for f in frames)
    graph = load_map(map_file)
    assert len(graph.nodes) == 3 and len(graph.edges) >= 2
    # the batch commands re-process the live run
    rebuilt = imgnav("graph", "build", record, "-o", tmp_path / "again.h5", "--json")
    assert rebuilt.returncode == 0, rebuilt.stderr


def test_a_lost_robot_mid_run_is_one_error_and_the_recording_stays_readable(
        served: tuple[str, str, Path, subprocess.Popen[str]], tmp_path: Path) -> None:  # fmt: skip
    port, camera, calib, process = served
    record = tmp_path / "run.mcap"
    args = [sys.executable, "-m", "imgnav_cli.main", "drive", "explore", "--port", port, "--camera", camera,
            "--calib", str(calib), "--max-stops", "50", "--record", str(record)]  # fmt: skip
    driver = subprocess.Popen(args, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)
    time.sleep(6.0)  # a few stops in
    process.kill()  # robot and camera gone at once
    _out, err = driver.communicate(timeout=60)
    assert driver.returncode == 1, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in err
    frames = list(open_session(record).frames())  # finalised: readable, nothing lost of what was written
    assert len(frames) >= 1
