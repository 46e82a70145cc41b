"""Batch commands: many sessions (paths, quoted globs), --jobs, a failing log, resumable outputs."""

from __future__ import annotations

import json
import os
from pathlib import Path
from typing import Any

import pytest
from cli_runner import imgnav
from synthetic import make_frames, write_session

from imgnav.adapters.batch_files import STAMP_NAME


@pytest.fixture(scope="module")
def logs(tmp_path_factory: pytest.TempPathFactory) -> Path:
    """Three good sessions and one cut at 60% (small chunks, so the cut falls mid-file)."""
    folder = tmp_path_factory.mktemp("logs")
    for seed in range(3):
        write_session(folder / f"run{seed}.mcap", make_frames(10, 96, 72, seed=seed), chunk_size_bytes=16_384)
    whole = (folder / "run0.mcap").read_bytes()
    (folder / "cut.mcap").write_bytes(whole[: int(len(whole) * 0.6)])
    return folder


def _segment(*args: str | Path) -> tuple[int, dict[str, Any], str]:
    r = imgnav("segment", *args, "--floor-views", "--json")
    return r.returncode, json.loads(r.stdout), r.stderr


def _statuses(report: dict[str, Any]) -> dict[str, str]:
    return {Path(job["source"]).name: job["status"] for job in report["jobs"]}


def _outputs(folder: Path) -> dict[str, bytes]:
    return {str(p.relative_to(folder)): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()
            and p.name != STAMP_NAME}  # fmt: skip


def test_a_truncated_log_fails_alone_reruns_skip_and_jobs_2_matches_jobs_1(logs: Path, tmp_path: Path) -> None:
    pattern = str(logs / "*.mcap")  # quoted: imgnav expands it, not the shell
    code, serial, _ = _segment(pattern, "-o", tmp_path / "serial", "--jobs", "1")
    assert code == 3
    code, pooled, stderr = _segment(pattern, "-o", tmp_path / "pooled", "--jobs", "2")
    assert code == 3, stderr
    assert _statuses(pooled) == {"cut.mcap": "failed", "run0.mcap": "done", "run1.mcap": "done", "run2.mcap": "done"}
    failed = next(job for job in pooled["jobs"] if job["status"] == "failed")
    assert "truncated" in failed["reason"]
    errors = stderr.strip().splitlines()
    assert len(errors) == 1 and errors[0].startswith("error: ") and "cut.mcap" in errors[0]
    assert "Traceback" not in stderr
    # each session in its own folder, and the pool writes exactly what one process writes
    assert (tmp_path / "pooled" / "run1" / "masks" / "img_0001.png").exists()
    assert _outputs(tmp_path / "pooled") == _outputs(tmp_path / "serial")
    assert [f["floor_fraction"] for f in pooled["frames"]] == [f["floor_fraction"] for f in serial["frames"]]

    code, again, _ = _segment(pattern, "-o", tmp_path / "pooled", "--jobs", "2")
    assert code == 3
    assert _statuses(again) == {"cut.mcap": "failed", "run0.mcap": "skipped", "run1.mcap": "skipped",
                                "run2.mcap": "skipped"}  # fmt: skip
    assert [job["frames"] for job in again["jobs"]] == [job["frames"] for job in pooled["jobs"]]


def test_changed_params_or_input_are_redone_the_rest_skipped(logs: Path, tmp_path: Path) -> None:
    runs = [logs / "run1.mcap", logs / "run2.mcap"]
    out = tmp_path / "out"
    assert _segment(*runs, "-o", out)[0] == 0
    code, changed, _ = _segment(*runs, "-o", out, "--method", "s08")
    assert code == 0 and _statuses(changed) == {"run1.mcap": "done", "run2.mcap": "done"}
    stamp = json.loads((out / "run1" / STAMP_NAME).read_text())
    assert stamp["source"] == str(runs[0]) and stamp["frames"] == 5
    st = runs[1].stat()
    os.utime(runs[1], ns=(st.st_atime_ns, st.st_mtime_ns + 1_000_000_000))  # the log was replaced
    code, touched, _ = _segment(*runs, "-o", out, "--method", "s08")
    assert code == 0 and _statuses(touched) == {"run1.mcap": "skipped", "run2.mcap": "done"}


def test_horizons_batch_and_a_glob_that_matches_nothing(logs: Path, tmp_path: Path) -> None:
    r = imgnav("horizons", logs / "run[12].mcap", tmp_path / "none-*.mcap", "-o", tmp_path / "h", "--jobs", "2")
    assert r.returncode == 3, r.stderr
    assert (tmp_path / "h" / "run1" / "polar" / "0000.png").exists()
    assert (tmp_path / "h" / "run2" / "polar" / "0000.png").exists()
    assert r.stderr.count("error: ") == 1 and "none-*.mcap" in r.stderr
    assert "3 inputs: 2 done, 0 skipped (finished before), 1 failed" in r.stdout


def test_session_info_of_many_sessions(logs: Path) -> None:
    r = imgnav("session", "info", str(logs / "*.mcap"), "--json", "--jobs", "2")
    assert r.returncode == 3, r.stderr
    report = json.loads(r.stdout)
    assert len(report["sessions"]) == 4  # the truncated one is still summarised
    assert _statuses(report) == {"cut.mcap": "failed", "run0.mcap": "done", "run1.mcap": "done", "run2.mcap": "done"}
    assert [job["frames"] for job in report["jobs"]] == [6, 10, 10, 10]
    table = imgnav("session", "info", logs / "run0.mcap", logs / "run1.mcap")
    assert table.returncode == 0 and table.stdout.count("Topics") == 2 and "batch" in table.stdout
