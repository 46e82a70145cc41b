"""``segment`` and ``horizons`` over many inputs: one job per input, into OUT/<input-stem>/.

Each job is :func:`~imgnav.api.perception.segment_inputs` (or ``horizons_inputs``) on one input,
run by an :class:`~imgnav.api.batch.Executor`; a job whose output folder is stamped as finished
from the same input, parameters and version is skipped.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from imgnav.adapters.batch_files import expand_inputs
from imgnav.adapters.frame_sources import InputFailure
from imgnav.api.batch import Executor, JobOutput
from imgnav.api.batch_runner import BatchReport, Progress, output_names, run_batch, stamped_job
from imgnav.api.perception import (
    HorizonOptions,
    HorizonReport,
    SegmentOptions,
    SegmentReport,
    horizons_inputs,
    segment_inputs,
)


def _segment_one(path: Path, folder: Path, options: SegmentOptions) -> JobOutput:
    report = segment_inputs([path], folder, options)
    return JobOutput(len(report.frames), tuple(f.message for f in report.failures), report)


def _horizons_one(path: Path, folder: Path, options: HorizonOptions) -> JobOutput:
    report = horizons_inputs([path], folder, options)
    frames = sum(len(stop.frame_ids) for stop in report.stops)
    return JobOutput(frames, tuple(f.message for f in report.failures), report)


def _job_folders(inputs: list[Path], output: Path) -> list[tuple[Path, Path]]:
    paths = expand_inputs(inputs)
    return [(path, Path(output) / name) for path, name in zip(paths, output_names(paths), strict=True)]


def _results_mcap(requested: Path | None, folder: Path, several: bool) -> Path | None:
    # one MCAP per job (jobs run in parallel): with several inputs, OUT/<input-stem>/<its name>
    return None if requested is None else (folder / Path(requested).name if several else Path(requested))


def _failures(batch: BatchReport) -> tuple[InputFailure, ...]:
    return tuple(InputFailure(r.source, line) for r in batch.results for line in r.messages)


def segment_batch(inputs: list[Path], output: Path, options: SegmentOptions | None = None,
                  executor: Executor | None = None, force: bool = False,
                  on_progress: Progress | None = None) -> SegmentReport:  # fmt: skip
    """Segment every input (paths or glob patterns) as one job each, into OUT/<input-stem>/.

    Args:
        inputs: MCAP sessions, folders of images and image files; globs are expanded.
        output: the batch's folder; each input's masks and overlays go to OUT/<input-stem>/.
        options: as for :func:`segment_inputs`; with several inputs ``results_mcap`` names a
            file in each input's folder.
        executor: where the jobs run (default: in process).
        force: redo outputs already finished from the same input and parameters.
        on_progress: (jobs finished or skipped, all jobs) after each.

    Returns:
        Every frame of the jobs that ran, every failure, one row per input and the exit code.
    """
    opts = options or SegmentOptions()
    pairs = _job_folders(inputs, output)
    jobs = []
    for path, folder in pairs:
        job_opts = replace(opts, results_mcap=_results_mcap(opts.results_mcap, folder, len(pairs) > 1))
        jobs.append(stamped_job("segment", path, _segment_one, (path, folder, job_opts), folder, job_opts))
    batch = run_batch(jobs, executor, force, on_progress)
    frames = tuple(f for r in batch.results if r.value is not None for f in r.value.frames)
    return SegmentReport(Path(output), frames, _failures(batch), str(opts.method), opts.params, batch.rows(),
                         batch.exit_code)  # fmt: skip


def horizons_batch(inputs: list[Path], output: Path, options: HorizonOptions | None = None,
                   executor: Executor | None = None, force: bool = False,
                   on_progress: Progress | None = None) -> HorizonReport:  # fmt: skip
    """Polar plots and frontiers of every input as one job each, into OUT/<input-stem>/polar/.

    Arguments as for :func:`segment_batch`; stops are numbered per input.
    """
    opts = options or HorizonOptions()
    pairs = _job_folders(inputs, output)
    jobs = []
    for path, folder in pairs:
        mcap = _results_mcap(opts.segment.results_mcap, folder, len(pairs) > 1)
        job_opts = replace(opts, segment=replace(opts.segment, results_mcap=mcap))
        jobs.append(stamped_job("horizons", path, _horizons_one, (path, folder, job_opts), folder, job_opts))
    batch = run_batch(jobs, executor, force, on_progress)
    stops = tuple(s for r in batch.results if r.value is not None for s in r.value.stops)
    return HorizonReport(Path(output), stops, _failures(batch), opts.segment.params, batch.rows(), batch.exit_code)


__all__ = ["horizons_batch", "segment_batch"]
