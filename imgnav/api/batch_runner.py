"""A batch run: skip what is finished, run the rest on an executor, report in input order.

:func:`stamped_job` makes a job whose output folder gets a stamp of its input, options and the
tool version; :func:`run_batch` skips the jobs whose stamp still matches, runs the others on an
:class:`~imgnav.api.batch.Executor` and returns a :class:`BatchReport`.
"""

from __future__ import annotations

import dataclasses
import enum
import hashlib
import json
import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from imgnav import __version__
from imgnav.adapters.batch_files import STAMP_NAME, OutputStamp, input_bytes, input_fingerprint, read_stamp
from imgnav.api.batch import Executor, Job, JobOutput, JobResult, JobStatus, SerialExecutor
from imgnav.errors import ExitCode, ImgnavError

Progress = Callable[[int, int], None]  # (jobs finished or skipped, jobs in all)


@dataclass(frozen=True, slots=True)
class JobRow:
    """One line of the batch summary (what ``--json`` lists under ``jobs``)."""

    source: str
    status: JobStatus
    frames: int
    seconds: float
    reason: str
    output: Path | None


@dataclass(frozen=True, slots=True)
class BatchReport:
    """Every job's result, in input order."""

    results: tuple[JobResult, ...]

    def count(self, status: JobStatus) -> int:
        return sum(r.status is status for r in self.results)

    def rows(self) -> tuple[JobRow, ...]:
        return tuple(JobRow(r.source, r.status, r.frames, round(r.seconds, 3), r.reason, r.output)
                     for r in self.results)  # fmt: skip

    @property
    def exit_code(self) -> ExitCode:
        """0 all done or skipped; 3 some failed but something was produced; 1 nothing; 70 a bug."""
        return batch_exit_code(self.rows(), any(r.bug for r in self.results))


def batch_exit_code(rows: Sequence[JobRow], bug: bool = False) -> ExitCode:
    """The exit code of a batch (see :attr:`BatchReport.exit_code`)."""
    if bug:
        return ExitCode.BUG
    if all(r.status is not JobStatus.FAILED for r in rows):
        return ExitCode.OK
    produced = any(r.status is not JobStatus.FAILED or r.frames > 0 for r in rows)
    return ExitCode.PARTIAL if produced else ExitCode.BAD_INPUT



def _canonical(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _canonical(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, enum.Enum):
        return _canonical(value.value)
    if isinstance(value, dict):
        return {str(k): _canonical(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_canonical(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    if hasattr(value, "tolist"):  # numpy arrays and scalars
        return _canonical(value.tolist())
    if isinstance(value, float) and not math.isfinite(value):
        return repr(value)
    return value


def params_digest(value: Any) -> str:
    """A stable digest of resolved options (dataclasses, enums, arrays, paths), for stamps."""
    text = json.dumps(_canonical(value), sort_keys=True, default=repr)
    return hashlib.sha256(text.encode()).hexdigest()[:20]


def stamped_job(command: str, path: Path, fn: Callable[..., JobOutput], args: tuple[Any, ...], output: Path,
                options: Any) -> Job:  # fmt: skip
    """A job whose output folder gets a stamp of its input, ``options`` and the tool version."""
    absolute = str(Path(path).absolute())  # the same log named from another folder is the same input
    stamp = OutputStamp(command, __version__, absolute, input_fingerprint(path), params_digest(options))
    return Job(str(path), fn, args, output, stamp, float(input_bytes(path)))


def output_names(paths: Sequence[Path]) -> list[str]:
    """One output folder name per input: its stem; stems that clash get their parent folder's name, then a number."""
    stems = [Path(p).stem or Path(p).name for p in paths]
    clashes = {n for n in stems if stems.count(n) > 1}
    names = [f"{Path(p).parent.name}-{n}" if n in clashes else n for p, n in zip(paths, stems, strict=True)]
    seen: dict[str, int] = {}
    unique = []
    for name in names:
        seen[name] = seen.get(name, 0) + 1
        unique.append(name if seen[name] == 1 else f"{name}-{seen[name]}")
    return unique


def _skipped(job: Job, force: bool) -> JobResult | None:
    if force or job.output is None or job.stamp is None:
        return None
    stored = read_stamp(job.output / STAMP_NAME)
    if stored is None or not stored.matches(job.stamp):
        return None
    return JobResult(job.source, JobStatus.SKIPPED, stored.frames, 0.0, "finished before, input and parameters "
                     "unchanged", output=job.output)  # fmt: skip


def run_batch(jobs: Sequence[Job], executor: Executor | None = None, force: bool = False,
              on_progress: Progress | None = None) -> BatchReport:  # fmt: skip
    """Run every job not finished before (``force``: all), on ``executor`` (default: in process).

    Args:
        jobs: one per input, e.g. from ``segment_jobs``.
        executor: where the jobs run; :class:`SerialExecutor` when None.
        force: redo jobs whose output is stamped as finished.
        on_progress: called with (jobs finished or skipped, all jobs) after each.

    Returns:
        Every job's result in the order of ``jobs``.
    """
    results: dict[int, JobResult] = {}
    todo: list[Job] = []
    for index, job in enumerate(jobs):
        skipped = _skipped(job, force)
        if skipped is None:
            todo.append(job)
        else:
            results[index] = skipped
    if on_progress is not None:
        on_progress(len(results), len(jobs))
    todo.sort(key=lambda job: -job.cost)  # longest first: the last job to finish is a short one
    by_source = {job.source: i for i, job in enumerate(jobs)}
    if len(by_source) != len(jobs):
        msg = "every job of a batch needs its own source (the same input is named twice)"
        raise ImgnavError(msg)
    for result in (executor or SerialExecutor()).map_unordered(todo):
        results[by_source[result.source]] = result
        if on_progress is not None:
            on_progress(len(results), len(jobs))
    return BatchReport(tuple(results[i] for i in range(len(jobs))))


__all__ = ["BatchReport", "JobRow", "Progress", "batch_exit_code", "output_names", "params_digest", "run_batch",
           "stamped_job"]  # fmt: skip
