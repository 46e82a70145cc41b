"""``imgnav segment``, ``horizons`` and ``eval``: outputs, bad inputs, exit codes."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from imgnav.api.sim import RecordRequest, record_to_file


@pytest.fixture(scope="module")
def run(tmp_path_factory: pytest.TempPathFactory) -> Path:
    path = tmp_path_factory.mktemp("run") / "arena.mcap"
    return record_to_file(RecordRequest("aibo-arena", stops=2, seed=5), path).output


def _photo(path: Path, grey: bool = False) -> Path:
    rng = np.random.default_rng(0)
    img = np.full((120, 160, 3), 90, np.uint8)
    img[60:] = (40, 120, 180)  # a floor-like bottom half
    img = np.clip(img + rng.normal(0, 4, img.shape), 0, 255).astype(np.uint8)
    path.write_bytes(cv2.imencode(path.suffix, cv2.cvtColor(img, cv2.COLOR_BGR2GRAY) if grey else img)[1].tobytes())
    return path


def test_segment_a_session_writes_masks_overlays_and_an_mcap(run: Path, tmp_path: Path) -> None:
    out, results = tmp_path / "seg", tmp_path / "results.mcap"
    r = imgnav("segment", run, "-o", out, "--floor-views", "--mcap", results, "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    ids = [f["frame_id"] for f in report["frames"]]
    assert ids == [f"000{s}-floor{k}" for s in range(2) for k in range(3)]
    mask = cv2.imread(str(out / "arena" / "masks" / "0000-floor1.png"), cv2.IMREAD_UNCHANGED)  # OUT/<input-stem>/
    assert mask.shape == (240, 320) and set(np.unique(mask)) <= {0, 255}
    assert (out / "arena" / "overlays" / "0000-floor1.jpg").exists()
    with AnyReader([results], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/imgnav/floor_mask"] == 6 and counts["/camera/image/compressed"] == 6


def test_bad_inputs_are_reported_and_the_others_still_processed(tmp_path: Path) -> None:
    good = _photo(tmp_path / "good.png")
    grey = _photo(tmp_path / "grey.png", grey=True)
    empty = tmp_path / "empty.jpg"
    empty.write_bytes(b"")
    text = tmp_path / "notes.txt"
    text.write_text("not an image")
    r = imgnav("segment", text, empty, good, grey, "-o", tmp_path / "out", "--independent")
    assert r.returncode == 3, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 3 and all(line.startswith("error: ") for line in lines)
    assert "notes.txt" in lines[0] and "empty.jpg" in lines[1] and "one-channel" in lines[2]
    assert "Traceback" not in r.stderr
    assert (tmp_path / "out" / "good" / "masks" / "good.png").exists()


def test_a_session_without_images_is_bad_input(tmp_path: Path) -> None:
    from synthetic import SHARED_DATA

    bag = SHARED_DATA / "ros2-bags" / "evo" / "nav2_turtlebot.mcap"
    if not bag.exists():
        pytest.skip("shared data absent")
    r = imgnav("segment", bag, "-o", tmp_path / "out")
    assert r.returncode == 1 and "no image topic" in r.stderr and "/odom" in r.stderr


def test_nothing_processable_exits_1(tmp_path: Path) -> None:
    text = tmp_path / "notes.txt"
    text.write_text("no")
    r = imgnav("segment", text, "-o", tmp_path / "out")
    assert r.returncode == 1 and r.stderr.startswith("error: ")


def test_horizons_on_a_session(run: Path, tmp_path: Path) -> None:
    r = imgnav("horizons", run, "-o", tmp_path / "h", "--json", "--mcap", tmp_path / "h.mcap")
    assert r.returncode == 0, r.stderr
    stops = json.loads(r.stdout)["stops"]
    assert len(stops) == 2 and len(stops[0]["frame_ids"]) == 3
    polar = stops[0]["polar"]
    assert polar["angle_increment_rad"] > 0 and len(polar["ranges_m"]) > 100
    assert (tmp_path / "h" / "arena" / "polar" / "0000.png").exists()
    with AnyReader([tmp_path / "h.mcap"], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
    assert counts["/imgnav/polar"] == 2 and counts["/imgnav/frontiers"] == 2


def test_horizons_without_calibration_says_so_and_goes_on(run: Path, tmp_path: Path) -> None:
    photo = _photo(tmp_path / "p.png")
    r = imgnav("horizons", photo, run, "-o", tmp_path / "h")
    assert r.returncode == 3, r.stderr
    assert r.stderr.count("error: ") == 1 and "no camera calibration" in r.stderr and "--calib" in r.stderr
    assert "2 polar plots" in r.stdout


def test_eval_segment_on_a_session(run: Path) -> None:
    r = imgnav("eval", "segment", run, "--json")
    assert r.returncode == 0, r.stderr
    summary = json.loads(r.stdout)["summary"]
    assert summary["frames"] == 6 and 0.0 <= summary["mean_iou"] <= 1.0


def test_eval_segment_adapt_learns_only_from_driving_done_before_each_frame(run: Path) -> None:
    plain, adapted = (json.loads(imgnav("eval", "segment", run, *flag, "--json").stdout) for flag in ((), ("--adapt",)))
    assert adapted["method"] == "learned adapted" and adapted["summary"]["frames"] == 6
    first_stop = 3  # floor views of the first stop: nothing has been driven yet, so nothing to learn
    assert [s["iou"] for s in adapted["scores"][:first_stop]] == [s["iou"] for s in plain["scores"][:first_stop]]


def test_eval_segment_adapt_needs_the_learned_method(run: Path) -> None:
    line = assert_one_error_line(imgnav("eval", "segment", run, "--adapt", "--method", "classical"))
    assert "--adapt" in line and "--method learned" in line


def test_eval_horizons_on_a_session(run: Path) -> None:
    r = imgnav("eval", "horizons", run, "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["stops"] == 2 and result["median_rel_error_near"] is not None


def _one_failed_input(r: subprocess.CompletedProcess[str]) -> str:
    """A batch whose only input failed: exit 1, one ``error:`` line, no traceback; stdout has the batch's count."""
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr and "Fatal" not in r.stderr
    lines = r.stderr.splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: "), r.stderr
    assert "segmented 0 frames" in r.stdout
    return lines[0]


