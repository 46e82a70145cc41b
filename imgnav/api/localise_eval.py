"""``eval localise``: localisation of a query run or image folder scored against ground truth.

Holds :class:`LocaliseEval` (recall@1 and @5, the area under the precision-recall curve, latency),
:func:`eval_localise` and what it needs: the ground-truth poses of the map's stored views (from its
source sessions), the pose and heading test of an answer, a truth list's node, and
:func:`average_precision`. The queries are answered as ``localise`` answers them
(:mod:`imgnav.api.localise_run`).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.mcap import open_session
from imgnav.adapters.pose_table import read_truth_list
from imgnav.api.localise_run import LocaliseOptions, OnFrame, _localise, _mode, _Query, open_localiser
from imgnav.errors import InputError
from imgnav.graph.model import MapGraph
from imgnav.localise.localiser import Candidate
from imgnav.session import Pose2D


@dataclass(frozen=True, slots=True)
class LocaliseEval:
    """``eval localise``: recall@1 and @5, the area under the precision-recall curve, latency."""

    map_path: Path
    queries: int
    mode: str
    recall_at_1: float
    recall_at_5: float
    pr_auc: float  # average precision over queries ranked by their best score
    localised: int  # answers above the score threshold
    median_latency_ms: float
    criterion: str
    failures: tuple[InputFailure, ...]


def _map_truth(graph: MapGraph, map_truth: Path | None) -> dict[tuple[int, int], tuple[Pose2D, float]]:
    """Ground-truth camera poses of the stored views, from the map's source sessions (or ``map_truth``)."""
    sources = [map_truth] * len(graph.sources) if map_truth is not None else [Path(s) for s in graph.sources]
    out: dict[tuple[int, int], tuple[Pose2D, float]] = {}
    for index, source in enumerate(sources):
        if not source.exists():
            msg = f"the map's source session {source} is not there; pass --map-truth RUN.mcap (the run it came from)"
            raise InputError(msg)
        views = [(n.node_id, j, v) for n in graph.nodes if n.source == index for j, v in enumerate(n.views)]
        truths = open_session(source).truth_at([v.stamp_ns for _n, _j, v in views])
        for (n, j, v), t in zip(views, truths, strict=True):
            if t is not None:
                out[(n, j)] = (t, v.pan_rad)
    if not out:
        msg = "the map's source sessions have no ground-truth poses; pass --map-truth RUN.mcap from a simulator run"
        raise InputError(msg)
    return out


def _correct(c: Candidate, truth: tuple[Pose2D, float] | None, stored: dict[tuple[int, int], tuple[Pose2D, float]],
             radius_m: float, heading_rad: float) -> bool:  # fmt: skip
    if truth is None or (c.node, c.view) not in stored:
        return False
    (qp, qpan), (sp_, span) = truth, stored[(c.node, c.view)]
    d = math.hypot(qp.x_m - sp_.x_m, qp.y_m - sp_.y_m)
    h = abs(math.remainder((qp.yaw_rad + qpan) - (sp_.yaw_rad + span), 2.0 * math.pi))
    return d <= radius_m and h <= heading_rad


def average_precision(scores: list[float], correct: list[bool]) -> float:
    """Area under the precision-recall curve of answers ranked by score (recall over all queries)."""
    if not scores:
        return math.nan
    order = np.argsort(-np.asarray(scores), kind="stable")
    hits = np.asarray(correct, dtype=np.float64)[order]
    precision = np.cumsum(hits) / np.arange(1, len(hits) + 1)
    return float((precision * hits).sum() / len(hits))


def eval_localise(map_path: Path, query_run: Path, options: LocaliseOptions | None = None,
                  map_truth: Path | None = None, truth_list: Path | None = None, radius_m: float = 1.0,
                  heading_deg: float = 45.0, on_frame: OnFrame | None = None) -> LocaliseEval:  # fmt: skip
    """Score localisation of a query run (simulator truth) or an image folder (a truth list) against a map.

    With simulator ground truth a query is correct when its answer's stored view lies within
    ``radius_m`` and ``heading_deg`` (camera heading, yaw + pan) of the query's true pose; with
    ``truth_list`` (CSV ``query,positives``, the stored frame ids or node ids that count, or ``query,node``)
    when the answer is one of the query's positives.
    """
    opts = options or LocaliseOptions()
    loc = open_localiser(map_path, opts.params)
    queries, failures = _localise(loc, [query_run], opts, on_frame)
    if truth_list is not None:
        wanted = _positives(read_truth_list(truth_list), loc.graph, truth_list)
        def ok(q: _Query, c: Candidate) -> bool:
            good = wanted.get(q.item.frame.frame_id, ())
            return (c.node, c.view) in good or (c.node, None) in good
    else:
        stored = _map_truth(loc.graph, map_truth)
        heading = math.radians(heading_deg)
        def ok(q: _Query, c: Candidate) -> bool:
            f = q.item.frame
            t = (f.truth.pose, f.head.pan_rad if f.head else 0.0) if f.truth and f.truth.pose else None
            return _correct(c, t, stored, radius_m, heading)
    first, top, scores = [], [], []
    for q in queries:
        assert q.result is not None
        best = q.result.best
        first.append(best is not None and ok(q, best))
        top.append(any(ok(q, c) for c in q.result.candidates[:5]))
        scores.append(float(best.score) if best else 0.0)
    n = len(queries)
    criterion = (f"a positive of {truth_list.name}" if truth_list is not None
                 else f"within {radius_m:g} m and {heading_deg:g} deg of the query's true pose")  # fmt: skip
    return LocaliseEval(map_path, n, _mode(opts), sum(first) / n if n else math.nan, sum(top) / n if n else math.nan,
                        average_precision(scores, first), sum(bool(q.result and q.result.localised) for q in queries),
                        float(np.median([q.latency_ms for q in queries])) if n else math.nan, criterion,
                        tuple(failures))  # fmt: skip


def _positives(listed: dict[str, tuple[str, ...]], graph: MapGraph, path: Path
               ) -> dict[str, set[tuple[int, int | None]]]:  # fmt: skip
    """Each query's positives as stored views (node, view) or whole nodes (node, None).

    Raises:
        InputError: a positive names no stored frame and no node of the map.
    """
    frames = {v.frame_id: (n.node_id, j) for n in graph.nodes for j, v in enumerate(n.views)}
    out: dict[str, set[tuple[int, int | None]]] = {}
    for query, positives in listed.items():
        good: set[tuple[int, int | None]] = set()
        for value in positives:
            if value in frames:
                good.add(frames[value])
            elif value.isdigit() and int(value) < len(graph.nodes):
                good.add((int(value), None))
            else:
                msg = (f"{path}: query {query!r} lists {value!r}, which is neither a stored frame nor a node of the "
                       f"map ({len(graph.nodes)} nodes); list the map's reference frame ids")  # fmt: skip
                raise InputError(msg)
        out[query] = good
    return out


__all__ = ["LocaliseEval", "average_precision", "eval_localise"]
