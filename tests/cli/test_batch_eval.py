"""``eval segment SESSION...`` and ``localise MAP QUERIES...`` as batches: --jobs, the table, exit 3."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import pytest
from cli_runner import imgnav
from synthetic import make_frames, write_session

from imgnav.api.sim import RecordRequest, record_to_file


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Two short simulator runs (6 floor views each, true masks) and one cut at 60%."""
    folder = tmp_path_factory.mktemp("runs")
    for name, seed in (("arena", 1), ("other", 2)):
        record_to_file(RecordRequest("aibo-arena", stops=2, seed=seed), folder / f"{name}.mcap")
    whole = (folder / "arena.mcap").read_bytes()
    (folder / "cut.mcap").write_bytes(whole[: int(len(whole) * 0.6)])
    return folder


def _json(*args: str | Path) -> tuple[int, dict[str, Any], str]:
    r = imgnav(*args, "--json")
    return r.returncode, json.loads(r.stdout), r.stderr


def _statuses(report: dict[str, Any]) -> dict[str, str]:
    return {Path(job["source"]).name: job["status"] for job in report["jobs"]}


def test_eval_segment_jobs_2_scores_as_jobs_1_and_reports_the_truncated_session(runs: Path, tmp_path: Path) -> None:
    pattern = str(runs / "*.mcap")  # quoted: imgnav expands it
    results = {}
    for jobs in ("1", "2"):
        code, report, stderr = _json("eval", "segment", pattern, "--jobs", jobs, "--worst", "2",
                                     "--worst-dir", tmp_path / jobs)  # fmt: skip
        assert code == 3, stderr
        errors = stderr.strip().splitlines()
        assert len(errors) == 1 and errors[0].startswith("error: ") and "cut.mcap" in errors[0], stderr
        assert "Traceback" not in stderr
        results[jobs] = report
    serial, pooled = results["1"], results["2"]
    assert _statuses(pooled) == {"arena.mcap": "done", "cut.mcap": "failed", "other.mcap": "done"}
    failed = next(job for job in pooled["jobs"] if job["status"] == "failed")
    assert "truncated" in failed["reason"] and failed["frames"] == 0
    assert pooled["summary"] == serial["summary"] and pooled["scores"] == serial["scores"]
    assert pooled["summary"]["frames"] == 12 and set(pooled["summary"]["per_clip_iou"]) == {"arena", "other"}
    assert [s["frame_id"] for s in pooled["scores"]][:1] == ["arena/0000-floor0"]  # input order, not finish order
    pictures = [sorted(p.name for p in (tmp_path / jobs).iterdir()) for jobs in ("1", "2")]
    assert pictures[0] == pictures[1] and len(pictures[0]) == 2
    assert all((tmp_path / "1" / n).read_bytes() == (tmp_path / "2" / n).read_bytes() for n in pictures[0])


def test_eval_segment_table_names_a_session_without_true_masks(runs: Path, tmp_path: Path) -> None:
    bare = write_session(tmp_path / "bare.mcap", make_frames(4, 96, 72))  # no /ground_truth/floor_mask
    r = imgnav("eval", "segment", runs / "arena.mcap", bare)
    assert r.returncode == 3, r.stderr
    assert "method learned: 6 frames" in r.stdout and "batch" in r.stdout
    assert "2 inputs: 1 done, 0 skipped (finished before), 1 failed" in r.stdout
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "bare.mcap" in lines[0] and "no frame has a true floor mask" in lines[0]


def _answers(report: dict[str, Any]) -> list[dict[str, Any]]:
    return [{k: v for k, v in a.items() if k != "latency_ms"} for a in report["answers"]]


@pytest.mark.slow  # 9 s: jobs 2 = jobs 1 is checked on segment and horizons in the default suite
def test_localise_two_inputs_jobs_2_answers_as_jobs_1(runs: Path, tmp_path: Path) -> None:
    map_file = tmp_path / "arena.h5"
    assert imgnav("graph", "build", runs / "arena.mcap", "-o", map_file).returncode == 0
    queries = [runs / "other.mcap", runs / "arena.mcap"]
    code, serial, stderr = _json("localise", map_file, *queries, "--jobs", "1")
    assert code == 0, stderr
    code, pooled, stderr = _json("localise", map_file, *queries, "--jobs", "2")
    assert code == 0, stderr
    assert _answers(pooled) == _answers(serial) and len(pooled["answers"]) == 32
    assert [a["source"] for a in pooled["answers"]][::16] == [str(q) for q in queries]  # input order
    assert [(j["source"], j["status"], j["frames"]) for j in pooled["jobs"]] == [
        (str(q), "done", 16) for q in queries]  # fmt: skip
    assert all(a["localised"] for a in pooled["answers"][16:])  # the map's own run finds itself
