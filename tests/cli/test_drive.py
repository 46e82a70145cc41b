"""``imgnav drive`` end to end: ``imgnav sim serve`` on a pseudo-terminal and an MJPEG camera, the serial
driver, and the exploration, goto and homing loops; the recording and the map they write; a lost robot and
a lost camera mid-run; usage errors. The simulator's ground truth (``sim serve``'s ``truth:`` line) scores
where the robot ended."""

from __future__ import annotations

import contextlib
import itertools
import json
import math
import os
import re
import shutil
import signal
import subprocess
import sys
import time
from collections.abc import Iterator
from pathlib import Path

import pytest
from cli_runner import assert_one_error_line, imgnav
from imgnav_cli.drive import _panel
from rich.console import Console

from imgnav.adapters.config_files import save_calibration
from imgnav.adapters.map_store import load_index, load_map, save_map
from imgnav.adapters.mcap import open_session
from imgnav.api.drive import DriveStatus
from imgnav.api.drive_route import goal_node
from imgnav.api.graph import BuildOptions, build_graph
from imgnav.api.home import ROUTES
from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.graph.plan import station_nodes
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.session import Pose2D
from imgnav.sim.camera import Camera

ENV = {**os.environ, "NO_COLOR": "1", "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"}


Served = tuple[str, str, Path, subprocess.Popen[str]]
MAP_STOPS = 12  # the aibo-arena lap up to the station's side: nodes 0..11, station nodes among them


