"""A map from a plain folder of uncalibrated images, and localising a second folder on it (issue 23, item 1).

The images are rendered by the simulator along a straight route (no calibration, odometry or head
angles are written: PNG files only), at 160x120 as a low-resolution robot camera gives them; the
queries come from a route 0.15 m beside the reference one.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import cv2
import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav

from imgnav.adapters.world_files import load_world
from imgnav.session import CameraCalibration, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene

PLACES = 111


def _render(folder: Path, beside_m: float, step: int = 1, count: int = PLACES) -> Path:
    """Level views along the lab at 160x120, every ``step``-th of the first ``count`` of ``PLACES`` places 6.5 m
    apart in all."""
    folder.mkdir(parents=True)
    scene, camera = Scene.from_world(load_world("lab")), Camera.from_calibration(CameraCalibration.from_fov(
        160, 120, math.radians(60.0)))  # fmt: skip
    rng = np.random.default_rng(0)
    for i in range(0, count, step):
        pose = Pose2D(1.0 + 6.5 * i / (PLACES - 1), 2.0 + beside_m, math.pi)
        view = render_view(scene, camera, pose, HeadAngles(0.0, 0.0), 0.4, SensorEffects(), rng)
        cv2.imwrite(str(folder / f"{i:04d}.png"), view.image)
    return folder


@pytest.fixture(scope="module")
def folders(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    root = tmp_path_factory.mktemp("folders")
    return _render(root / "reference", 0.0), _render(root / "queries", 0.15, step=10)


@pytest.fixture(scope="module")
def built(folders: tuple[Path, Path], tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, str]:
    """The map of the reference folder, and what graph build printed."""
    path = tmp_path_factory.mktemp("map") / "map.h5"
    result = imgnav("graph", "build", folders[0], "-o", path)
    assert result.returncode == 0, result.stderr
    return path, result.stdout


@pytest.fixture(scope="module")
def folder_map(built: tuple[Path, str]) -> Path:
    return built[0]


def test_a_folder_of_uncalibrated_images_builds_a_retrieval_only_map_and_localises_another(
        folders: tuple[Path, Path], built: tuple[Path, str]) -> None:  # fmt: skip
    _, queries = folders
    path, printed = built
    assert f"built {PLACES} nodes, 0 edges" in printed
    lines = [line for line in printed.splitlines() if line.startswith("a retrieval-only map")]
    assert len(lines) == 1 and "no camera calibration and no odometry" in lines[0]
    found = imgnav("localise", path, queries, "--json")
    assert found.returncode == 0, found.stderr
    answers = json.loads(found.stdout)["answers"]
    assert len(answers) == len(list(queries.iterdir()))
    near = [a for a in answers if a["localised"] and abs(int(a["frame_id"]) - int(a["query"])) <= 3]
    assert len(near) >= 0.6 * len(answers)  # the reference image within 0.2 m of the query's place (at 160x120 the
    # present method finds it for about 0.7 of the queries: tests/cli show the plumbing, benchmarks the recall)


def test_with_fov_the_views_are_related_by_the_essential_matrix(tmp_path: Path) -> None:
    reference = _render(tmp_path / "reference", 0.0, count=30)
    built = imgnav("graph", "build", reference, "-o", tmp_path / "map.h5", "--fov", "60", "--json")
    assert built.returncode == 0, built.stderr
    report = json.loads(built.stdout)
    assert report["nodes"] == 30 and report["edges"] >= 29  # one edge a step along the sequence
    assert report["pose_note"].startswith("no odometry: edges from the essential matrix with an ideal 60 deg")


def test_eval_localise_scores_against_each_query_s_list_of_positives(folders: tuple[Path, Path], folder_map: Path,
                                                                     tmp_path: Path) -> None:  # fmt: skip
    _, queries = folders
    names = sorted(p.stem for p in queries.iterdir())
    truth = tmp_path / "positives.csv"  # as VPR benchmarks list them: the reference frames within 0.2 m of each query
    rows = [f"{q},{' '.join(f'{k:04d}' for k in range(max(int(q) - 3, 0), min(int(q) + 4, PLACES)))}" for q in names]
    truth.write_text("query,positives\n" + "\n".join(rows) + "\n")
    scored = imgnav("eval", "localise", folder_map, queries, "--truth", truth, "--json")
    assert scored.returncode == 0, scored.stderr
    result = json.loads(scored.stdout)
    assert result["queries"] == len(names) and 0.6 <= result["recall_at_1"] <= result["recall_at_5"] <= 1.0
    far = tmp_path / "far.csv"  # positives at the route's other end: nothing counts
    far.write_text("query,positives\n" + "\n".join(f"{q},{(int(q) + 55) % PLACES:04d}" for q in names) + "\n")
    assert json.loads(imgnav("eval", "localise", folder_map, queries, "--truth", far, "--json").stdout)[
        "recall_at_1"] < 0.2  # fmt: skip


def test_bad_localisation_inputs_are_one_line(folders: tuple[Path, Path], folder_map: Path, tmp_path: Path) -> None:
    _, queries = folders
    unknown = tmp_path / "unknown.csv"
    unknown.write_text("query,positives\n0000,0000 missing_frame\n")
    line = assert_one_error_line(imgnav("eval", "localise", folder_map, queries, "--truth", unknown))
    assert "'missing_frame'" in line and "neither a stored frame nor a node" in line
    empty = tmp_path / "empty"
    empty.mkdir()
    assert "no images" in assert_one_error_line(imgnav("localise", folder_map, empty))
    wide = tmp_path / "wide"
    wide.mkdir()
    cv2.imwrite(str(wide / "0000.png"), np.full((90, 160, 3), 128, np.uint8))  # 16:9, the map's views are 4:3
    line = assert_one_error_line(imgnav("localise", folder_map, wide))
    assert "160x90" in line and "160x120" in line and "another camera" in line
