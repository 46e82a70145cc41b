"""``imgnav graph build|inspect|export`` and ``eval relpose``: outputs, bad inputs, exit codes."""

from __future__ import annotations

import dataclasses
import json
import math
from pathlib import Path

import cv2
import h5py
import networkx as nx
import pytest
from cli_runner import assert_one_error_line, imgnav
from synthetic import make_frames, write_session

from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.session import HeadAngles


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("run") / "corridor.mcap"
    return record_to_file(RecordRequest("corridor-t", stops=4, seed=7), path).output


@pytest.fixture(scope="module")
def built(run: Path, tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("map") / "corridor.h5"
    r = imgnav("graph", "build", run, "-o", out, "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["nodes"] == 4 and report["edges"] >= 3 and report["frames"] == 44
    assert report["seconds"] > 0 and report["frames_per_s"] > 0
    return out


def test_build_prints_nodes_and_time(run: Path, tmp_path: Path) -> None:
    r = imgnav("graph", "build", run, "-o", tmp_path / "m.h5", "--builder", "incremental")
    assert r.returncode == 0, r.stderr
    assert r.stdout.startswith("built ") and " nodes, " in r.stdout and " frames/s" in r.stdout


def test_inspect_json_and_pictures(built: Path, tmp_path: Path) -> None:
    png, growth = tmp_path / "map.png", tmp_path / "growth.png"
    r = imgnav("graph", "inspect", built, "--json", "--png", png, "--node", "1", "--growth-png", growth)
    assert r.returncode == 0, r.stderr
    stats = json.loads(r.stdout)
    assert stats["nodes"] == 4 and stats["components"]["count"] == 1
    assert stats["node"]["node"] == 1 and sorted(stats["node"]["neighbours"]) == [0, 2]
    for picture in (png, growth, tmp_path / "map-node0001.png"):
        image = cv2.imread(str(picture))
        assert image is not None and image.std() > 5  # something was drawn


def test_inspect_text_table(built: Path) -> None:
    r = imgnav("graph", "inspect", built)
    assert r.returncode == 0, r.stderr
    assert "edges_by_kind" in r.stdout and "route" in r.stdout


def test_export_every_format(built: Path, tmp_path: Path) -> None:
    for fmt in ("graphml", "json", "mcap"):
        target = tmp_path / f"g.{fmt}"
        r = imgnav("graph", "export", built, "--format", fmt, "-o", target)
        assert r.returncode == 0, r.stderr
        assert target.stat().st_size > 0
    g = nx.read_graphml(tmp_path / "g.graphml")
    assert g.number_of_nodes() == 4
    assert len(json.loads((tmp_path / "g.json").read_text())["nodes"]) == 4
    info = imgnav("session", "info", tmp_path / "g.mcap", "--json")
    assert info.returncode == 0, info.stderr


def test_eval_relpose_json(built: Path, run: Path) -> None:
    r = imgnav("eval", "relpose", built, "--truth", run, "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["summary"]["edges"] >= 3 and len(result["edges"]) == result["summary"]["edges"]
    assert result["summary"]["median_rotation_deg"] < 2.0


def test_bad_maps_give_one_line_and_exit_1(tmp_path: Path) -> None:
    missing = assert_one_error_line(imgnav("graph", "inspect", tmp_path / "nope.h5"))
    assert "nope.h5" in missing
    text = tmp_path / "notes.h5"
    text.write_text("not a map")
    assert "not an HDF5 file" in assert_one_error_line(imgnav("graph", "inspect", text))
    foreign = tmp_path / "foreign.h5"
    with h5py.File(foreign, "w") as f:
        f["data"] = [1, 2, 3]
    assert "imgnav map" in assert_one_error_line(imgnav("graph", "inspect", foreign))


def test_other_schema_version_is_refused(built: Path, tmp_path: Path) -> None:
    copy = tmp_path / "v2.h5"
    copy.write_bytes(built.read_bytes())
    with h5py.File(copy, "a") as f:
        f.attrs["schema_version"] = 2
    line = assert_one_error_line(imgnav("graph", "inspect", copy))
    assert "schema version 2" in line


def test_unknown_node_is_one_line(built: Path) -> None:
    assert "no node 99" in assert_one_error_line(imgnav("graph", "inspect", built, "--node", "99"))


def test_session_without_panoramas_is_one_line(tmp_path: Path) -> None:
    tilted = [dataclasses.replace(f, head=HeadAngles(0.0, math.radians(30.0))) for f in make_frames(4)]
    session = write_session(tmp_path / "floor-only.mcap", tilted)
    line = assert_one_error_line(imgnav("graph", "build", session, "-o", tmp_path / "m.h5"))
    assert "no panorama views" in line
    assert not (tmp_path / "m.h5").exists()


def test_a_session_without_calibration_builds_on_odometry_alone_and_says_so(tmp_path: Path) -> None:
    bare = [dataclasses.replace(f, calibration=None) for f in make_frames(12)]
    session = write_session(tmp_path / "uncalibrated.mcap", bare)
    built = imgnav("graph", "build", session, "-o", tmp_path / "m.h5")
    assert built.returncode == 0, built.stderr
    notes = [line for line in built.stdout.splitlines() if line.startswith("no camera calibration")]
    assert len(notes) == 1 and "edges from odometry alone" in notes[0] and "--calib or --fov" in notes[0]
    assert (tmp_path / "m.h5").exists()


def test_damaged_session_exits_3_and_keeps_the_old_map(run: Path, built: Path, tmp_path: Path) -> None:
    broken = tmp_path / "broken.mcap"
    data = run.read_bytes()
    broken.write_bytes(data[: len(data) // 2])
    target = tmp_path / "keep.h5"
    target.write_bytes(built.read_bytes())
    r = imgnav("graph", "build", broken, "-o", target)
    assert r.returncode == 3, r.stderr
    assert "recover" in r.stderr and "Traceback" not in r.stderr
    assert target.read_bytes() == built.read_bytes()  # the previous map is untouched
