"""The batch executor interface: jobs, their results, and where they run.

::

    inputs (paths, globs) --expand--> [Job, Job, ...] --skip stamped--> Executor.map_unordered
                                                                          |  SerialExecutor (jobs=1)
                                                                          |  LocalPoolExecutor(jobs=N)
                                                                          |  (a Dask or Ray adapter)
                                                                          v
                                      BatchReport (input order) <-- JobResult, as each finishes

A :class:`Job` is picklable data: a module-level function, its arguments, its output folder and
the stamp to write there once it succeeds. :func:`run_job` runs one job anywhere (in process, in
a pool worker, on a cluster worker) and never raises for a bad input: the failure and its reason
come back in the :class:`JobResult`. An executor is anything with ``map_unordered(jobs)``; this
module has the two local ones, and the README shows a ten-line Dask or Ray one. Skipping and
the report: :mod:`imgnav.api.batch_runner`.
"""

from __future__ import annotations

import dataclasses
import enum
import multiprocessing
import os
import time
import traceback
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import Future, ProcessPoolExecutor, as_completed
from contextlib import contextmanager
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from imgnav.adapters.batch_files import STAMP_NAME, OutputStamp, remove_stamp, write_stamp
from imgnav.errors import ImgnavError

_THREAD_VARS = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS")


class JobStatus(enum.StrEnum):
    DONE = "done"
    SKIPPED = "skipped"  # its output is stamped with the same input, parameters and version
    FAILED = "failed"


@dataclass(frozen=True, slots=True)
class JobOutput:
    """What a job function returns: frames processed, one line per failure, and its report."""

    frames: int
    failures: tuple[str, ...] = ()
    value: Any = None


@dataclass(frozen=True, slots=True)
class Job:
    """One input's work: ``fn(*args)`` (``fn`` module-level, so the job pickles)."""

    source: str  # the input as the user named it
    fn: Callable[..., JobOutput]
    args: tuple[Any, ...] = ()
    output: Path | None = None  # the job's output folder; its stamp goes there
    stamp: OutputStamp | None = None  # written to output/STAMP_NAME when the job succeeds
    cost: float = 0.0  # relative size (the input's bytes): the biggest jobs are started first


@dataclass(frozen=True, slots=True)
class JobResult:
    """How one job ended."""

    source: str
    status: JobStatus
    frames: int = 0
    seconds: float = 0.0
    reason: str = ""  # why it failed (or was skipped), one line
    messages: tuple[str, ...] = ()  # every failure line
    value: Any = None  # the job's report (None when skipped or when it raised)
    output: Path | None = None
    error: ImgnavError | None = None  # the error it raised, if it raised one
    bug: bool = False  # it raised something that is not an ImgnavError
    detail: str = ""  # the traceback of a bug


class Executor(Protocol):
    """Runs jobs and yields their results as they finish (any order)."""

    def map_unordered(self, jobs: Iterable[Job]) -> Iterator[JobResult]: ...


def _named(source: str, message: str) -> str:
    return message if source in message or Path(source).name in message else f"{source}: {message}"


def run_job(job: Job) -> JobResult:
    """Run one job; a bad input becomes a failed result with its reason, never an exception."""
    start = time.perf_counter()
    stamp_path = job.output / STAMP_NAME if job.output is not None and job.stamp is not None else None
    try:
        if stamp_path is not None:
            remove_stamp(stamp_path)  # the output is about to change: it is not "finished" any more
        out = job.fn(*job.args)
    except ImgnavError as err:
        line = _named(job.source, str(err))
        return JobResult(job.source, JobStatus.FAILED, 0, time.perf_counter() - start, line, (line,),
                         output=job.output, error=err)  # fmt: skip
    except Exception as err:  # noqa: BLE001 - one input's bug must not stop the batch; it is reported as one
        line = f"{job.source}: internal error: {type(err).__name__}: {err} (a bug)"
        return JobResult(job.source, JobStatus.FAILED, 0, time.perf_counter() - start, line,
                         (line,), output=job.output, bug=True, detail=traceback.format_exc())  # fmt: skip
    seconds = time.perf_counter() - start
    if out.failures:
        more = f" (and {len(out.failures) - 1} more)" if len(out.failures) > 1 else ""
        return JobResult(job.source, JobStatus.FAILED, out.frames, seconds, out.failures[0] + more, out.failures,
                         out.value, job.output)  # fmt: skip
    if stamp_path is not None and job.stamp is not None:
        write_stamp(stamp_path, dataclasses.replace(job.stamp, frames=out.frames))  # last: the output is complete
    return JobResult(job.source, JobStatus.DONE, out.frames, seconds, "", (), out.value, job.output)


class SerialExecutor:
    """Runs the jobs one after the other in this process (``--jobs 1``)."""

    def map_unordered(self, jobs: Iterable[Job]) -> Iterator[JobResult]:
        for job in jobs:
            yield run_job(job)


def init_worker() -> None:
    """Make a worker process single-threaded (the pool is the parallelism): OpenCV, BLAS, OpenMP."""
    for name in _THREAD_VARS:
        os.environ[name] = "1"
    import cv2  # here, not at the top: a scheduler can import this module without OpenCV's start-up

    cv2.setNumThreads(1)


@contextmanager
def _single_threaded_environment() -> Iterator[None]:
    # spawned workers import numpy before any initializer runs: BLAS reads these at import
    saved = {name: os.environ.get(name) for name in _THREAD_VARS}
    os.environ.update(dict.fromkeys(_THREAD_VARS, "1"))
    try:
        yield
    finally:
        for name, value in saved.items():
            if value is None:
                os.environ.pop(name, None)
            else:
                os.environ[name] = value


def _result_of(future: Future[JobResult], job: Job) -> JobResult:
    try:
        return future.result()
    except Exception as err:  # noqa: BLE001 - a worker that died or a result that did not pickle
        line = f"{job.source}: the worker failed: {type(err).__name__}: {err}"
        return JobResult(job.source, JobStatus.FAILED, reason=line, messages=(line,), output=job.output, bug=True)


class LocalPoolExecutor:
    """Runs the jobs on ``jobs`` worker processes of this machine (spawned, single-threaded each)."""

    def __init__(self, jobs: int) -> None:
        if jobs < 1:
            msg = f"--jobs must be at least 1, got {jobs}"
            raise ImgnavError(msg)
        self.jobs = jobs

    def map_unordered(self, jobs: Iterable[Job]) -> Iterator[JobResult]:
        todo = list(jobs)
        if len(todo) <= 1:  # no pool for one job: its workers' start-up would only add time
            yield from SerialExecutor().map_unordered(todo)
            return
        context = multiprocessing.get_context("spawn")  # no forked copies of threads, locks or open files
        with _single_threaded_environment():
            pool = ProcessPoolExecutor(min(self.jobs, len(todo)), mp_context=context, initializer=init_worker)
            futures = {pool.submit(run_job, job): job for job in todo}  # every worker starts here
        try:
            for future in as_completed(futures):
                yield _result_of(future, futures[future])
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=True)


def executor_for(jobs: int) -> Executor:
    """The default executor for ``--jobs N``: in process for 1, a local process pool above."""
    return SerialExecutor() if jobs == 1 else LocalPoolExecutor(jobs)


__all__ = ["Executor", "Job", "JobOutput", "JobResult", "JobStatus", "LocalPoolExecutor", "SerialExecutor",
           "executor_for", "init_worker", "run_job"]  # fmt: skip
