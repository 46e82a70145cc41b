"""``imgnav sim worlds/render/map/record`` driven as a user would: a subprocess, exit codes, output."""

from __future__ import annotations

import json
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav

WORLDS = ("aibo-arena", "corridor-t", "lab", "office")


def test_worlds_lists_the_built_in_worlds_with_sizes() -> None:
    result = imgnav("sim", "worlds")
    assert result.returncode == 0, result.stderr
    lines = result.stdout.splitlines()
    for name in WORLDS:
        row = next(line for line in lines if f" {name} " in line)
        assert " m x " in row
    assert any("11.0 m x 6.0 m" in line for line in lines if " lab " in line)


def test_worlds_json_parses() -> None:
    result = imgnav("sim", "worlds", "--json")
    assert result.returncode == 0, result.stderr
    rows = {row["name"]: row for row in json.loads(result.stdout)}
    assert set(rows) >= set(WORLDS)
    assert rows["lab"]["width_m"] == pytest.approx(11.0, abs=0.5)
    assert rows["lab"]["depth_m"] == pytest.approx(6.0, abs=0.5)
    assert all(row["has_station"] for row in rows.values())
    assert all(row["width_m"] > 0 and row["depth_m"] > 0 for row in rows.values())


def test_render_writes_an_image_and_its_floor_mask(tmp_path: Path) -> None:
    image_path, mask_path = tmp_path / "X.png", tmp_path / "M.png"
    result = imgnav(
        "sim", "render", "lab", "--pose", "1.5,1.5,20", "--tilt", "30", "-o", image_path, "--mask", mask_path
    )
    assert result.returncode == 0, result.stderr
    assert str(image_path) in result.stdout
    image = cv2.imread(str(image_path), cv2.IMREAD_UNCHANGED)
    mask = cv2.imread(str(mask_path), cv2.IMREAD_UNCHANGED)
    assert image is not None
    assert image.shape == (240, 320, 3)
    assert mask is not None
    assert mask.shape == (240, 320)
    assert set(np.unique(mask).tolist()) <= {0, 255}
    assert np.count_nonzero(mask) > 0  # tilted 30 deg down: floor is in view
    assert np.count_nonzero(mask[-1]) > 0  # ... at least at the bottom of the image


def test_render_size_option(tmp_path: Path) -> None:
    result = imgnav("sim", "render", "aibo-arena", "--pose", "1,1,0", "--size", "80x60", "-o", tmp_path / "s.png")
    assert result.returncode == 0, result.stderr
    image = cv2.imread(str(tmp_path / "s.png"))
    assert image is not None
    assert image.shape == (60, 80, 3)


def test_map_writes_a_png(tmp_path: Path) -> None:
    result = imgnav("sim", "map", "lab", "-o", tmp_path / "map.png")
    assert result.returncode == 0, result.stderr
    data = (tmp_path / "map.png").read_bytes()
    assert data.startswith(b"\x89PNG\r\n\x1a\n")
    image = cv2.imread(str(tmp_path / "map.png"))
    assert image is not None
    assert min(image.shape[:2]) > 50


def test_record_then_session_info_shows_every_topic(tmp_path: Path) -> None:
    run = tmp_path / "r.mcap"
    result = imgnav("sim", "record", "aibo-arena", "-o", run, "--steps", "2", "--seed", "3")
    assert result.returncode == 0, result.stderr
    assert "22 frames" in result.stdout
    assert run.is_file()
    info = imgnav("session", "info", run, "--json")
    assert info.returncode == 0, info.stderr
    data = json.loads(info.stdout)
    counts = {t["topic"]: t["count"] for t in data["topics"]}
    for topic in ("/camera/image/compressed", "/head/joint_states", "/odom", "/imgnav/frame_id",
                  "/ground_truth/pose", "/ground_truth/floor_mask", "/ground_truth/range"):  # fmt: skip
        assert counts.get(topic) == 2 * (3 + 8), counts
    assert counts.get("/camera/camera_info", 0) >= 1
    assert all(isinstance(n, int) and n > 0 for n in counts.values())
    assert data["has_ground_truth"] is True


def test_record_map_draws_the_run(tmp_path: Path) -> None:
    run = tmp_path / "r.mcap"
    assert imgnav("sim", "record", "aibo-arena", "-o", run, "--steps", "1").returncode == 0
    result = imgnav("sim", "map", "aibo-arena", "-o", tmp_path / "m.png", "--run", run)
    assert result.returncode == 0, result.stderr
    assert (tmp_path / "m.png").is_file()


@pytest.mark.parametrize("command", ["render", "map", "record"])
def test_an_unknown_world_is_one_line_naming_the_built_in_worlds(tmp_path: Path, command: str) -> None:
    line = assert_one_error_line(imgnav("sim", command, "moonbase", "-o", tmp_path / "out"))
    assert "moonbase" in line
    for name in WORLDS:
        assert name in line
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("pose", ["1,2", "a,b,c", "1,2,3,4"])
def test_a_bad_pose_is_one_line(tmp_path: Path, pose: str) -> None:
    line = assert_one_error_line(imgnav("sim", "render", "lab", "--pose", pose, "-o", tmp_path / "x.png"))
    assert "--pose" in line
    assert not (tmp_path / "x.png").exists()


def test_zero_steps_is_one_line(tmp_path: Path) -> None:
    line = assert_one_error_line(imgnav("sim", "record", "aibo-arena", "-o", tmp_path / "r.mcap", "--steps", "0"))
    assert "--steps" in line