@contextlib.contextmanager
def _serve(tmp_path: Path, *args: str) -> Iterator[Served]:
    calib = tmp_path / "camera.yaml"
    save_calibration(Camera.default().calibration, calib)  # the simulated camera's intrinsics
    process = subprocess.Popen([sys.executable, "-m", "imgnav_cli.main", "sim", "serve", *args],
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


@pytest.fixture
def served(tmp_path: Path) -> Iterator[Served]:
    with _serve(tmp_path, "lab", "--seed", "3") as s:
        yield s


@pytest.fixture
def served_arena(tmp_path: Path) -> Iterator[Served]:
    with _serve(tmp_path, "aibo-arena", "--seed", "3") as s:  # the robot at the world's start: the map's node 0
        yield s


@pytest.fixture(scope="module")
def arena_map(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[int, Pose2D]]:
    """A map of the aibo-arena lap (as ``eval home`` builds one) and each node's true pose."""
    folder = tmp_path_factory.mktemp("arena")
    route = folder / "route.csv"
    route.write_text("x_m,y_m\n" + "".join(f"{x},{y}\n" for x, y in ROUTES["aibo-arena"]))
    run = folder / "map-run.mcap"
    record_to_file(RecordRequest("aibo-arena", stops=MAP_STOPS, seed=0, route=route), run)
    p = Params()
    graph, _ = build_graph([run], BuildOptions(params=p))
    assert station_nodes(graph)
    path = save_map(graph, folder / "map.h5", index=train_index(graph, p.localise))
    truth = {f.frame_id: f.truth.pose for f in open_session(run).frames() if f.truth and f.truth.pose}
    return path, {n.node_id: truth[n.views[0].frame_id] for n in graph.nodes}


def _truth(server_stderr: str) -> tuple[Pose2D, float | None]:
    """The final true pose and station gap from ``sim serve``'s last line."""
    found = re.search(r"truth: x (\S+) y (\S+) yaw (\S+?)(?:; station gap (\S+) m)?$", server_stderr, re.M)
    assert found is not None, server_stderr
    x, y, yaw, gap = found.groups()
    return Pose2D(float(x), float(y), math.radians(float(yaw))), None if gap is None else float(gap)


def _stop_server(process: subprocess.Popen[str]) -> str:
    process.send_signal(signal.SIGTERM)
    _out, err = process.communicate(timeout=20)
    return err


@pytest.mark.slow  # 27 s; the same loop and recording are checked in process by tests/api/test_replay.py, the link
# by this file's goto and failure tests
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
    # 3 floor views a stop (7 all round at the first), 8 panorama views, 4 floor views checking each
    # frontier step (a level and a steep pair)
    assert len(frames) == (7 + 8) + 2 * (3 + 8) + 2 * 4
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


def test_a_lost_camera_mid_run_stops_the_robot_and_the_recording_stays_readable(tmp_path: Path) -> None:
    # the camera stream is cut after 150 frames (10 s at 15 fps), the serial link stays up
    with _serve(tmp_path, "lab", "--seed", "3", "--camera-fails-after", "150") as (port, camera, calib, process):
        record = tmp_path / "run.mcap"
        r = imgnav("drive", "explore", "--port", port, "--camera", camera, "--calib", calib, "--max-stops", "50",
                   "--record", record)  # fmt: skip
        assert r.returncode == 1, r.stderr
        lines = [line for line in r.stderr.splitlines() if line.strip()]
        assert len(lines) == 1 and lines[0].startswith("error: ") and "Traceback" not in r.stderr, r.stderr
        assert "camera" in lines[0], lines[0]
        server = _stop_server(process).splitlines()
        cut = next(i for i, line in enumerate(server) if line.startswith("camera: stream cut after 150 frames"))
        assert any(line.startswith("stop: $STOP") for line in server[cut + 1 :]), server  # stopped after the loss
        frames = list(open_session(record).frames())  # finalised: readable, what was captured is there
        assert len(frames) >= 11  # a stop (3 floor views, 8 panorama views) at least
        assert all(f.image.shape == (240, 320, 3) and f.odom is not None for f in frames)


def test_drive_goto_node_follows_the_route_to_the_node(served_arena: Served, arena_map: tuple[Path, dict[int, Pose2D]],
                                                      tmp_path: Path) -> None:  # fmt: skip
    port, camera, calib, process = served_arena
    map_file, truth = arena_map
    before = map_file.read_bytes()
    record = tmp_path / "goto.mcap"
    r = imgnav("drive", "goto", "3", "--port", port, "--camera", camera, "--calib", calib, "--map", map_file,
               "--record", record, "--json")  # fmt: skip
    assert r.returncode == 0, r.stderr + r.stdout
    report = json.loads(r.stdout)
    assert report["arrived"] and report["route"] == [0, 1, 2, 3] and report["reached"] == 4
    final, _gap = _truth(_stop_server(process))
    goal = truth[3]
    assert math.hypot(final.x_m - goal.x_m, final.y_m - goal.y_m) < 0.25  # within the servo's reach of node 3
    assert map_file.read_bytes() == before  # goto leaves the map as it was
    assert len(list(open_session(record).frames())) == report["frames"]


def test_goto_an_image_is_the_node_it_localises_to(arena_map: tuple[Path, dict[int, Pose2D]], tmp_path: Path) -> None:
    map_file, _truth_poses = arena_map
    graph = load_map(map_file)
    view = graph.nodes[5].views[2]
    image = tmp_path / "place.jpg"
    image.write_bytes(view.jpeg)
    node, text = goal_node(str(image), graph, Localiser(graph, load_index(map_file), Params()))
    assert node == 5 and "node 5" in text
    assert goal_node("7", graph, Localiser(graph, load_index(map_file), Params()))[0] == 7


@pytest.mark.slow  # live and timing-dependent: under a loaded 2-core CI it failed once in four runs (see the note)
def test_drive_home_docks_at_the_station_and_saves_the_learned_weights(
        served_arena: Served, arena_map: tuple[Path, dict[int, Pose2D]], tmp_path: Path) -> None:  # fmt: skip
    port, camera, calib, process = served_arena
    map_file = tmp_path / "map.h5"
    shutil.copy(arena_map[0], map_file)
    weights = {k: e.weight_m07 for k, e in load_map(map_file).edges.items()}
    r = imgnav("drive", "home", "--port", port, "--camera", camera, "--calib", calib, "--map", map_file,
               "--record", tmp_path / "home.mcap", "--json")  # fmt: skip
    assert r.returncode == 0, r.stderr + r.stdout
    report = json.loads(r.stdout)
    assert report["arrived"] and report["docked"], report
    _final, gap = _truth(_stop_server(process))
    assert gap is not None and gap <= 0.30, gap  # [M07]: within 0.3 m of the station
    after = load_map(map_file).edges
    route = report["route"]
    assert route[0] == 0 and route[-1] in station_nodes(load_map(map_file))
    for a, b in itertools.pairwise(route):
        assert after[(min(a, b), max(a, b))].weight_m07 < weights[(min(a, b), max(a, b))]  # [M07] reinforced
    assert any(after.get(k) is None or after[k].weight_m07 > w for k, w in weights.items())  # others decayed


@pytest.mark.parametrize(("args", "hint"), [
    (("goto",), "TARGET"), (("explore", "3"), "TARGET"), (("home",), "--map"), (("goto", "3"), "--map")])  # fmt: skip
def test_drive_usage_errors_exit_2(args: tuple[str, ...], hint: str, tmp_path: Path) -> None:
    calib = tmp_path / "camera.yaml"
    save_calibration(Camera.default().calibration, calib)
    r = imgnav("drive", *args, "--port", "/dev/null", "--camera", "0", "--calib", calib)
    assert r.returncode == 2, r.stderr
    assert hint in r.stderr and "Traceback" not in r.stderr


def test_goto_an_unknown_node_is_one_error_before_the_robot_is_touched(
        arena_map: tuple[Path, dict[int, Pose2D]], tmp_path: Path) -> None:  # fmt: skip
    calib = tmp_path / "camera.yaml"
    save_calibration(Camera.default().calibration, calib)
    r = imgnav("drive", "goto", "99", "--port", "/dev/null", "--camera", "0", "--calib", calib, "--map", arena_map[0])
    line = assert_one_error_line(r)
    assert "no node 99" in line


def test_the_status_panel_shows_pose_action_nodes_and_frontiers_left() -> None:
    console = Console(record=True, width=120, color_system=None)
    console.print(_panel(DriveStatus("stop 4: move +0.50 m", Pose2D(1.0, -0.5, math.pi / 2), 44, 9, 12.0, 4, 7)))
    console.print(_panel(DriveStatus("waypoint 2 of 5 (node 7): servo", Pose2D(0.0, 0.0, 0.0), 3, 1, 2.0, 12)))
    text = console.export_text()
    assert "x +1.00 m  y -0.50 m  yaw +90 deg" in text and "stop 4: move +0.50 m" in text
    assert re.search(r"nodes\s+\S\s+4", text) and re.search(r"frontiers left\s+\S\s+7", text)
    assert "waypoint 2 of 5 (node 7)" in text and text.count("frontiers left") == 1  # none while driving a route
