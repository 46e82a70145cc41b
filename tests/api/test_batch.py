"""The batch executor: jobs, results, skips, exit codes, the local pool."""

from __future__ import annotations

import pickle
from pathlib import Path

import numpy as np
import pytest
from synthetic import make_frames, write_session

from imgnav.adapters.batch_files import STAMP_NAME, OutputStamp, expand_inputs, read_stamp, write_stamp
from imgnav.api.batch import (
    Job,
    JobOutput,
    JobStatus,
    LocalPoolExecutor,
    SerialExecutor,
    executor_for,
    run_job,
)
from imgnav.api.batch_runner import JobRow, batch_exit_code, output_names, params_digest, run_batch, stamped_job
from imgnav.api.perception import SegmentOptions
from imgnav.api.session import _info_job
from imgnav.errors import ExitCode, SessionError
from imgnav.params import Params
from imgnav.perception.floor import FloorMethod


def _count(n: int) -> JobOutput:
    return JobOutput(n, value=n * n)


def _bad(_: int) -> JobOutput:
    msg = "no image topic; pass --image-topic"
    raise SessionError(msg)


def _bug(_: int) -> JobOutput:
    return JobOutput(1 // 0)


def test_results_come_back_in_input_order_with_failures_and_bugs_reported() -> None:
    jobs = [Job("a", _count, (2,)), Job("b.mcap", _bad, (0,)), Job("c", _bug, (0,)), Job("d", _count, (3,))]
    report = run_batch(jobs, SerialExecutor())
    assert [r.source for r in report.results] == ["a", "b.mcap", "c", "d"]
    assert [r.status for r in report.results] == ["done", "failed", "failed", "done"]
    assert report.results[0].value == 4 and report.results[3].frames == 3
    assert report.results[1].reason == "b.mcap: no image topic; pass --image-topic"
    assert isinstance(report.results[1].error, SessionError)
    assert report.results[2].bug and "ZeroDivisionError" in report.results[2].reason
    assert "Traceback" in report.results[2].detail
    assert report.exit_code is ExitCode.BUG


@pytest.mark.parametrize(
    ("statuses", "frames", "code"),
    [(["done", "skipped"], 0, ExitCode.OK), (["done", "failed"], 0, ExitCode.PARTIAL),
     (["failed"], 0, ExitCode.BAD_INPUT), (["failed"], 4, ExitCode.PARTIAL)],
)  # fmt: skip
def test_exit_codes(statuses: list[str], frames: int, code: ExitCode) -> None:
    rows = [JobRow(str(i), JobStatus(s), frames, 0.0, "", None) for i, s in enumerate(statuses)]
    assert batch_exit_code(rows) is code


def test_a_stamped_job_is_skipped_until_its_input_or_params_change(tmp_path: Path) -> None:
    source = tmp_path / "in.txt"
    source.write_text("x")
    out = tmp_path / "out"
    job = stamped_job("count", source, _count, (5,), out, {"k": 1})
    assert run_batch([job]).results[0].status is JobStatus.DONE
    stored = read_stamp(out / STAMP_NAME)
    assert stored is not None and stored.frames == 5 and stored.matches(job.stamp)  # type: ignore[arg-type]
    assert run_batch([job]).results[0].status is JobStatus.SKIPPED
    assert run_batch([job], force=True).results[0].status is JobStatus.DONE
    changed = stamped_job("count", source, _count, (5,), out, {"k": 2})
    assert run_batch([changed]).results[0].status is JobStatus.DONE
    source.write_text("longer")  # fingerprinted when the job is made
    assert run_batch([stamped_job("count", source, _count, (5,), out, {"k": 2})]).results[0].status is JobStatus.DONE


def test_a_failed_job_leaves_no_stamp(tmp_path: Path) -> None:
    out = tmp_path / "out"
    write_stamp(out / STAMP_NAME, OutputStamp("count", "0", "s", "f", "p"))
    job = stamped_job("count", tmp_path, _bad, (0,), out, None)
    assert run_batch([job]).results[0].status is JobStatus.FAILED
    assert not (out / STAMP_NAME).exists()
    (out / STAMP_NAME).write_text("{not json")
    assert read_stamp(out / STAMP_NAME) is None


def test_params_digest_is_stable_and_sensitive() -> None:
    a = SegmentOptions(FloorMethod.CLASSICAL, Params())
    assert params_digest(a) == params_digest(SegmentOptions(FloorMethod.CLASSICAL, Params()))
    assert params_digest(a) != params_digest(SegmentOptions(FloorMethod.S08, Params()))
    assert params_digest(np.eye(3)) != params_digest(np.eye(3) * 2)


def test_output_names_are_unique() -> None:
    paths = [Path("day1/run.mcap"), Path("day2/run.mcap"), Path("x/lab.mcap"), Path("imgs")]
    assert output_names(paths) == ["day1-run", "day2-run", "lab", "imgs"]
    assert output_names([Path("a/run.mcap"), Path("a/run.MCAP")]) == ["a-run", "a-run-2"]


def test_globs_expand_sorted_and_unmatched_patterns_stay(tmp_path: Path) -> None:
    for name in ("b.mcap", "a.mcap", "c.txt"):
        (tmp_path / name).write_text("")
    got = expand_inputs([str(tmp_path / "*.mcap"), tmp_path / "a.mcap", str(tmp_path / "z*.mcap")])
    assert got == [tmp_path / "a.mcap", tmp_path / "b.mcap", tmp_path / "z*.mcap"]


def test_jobs_pickle_and_the_local_pool_runs_them(tmp_path: Path) -> None:
    good = write_session(tmp_path / "good.mcap", make_frames(4))
    jobs = [Job(str(p), _info_job, (p, None)) for p in (good, tmp_path / "missing.mcap")]
    assert pickle.loads(pickle.dumps(jobs[0])).source == str(good)
    assert isinstance(executor_for(1), SerialExecutor) and isinstance(executor_for(3), LocalPoolExecutor)
    results = {r.source: r for r in LocalPoolExecutor(2).map_unordered(jobs)}
    assert results[str(good)].status is JobStatus.DONE and results[str(good)].frames == 4
    assert results[str(good)].value.image_topic == "/camera/image/compressed"
    missing = results[str(tmp_path / "missing.mcap")]
    assert missing.status is JobStatus.FAILED and "missing.mcap" in missing.reason
    assert run_job(jobs[0]).frames == 4
