"""``imgnav localise``, ``plan`` and ``eval localise`` on the sample runs: the issue's recall targets, errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import cv2
import h5py
import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav

RUNS = Path(__file__).resolve().parents[2] / "sample_runs"


@pytest.fixture(scope="module")
def lab_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    folder = tmp_path_factory.mktemp("lab")
    run = folder / "lab-teach.mcap"
    shutil.copy(RUNS / "lab-teach.mcap", run)  # the map records its source: eval reads truth from it
    out = folder / "lab.h5"
    r = imgnav("graph", "build", run, "-o", out)
    assert r.returncode == 0, r.stderr
    assert "retrieval index of 360 views" in r.stdout
    return out


SLOW = pytest.mark.slow


# 20-40 s each: all 296 lab queries; `python benchmarks/run.py localise` reports the recall@1 too
@pytest.mark.parametrize(("flags", "target"), [
    pytest.param((), 0.95, marks=SLOW), pytest.param(("--sequence",), 0.98, marks=SLOW),
    pytest.param(("--sequence", "--causal"), 0.98, marks=SLOW), pytest.param(("--panorama",), 0.98, marks=SLOW),
])  # fmt: skip
def test_lab_query_recall(lab_map: Path, flags: tuple[str, ...], target: float) -> None:
    r = imgnav("eval", "localise", lab_map, RUNS / "lab-query.mcap", *flags, "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["queries"] == 296
    assert result["recall_at_1"] >= target  # the issue: >= 0.95 single image, >= 0.98 with --sequence
    assert result["recall_at_5"] >= result["recall_at_1"]
    assert 0.0 < result["pr_auc"] <= 1.0


@SLOW  # about a minute: a map of the arena run, then all 296 lab queries
def test_a_wrong_map_scores_badly(tmp_path: Path) -> None:
    """The evaluation can fail: the arena map does not know the lab."""
    run = tmp_path / "aibo-arena.mcap"
    shutil.copy(RUNS / "aibo-arena.mcap", run)
    out = tmp_path / "arena.h5"
    assert imgnav("graph", "build", run, "-o", out).returncode == 0
    r = imgnav("eval", "localise", out, RUNS / "lab-query.mcap", "--json")
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["recall_at_1"] < 0.1


def test_localise_json_and_pictures(lab_map: Path, tmp_path: Path) -> None:
    queries = [_query_image(tmp_path, i)[0] for i in (0, 40, 120)]
    r = imgnav("localise", lab_map, *queries, "--json", "--png", tmp_path / "png", "--top-k", "3")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    answers = report["answers"]
    assert len(answers) == 3 and all(len(a["candidates"]) <= 3 for a in answers)
    first = answers[0]
    assert first["localised"] and first["frame_id"].endswith(tuple(f"pano{k}" for k in range(8)))
    picture = cv2.imread(str(tmp_path / "png" / f"{first['query']}.png"))
    assert picture is not None and picture.shape[1] >= 600  # query and match side by side


def _query_image(tmp_path: Path, index: int = 10) -> tuple[Path, str]:
    """A zero-tilt lab-query frame written as a file, and its frame id."""
    from imgnav.adapters.mcap import open_session

    views = (f for f in open_session(RUNS / "lab-query.mcap").frames() if f.head and abs(f.head.tilt_rad) < 0.01)
    frame = next(f for i, f in enumerate(views) if i == index)
    path = tmp_path / f"{frame.frame_id}.png"
    cv2.imwrite(str(path), frame.image)
    return path, frame.frame_id


def test_a_featureless_query_is_one_error_and_the_others_are_answered(lab_map: Path, tmp_path: Path) -> None:
    blank = tmp_path / "blank.png"
    cv2.imwrite(str(blank), np.full((240, 320, 3), 128, np.uint8))
    alone = imgnav("localise", lab_map, blank)
    assert "no SIFT features" in assert_one_error_line(alone)
    photo, _fid = _query_image(tmp_path)
    mixed = imgnav("localise", lab_map, blank, photo, "--json")
    assert mixed.returncode == 3 and "no SIFT features" in mixed.stderr
    answers = json.loads(mixed.stdout)["answers"]
    assert len(answers) == 1 and answers[0]["localised"]


def test_map_without_index_and_other_schema(lab_map: Path, tmp_path: Path) -> None:
    bare = tmp_path / "bare.h5"
    shutil.copy(lab_map, bare)
    with h5py.File(bare, "a") as f:
        del f["index"]
    line = assert_one_error_line(imgnav("localise", bare, RUNS / "lab-query.mcap"))
    assert "no retrieval index" in line and "graph build" in line
    v2 = tmp_path / "v2.h5"
    shutil.copy(lab_map, v2)
    with h5py.File(v2, "a") as f:
        f.attrs["schema_version"] = 2
    assert "schema version 2" in assert_one_error_line(imgnav("localise", v2, RUNS / "lab-query.mcap"))


def test_plan_between_nodes_to_the_station_and_errors(lab_map: Path, tmp_path: Path) -> None:
    r = imgnav("plan", lab_map, "--from", "0", "--to", "22", "--json", "--png", tmp_path / "route.png")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    nodes = report["route"]["nodes"]
    assert nodes[0] == 0 and nodes[-1] == 22 and report["route"]["cost"] > 0 and report["route"]["length_m"] > 3.0
    assert cv2.imread(str(tmp_path / "route.png")) is not None
    station = imgnav("plan", lab_map, "--from", "0", "--to", "station", "--json")
    assert station.returncode == 0, station.stderr
    by_frame = imgnav("plan", lab_map, "--from", "0005-pano3", "--to", "0", "--json")
    assert json.loads(by_frame.stdout)["route"]["nodes"][0] == 5
    assert "no node 99" in assert_one_error_line(imgnav("plan", lab_map, "--from", "0", "--to", "99"))


def test_plan_from_an_image_localises_it_first(lab_map: Path, tmp_path: Path) -> None:
    query, _fid = _query_image(tmp_path)
    r = imgnav("localise", lab_map, query, "--json")
    node = json.loads(r.stdout)["answers"][0]["node"]
    p = imgnav("plan", lab_map, "--from", query, "--to", "0", "--json")
    assert p.returncode == 0, p.stderr
    plan = json.loads(p.stdout)
    assert plan["route"]["nodes"][0] == node and f"image {query.name}" in plan["start"]


def test_eval_localise_on_an_image_folder_with_a_truth_list(lab_map: Path, tmp_path: Path) -> None:
    folder = tmp_path / "photos"
    folder.mkdir()
    names = [_query_image(folder, i)[0] for i in (0, 60)]
    answers = json.loads(imgnav("localise", lab_map, folder, "--json").stdout)["answers"]
    truth = tmp_path / "truth.csv"
    truth.write_text("query,node\n" + "".join(f"{a['query']},{a['node']}\n" for a in answers))
    r = imgnav("eval", "localise", lab_map, folder, "--truth", truth, "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert result["queries"] == len(names) == 2 and result["recall_at_1"] == 1.0
    wrong = tmp_path / "wrong.csv"
    wrong.write_text("query,node\n" + "".join(f"{a['query']},{(a['node'] + 20) % 45}\n" for a in answers))
    assert json.loads(imgnav("eval", "localise", lab_map, folder, "--truth", wrong, "--json").stdout)[
        "recall_at_1"] == 0.0
