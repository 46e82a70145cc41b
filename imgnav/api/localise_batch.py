"""``localise MAP QUERIES...`` over several query inputs: one job per input (MCAP, folder or image).

Each job is :func:`~imgnav.api.localise.localise_with` on one input, run by an
:class:`~imgnav.api.batch.Executor`; a worker process reads the map and its index once, for every
job it runs. The answers come back in input order. There are no output stamps (``localise``
writes no results but its pictures), so every job runs.
"""

from __future__ import annotations

from functools import lru_cache
from pathlib import Path

from imgnav.adapters.batch_files import input_bytes, input_fingerprint
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.map_store import load_index, load_map, map_info
from imgnav.api.batch import Executor, Job, JobOutput
from imgnav.api.batch_runner import BatchReport, Progress, run_batch
from imgnav.api.localise import LocaliseOptions, LocaliseReport, localise_with
from imgnav.api.localise_run import _mode
from imgnav.localise.localiser import Localiser
from imgnav.params import Params


def runs_as_jobs(inputs: list[Path], options: LocaliseOptions) -> bool:
    """Whether the inputs are localised one job each: several of them, and no ``sequence``.

    ``sequence``'s HMM runs over the queries of all inputs in their order, so they stay one job.
    """
    return len(inputs) > 1 and not options.sequence


@lru_cache(maxsize=1)
def _localiser(map_path: Path, fingerprint: str, params: Params) -> Localiser:
    # one per process: a worker that runs several inputs' jobs reads the map once; a changed map
    # file (another fingerprint) is read again
    del fingerprint
    return Localiser(load_map(map_path), load_index(map_path), params)


def _localise_one(map_path: Path, path: Path, options: LocaliseOptions, png_dir: Path | None) -> JobOutput:
    """One input's job (module-level: it pickles): its answers, one line per failed query."""
    loc = _localiser(Path(map_path).absolute(), input_fingerprint(map_path), options.params)
    report = localise_with(loc, map_path, [path], options, png_dir)
    return JobOutput(len(report.answers), tuple(f.message for f in report.failures), report)


def _failures(batch: BatchReport) -> tuple[InputFailure, ...]:
    # a job that returned its report names each failed query; one that raised has only its lines
    return tuple(f for r in batch.results
                 for f in (r.value.failures if r.value is not None else [InputFailure(r.source, m) for m in r.messages])
                 )  # fmt: skip


def localise_batch(map_path: Path, inputs: list[Path], options: LocaliseOptions | None = None,
                   png_dir: Path | None = None, executor: Executor | None = None,
                   on_progress: Progress | None = None) -> LocaliseReport:  # fmt: skip
    """Localise the queries of every input against a map, one job per input.

    Args:
        map_path: a map from ``imgnav graph build`` (with its retrieval index).
        inputs: query images, folders of images and MCAP sessions (paths, globs already expanded).
        options: as for :func:`~imgnav.api.localise.localise_inputs`.
        png_dir: folder for the query|match pictures (None: none).
        executor: where the jobs run (default: in process).
        on_progress: (inputs finished, all inputs) after each.

    Returns:
        The answers and failures of every input in input order, one row per input, the exit code.

    Raises:
        MappingError: the map is missing, not HDF5 or not an imgnav map (checked once, up front).
    """
    opts = options or LocaliseOptions()
    map_info(map_path)  # attributes only: a wrong map is one error, not one per input
    jobs = [Job(str(path), _localise_one, (map_path, path, opts, png_dir), cost=float(input_bytes(path)))
            for path in inputs]  # fmt: skip
    try:
        batch = run_batch(jobs, executor, on_progress=on_progress)
    finally:
        _localiser.cache_clear()  # the serial executor's copy, in this process; the workers' went with them
    reports = [r.value for r in batch.results if r.value is not None]
    answers = tuple(a for report in reports for a in report.answers)
    pictures = tuple(p for report in reports for p in report.pictures)
    return LocaliseReport(map_path, answers, _failures(batch), pictures, _mode(opts), batch.rows(), batch.exit_code)


__all__ = ["localise_batch", "runs_as_jobs"]
