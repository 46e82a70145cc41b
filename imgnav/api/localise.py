"""``imgnav localise`` and ``imgnav plan``: where is this image on the map, and how to get from here to there.

This module holds the ``localise`` command's answers and report (one :class:`QueryAnswer` a query,
match pictures on request) and its entry points :func:`localise_inputs` and :func:`localise_with`;
it re-exports the rest, so callers import everything from here: the options and the query running
from :mod:`imgnav.api.localise_run`, ``eval localise`` from :mod:`imgnav.api.localise_eval` and
``plan`` from :mod:`imgnav.api.localise_plan`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import write_image
from imgnav.api.batch_runner import JobRow
from imgnav.api.localise_eval import LocaliseEval, average_precision, eval_localise
from imgnav.api.localise_plan import PlanReport, plan_route
from imgnav.api.localise_run import (
    PANORAMA_MAX_TILT_RAD,
    LocaliseOptions,
    OnFrame,
    _localise,
    _mode,
    _Query,
    open_localiser,
)
from imgnav.errors import ExitCode
from imgnav.graph.model import MapGraph
from imgnav.localise.draw import draw_match, stored_image
from imgnav.localise.localiser import Candidate, Localiser, verified_score
from imgnav.params import Params


@dataclass(frozen=True, slots=True)
class QueryAnswer:
    """One query's answer."""

    query: str
    source: str
    localised: bool
    node: int | None
    frame_id: str | None  # the best stored image
    score: int  # verified matches with it
    matches: int
    similarity: float
    candidates: tuple[Candidate, ...]
    latency_ms: float  # after feature extraction


@dataclass(frozen=True, slots=True)
class LocaliseReport:
    map_path: Path
    answers: tuple[QueryAnswer, ...]
    failures: tuple[InputFailure, ...]
    pictures: tuple[Path, ...]
    mode: str
    jobs: tuple[JobRow, ...] = ()  # several inputs (``localise_batch``): one row per input
    exit_code: ExitCode = ExitCode.OK  # 3 some queries failed but others were answered, 1 none answered

    @property
    def median_latency_ms(self) -> float:
        return float(np.median([a.latency_ms for a in self.answers])) if self.answers else math.nan


def localise_inputs(map_path: Path, inputs: list[Path], options: LocaliseOptions | None = None,
                    png_dir: Path | None = None, on_frame: OnFrame | None = None) -> LocaliseReport:  # fmt: skip
    """Localise every query image of the inputs (images, folders, MCAP sessions) against a map.

    In a session only the zero-tilt frames are queries (the map holds zero-tilt panoramas).
    """
    opts = options or LocaliseOptions()
    return localise_with(open_localiser(map_path, opts.params), map_path, inputs, opts, png_dir, on_frame)


def localise_with(loc: Localiser, map_path: Path, inputs: list[Path], options: LocaliseOptions,
                  png_dir: Path | None = None, on_frame: OnFrame | None = None) -> LocaliseReport:  # fmt: skip
    """:func:`localise_inputs` with the map already open (``loc``, read from ``map_path``)."""
    queries, failures = _localise(loc, inputs, options, on_frame)
    answers = tuple(_answer(q) for q in queries)
    pictures = _pictures(loc.graph, queries, png_dir, options.params) if png_dir is not None else ()
    code = ExitCode.OK if not failures else ExitCode.PARTIAL if answers else ExitCode.BAD_INPUT
    return LocaliseReport(map_path, answers, tuple(failures), pictures, _mode(options), exit_code=code)


def _answer(q: _Query) -> QueryAnswer:
    r = q.result
    assert r is not None
    b = r.best
    return QueryAnswer(q.item.frame.frame_id, q.item.source, r.localised, b.node if b and r.localised else None,
                       b.frame_id if b else None, b.score if b else 0, b.matches if b else 0,
                       b.similarity if b else 0.0, r.candidates, q.latency_ms)  # fmt: skip


def _pictures(graph: MapGraph, queries: list[_Query], out: Path, params: Params) -> tuple[Path, ...]:
    paths = []
    for q in queries:
        r = q.result
        if r is None or r.best is None:
            continue
        view = graph.nodes[r.best.node].views[r.best.view]
        stored = stored_image(view)
        _m, _s, pairs = verified_score(q.features, view.features, params)
        label = f"{q.item.frame.frame_id} -> node {r.best.node} ({view.frame_id}): {r.best.score} verified" + (
            "" if r.localised else " - not localised")
        picture = draw_match(q.item.frame.image, stored, q.features, view.features, pairs, label)
        paths.append(write_image(out / f"{q.item.frame.frame_id}.png", picture))
    return tuple(paths)


__all__ = ["LocaliseEval", "LocaliseOptions", "LocaliseReport", "PlanReport", "QueryAnswer", "average_precision",
           "eval_localise", "localise_inputs", "localise_with", "open_localiser", "plan_route",
           "OnFrame", "PANORAMA_MAX_TILT_RAD"]  # fmt: skip
