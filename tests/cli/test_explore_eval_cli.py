"""``imgnav explore --sim ... --record`` then ``imgnav eval explore RUN|MAP --world``: the same scores again."""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

import cv2
import pytest
from cli_runner import assert_one_error_line, imgnav
from synthetic import make_frames, write_session


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, dict[str, object]]:
    """A 3-stop frontier run in the lab, recorded and mapped; the folder and the --sim report."""
    folder = tmp_path_factory.mktemp("explore")
    result = imgnav("explore", "--sim", "lab", "--max-stops", "3", "--record", "RUN.mcap", "-o", "MAP.h5", "--json",
                    "--picture", "LIVE.png", cwd=folder)  # fmt: skip
    assert result.returncode == 0, result.stderr
    return folder, json.loads(result.stdout)


def test_eval_explore_run_gives_the_coverage_the_simulated_run_reported(recorded: tuple[Path, dict[str, object]]
                                                                         ) -> None:  # fmt: skip
    folder, report = recorded
    # first stop all round; each of the 2 drives is checked by 4 floor views (imgnav.control.drive_check)
    assert report["record"] == "RUN.mcap" and report["frames_recorded"] == 7 + 8 + 2 * (3 + 8) + 2 * 4
    result = imgnav("eval", "explore", "RUN.mcap", "--world", "lab", "--json", cwd=folder)
    assert result.returncode == 0, result.stderr
    (run,) = json.loads(result.stdout)["runs"]
    assert abs(run["coverage"] - report["coverage"]) <= 1e-9
    assert abs(run["coverage_reachable"] - report["coverage_reachable"]) <= 1e-9
    assert report["coverage"] < report["coverage_reachable"] <= 1.0
    assert run["travelled_m"] == pytest.approx(report["travelled_m"], abs=0.05)
    # the stop log replays to the live run's map: its stops, nodes and edges
    live = (report["stops"], report["nodes"], report["edges"])
    assert (run["stops"], run["nodes"], run["edges"]) == live == (3, 3, 2)
    assert run["floor_views"] == 7 + 3 + 3 + 2 * 4
    assert run["collisions"] == report["collisions"] == 0
    assert (run["policy"], run["recorded_world"]) == ("frontier", "lab")


def _seen_share(picture: Path) -> float:
    """Share of the painted floor cells drawn in the 'seen' green rather than the 'missed' red."""
    img = cv2.imread(str(picture)).astype(int)
    b, g, r = img[..., 0], img[..., 1], img[..., 2]
    green, red = (g > r + 60) & (g > b + 60), (r > g + 60) & (r > b + 60)
    assert green.sum() > 1000 and red.sum() > 1000  # 3 stops see some of the lab and miss most of it
    return float(green.sum()) / float(green.sum() + red.sum())


@pytest.mark.slow  # 6 s: a second eval explore of the same run, for its picture
def test_the_coverage_picture_of_a_run_and_of_its_recording_agree(recorded: tuple[Path, dict[str, object]]) -> None:
    folder, report = recorded
    assert report["picture"] == "LIVE.png"
    result = imgnav("eval", "explore", "RUN.mcap", "--world", "lab", "--pictures", "pics", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert "drew the coverage in pics/RUN.png" in result.stdout
    live, again = _seen_share(folder / "LIVE.png"), _seen_share(folder / "pics" / "RUN.png")
    assert live == pytest.approx(again, abs=0.01)
    # green: every seen cell; red: reachable cells not seen; so about the reachable coverage
    assert live == pytest.approx(report["coverage_reachable"], abs=0.05)


def test_a_picture_path_that_is_not_an_image_is_refused_before_the_run(tmp_path: Path) -> None:
    result = imgnav("explore", "--sim", "lab", "--max-stops", "1", "--picture", tmp_path / "cover.txt")
    assert "give a .png or .jpg file" in assert_one_error_line(result)


def test_eval_explore_map_scores_the_recording_it_names(recorded: tuple[Path, dict[str, object]]) -> None:
    folder, report = recorded
    result = imgnav("eval", "explore", "MAP.h5", "--world", "lab", cwd=folder)
    assert result.returncode == 0, result.stderr
    assert "MAP.h5: 3 nodes, 2 edges; scored through RUN.mcap" in result.stdout
    assert "reachable" in result.stdout and f"{report['coverage']:.1%}" in result.stdout


def test_a_run_without_ground_truth_is_one_error_line(tmp_path: Path, recorded: tuple[Path, dict[str, object]]
                                                      ) -> None:  # fmt: skip
    bare = write_session(tmp_path / "bare.mcap", [dataclasses.replace(f, truth=None) for f in make_frames(4)])
    line = assert_one_error_line(imgnav("eval", "explore", bare, "--world", "lab"))
    assert "no ground truth" in line and "--record" in line
    folder, _report = recorded
    several = imgnav("eval", "explore", bare, folder / "RUN.mcap", "--world", "lab")
    assert several.returncode == 3, several.stderr
    assert "RUN.mcap" in several.stdout and several.stderr.count("error: ") == 1


def test_a_map_without_a_recording_and_bad_usage_are_one_error_line(tmp_path: Path) -> None:
    result = imgnav("explore", "--sim", "lab", "--max-stops", "1", "-o", tmp_path / "m.h5")
    assert result.returncode == 0, result.stderr
    line = assert_one_error_line(imgnav("eval", "explore", tmp_path / "m.h5", "--world", "lab"))
    assert "no recording on disk" in line and "--record" in line
    line = assert_one_error_line(imgnav("eval", "explore", tmp_path / "m.h5"))
    assert "--world" in line