@pytest.mark.parametrize("side", [1, 4])
@pytest.mark.parametrize("method", ["learned", "classical", "s08"])
def test_a_tiny_image_is_one_clear_line_not_a_crash(tmp_path: Path, side: int, method: str) -> None:
    tiny = tmp_path / f"tiny{side}.png"
    tiny.write_bytes(cv2.imencode(".png", np.full((side, side, 3), 128, np.uint8))[1].tobytes())
    r = imgnav("segment", tiny, "-o", tmp_path / "out", "--method", method)
    line = _one_failed_input(r)
    assert f"tiny{side}.png" in line and f"is {side}x{side} px" in line and "at least 32x32" in line


@pytest.mark.parametrize("content", [b"", b"not an onnx model at all", None], ids=["empty", "garbage", "missing"])
def test_a_corrupt_or_missing_floor_model_names_the_file_and_the_fix(tmp_path: Path, content: bytes | None) -> None:
    model = tmp_path / "floor.onnx"
    if content is not None:
        model.write_bytes(content)
    params = tmp_path / "params.toml"
    params.write_text(f'[floor]\nlearned_model = "{model}"\n')
    r = imgnav("segment", _photo(tmp_path / "room.png"), "-o", tmp_path / "out", "--params", params)
    line = _one_failed_input(r)
    assert str(model) in line and "make floor-model" in line
    assert not (tmp_path / "out" / "room" / "masks" / "room.png").exists()
