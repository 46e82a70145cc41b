"""``imgnav localise`` and ``imgnav plan``: where is this image on the map, and how to get from here to there."""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from imgnav.adapters.frame_sources import InputFailure, SourcedFrame, iter_inputs
from imgnav.adapters.image_files import write_image
from imgnav.adapters.map_store import load_index, load_map
from imgnav.adapters.mcap import open_session
from imgnav.adapters.pose_table import read_truth_list
from imgnav.api.batch_runner import JobRow
from imgnav.errors import ExitCode, InputError, LocalisationError, MappingError
from imgnav.graph.draw import draw_map
from imgnav.graph.model import Features, MapGraph
from imgnav.graph.plan import Planner, Route, station_nodes
from imgnav.localise.draw import draw_match, stored_image
from imgnav.localise.localiser import Candidate, Localisation, Localiser, verified_score
from imgnav.localise.sequence import hmm_nodes
from imgnav.params import Params
from imgnav.session import Pose2D

OnFrame = Callable[[str], None]
PANORAMA_MAX_TILT_RAD = math.radians(1.0)  # session frames tilted more than this are floor views, not queries


@dataclass(frozen=True, slots=True)
class LocaliseOptions:
    """How ``localise`` runs."""

    top_k: int = 5
    sequence: bool = False  # HMM over the query sequence ([S08]/[M07] have none; SeqSLAM-like)
    causal: bool = False  # with ``sequence``: only past queries (live use)
    panorama: bool = False  # localise each stop's views together (rotation-consistent)
    params: Params = field(default_factory=Params)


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


@dataclass(slots=True)
class _Query:
    item: SourcedFrame
    features: Features
    result: Localisation | None = None
    latency_ms: float = 0.0


def open_localiser(map_path: Path, params: Params | None = None) -> Localiser:
    """The map and its index, ready to answer queries.

    Raises:
        MappingError: the map cannot be read or has no index.
    """
    graph = load_map(map_path)
    return Localiser(graph, load_index(map_path), params or Params())


def _queries(loc: Localiser, inputs: list[Path], failures: list[InputFailure], on_frame: OnFrame | None
             ) -> Iterator[_Query]:  # fmt: skip
    for item in iter_inputs(inputs):
        if isinstance(item, InputFailure):
            failures.append(item)
            continue
        head = item.frame.head
        if item.is_session and head is not None and abs(head.tilt_rad) > PANORAMA_MAX_TILT_RAD:
            continue  # a floor view: the map holds zero-tilt panoramas ([S08] II-C)
        if on_frame is not None:
            on_frame(item.frame.frame_id)
        yield _Query(item, loc.features(item.frame.image))


def _stops(queries: list[_Query]) -> list[list[_Query]]:
    out: list[list[_Query]] = []
    for q in queries:
        f, last = q.item.frame, out[-1][-1].item if out else None
        same = last is not None and last.source == q.item.source and f.odom is not None and last.frame.odom == f.odom
        if same:
            out[-1].append(q)
        else:
            out.append([q])
    return out


def _localise(loc: Localiser, inputs: list[Path], opts: LocaliseOptions, on_frame: OnFrame | None
              ) -> tuple[list[_Query], list[InputFailure]]:  # fmt: skip
    failures: list[InputFailure] = []
    queries = []
    for q in _queries(loc, inputs, failures, on_frame):
        if len(q.features) == 0:
            fid = q.item.frame.frame_id
            failures.append(InputFailure(fid, f"{fid}: the query image has no SIFT features (blank, dark or too "
                                         "small); use another image"))  # fmt: skip
        else:
            queries.append(q)
    if opts.panorama:
        _run_panoramas(loc, queries, opts)
    else:
        for q in queries:
            t0 = time.perf_counter()
            q.result = loc.localise(q.item.frame.frame_id, q.features, opts.top_k)
            q.latency_ms = (time.perf_counter() - t0) * 1e3
    if opts.sequence:
        _run_sequence(loc, queries, opts)
    return queries, failures


def _mode(opts: LocaliseOptions) -> str:
    seq = " + sequence" + (" (causal)" if opts.causal else "") if opts.sequence else ""
    return ("panorama" if opts.panorama else "image") + seq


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
    ``truth_list`` (CSV ``query,node``, node an id or a stored frame id) when the nodes agree.
    """
    opts = options or LocaliseOptions()
    loc = open_localiser(map_path, opts.params)
    queries, failures = _localise(loc, [query_run], opts, on_frame)
    if truth_list is not None:
        wanted = read_truth_list(truth_list)
        def ok(q: _Query, c: Candidate) -> bool:
            node = _truth_node(wanted.get(q.item.frame.frame_id), loc.graph)
            return node is not None and c.node == node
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
    criterion = (f"node as in {truth_list.name}" if truth_list is not None
                 else f"within {radius_m:g} m and {heading_deg:g} deg of the query's true pose")  # fmt: skip
    return LocaliseEval(map_path, n, _mode(opts), sum(first) / n if n else math.nan, sum(top) / n if n else math.nan,
                        average_precision(scores, first), sum(bool(q.result and q.result.localised) for q in queries),
                        float(np.median([q.latency_ms for q in queries])) if n else math.nan, criterion,
                        tuple(failures))  # fmt: skip


def _truth_node(value: str | None, graph: MapGraph) -> int | None:
    if value is None:
        return None
    if value.isdigit():
        return int(value)
    found = graph.find_frame(value)
    return found[0] if found else None


def _run_panoramas(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> None:
    for stop in _stops(queries):
        t0 = time.perf_counter()
        views = [(q.item.frame.frame_id, q.item.frame.head.pan_rad if q.item.frame.head else 0.0, q.features)
                 for q in stop]  # fmt: skip
        results = loc.localise_panorama(views, opts.top_k)
        per = (time.perf_counter() - t0) * 1e3 / len(stop)
        for q, r in zip(stop, results, strict=True):
            q.result, q.latency_ms = r, per


def _run_sequence(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> None:
    """Re-decide each query's node with the HMM; its stored image is then that node's best match."""
    scores = []
    for q in queries:
        assert q.result is not None
        by_node: dict[int, float] = {}
        for c in q.result.candidates:
            by_node[c.node] = max(by_node.get(c.node, 0.0), float(c.score))
        scores.append(by_node)
    nodes = hmm_nodes(scores, loc.graph, opts.params.localise, opts.causal)
    for q, node in zip(queries, nodes, strict=True):
        assert q.result is not None
        t0 = time.perf_counter()
        mine = [c for c in q.result.candidates if c.node == node]
        if not mine:  # the HMM chose a node the shortlist missed: match its views now
            for j, view in enumerate(loc.graph.nodes[node].views):
                matches, score, _ = verified_score(q.features, view.features, loc.params)
                mine.append(Candidate(node, j, view.frame_id, 0.0, matches, score))
        best = max(mine, key=lambda c: (c.score, c.similarity))
        others = tuple(c for c in q.result.candidates if c is not best)
        q.result = Localisation(q.result.query, best.score >= loc.params.localise.min_score, best,
                                (best, *others)[: opts.top_k], q.result.keypoints)  # fmt: skip
        q.latency_ms += (time.perf_counter() - t0) * 1e3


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


# --- planning ---------------------------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class PlanReport:
    """``plan``: the route, its waypoints' frame ids, and how the ends were found."""

    map_path: Path
    route: Route
    frame_ids: tuple[tuple[str, ...], ...]  # per waypoint, its stored images
    start: str  # how the start was given (node, image -> node)
    goal: str
    picture: Path | None
    seconds: float


def _resolve(end: str, loc: Localiser | None, graph: MapGraph, map_path: Path, params: Params) -> tuple[list[int], str]:
    """Node ids for NODE, IMAGE (localised first) or ``station``."""
    if end == "station":
        return station_nodes(graph), "station"
    if end.lstrip("-").isdigit():
        node = int(end)
        if not 0 <= node < len(graph.nodes):
            msg = f"the map has nodes 0..{len(graph.nodes) - 1}; there is no node {node}"
            raise MappingError(msg)
        return [node], f"node {node}"
    found = graph.find_frame(end)
    if found is not None:
        return [found[0]], f"stored image {end} (node {found[0]})"
    path = Path(end)
    if not path.exists():
        msg = f"'{end}' is neither a node id, a stored frame id, 'station' nor an image file"
        raise MappingError(msg)
    localiser = loc or Localiser(graph, load_index(map_path), params)
    frame = next(iter(f for f in iter_inputs([path]) if isinstance(f, SourcedFrame)), None)
    if frame is None:
        msg = f"{path}: not a readable image"
        raise LocalisationError(msg)
    result = localiser.localise(str(path), localiser.features(frame.frame.image))
    if not result.localised or result.best is None:
        score = result.best.score if result.best else 0
        msg = (f"{path.name} is not localised on the map (best score {score} < "
               f"{params.localise.min_score}); use an image taken in the mapped place")  # fmt: skip
        raise LocalisationError(msg)
    return [result.best.node], f"image {path.name} -> node {result.best.node} ({result.best.score} verified)"


def plan_route(map_path: Path, start: str, goal: str, weights: str = "s08", params: Params | None = None,
               png: Path | None = None) -> PlanReport:  # fmt: skip
    """Dijkstra over the map's edge weights from a node or image to a node, image or the station.

    Raises:
        NoRouteError: no route (different components, no station).
        MappingError, LocalisationError: an end cannot be found on the map.
    """
    p = params or Params()
    graph = load_map(map_path)
    t0 = time.perf_counter()
    sources, start_text = _resolve(start, None, graph, map_path, p)
    targets, goal_text = _resolve(goal, None, graph, map_path, p)
    route = Planner(graph, weights).route(sources[0], targets)
    seconds = time.perf_counter() - t0
    frame_ids = tuple(tuple(v.frame_id for v in graph.nodes[n].views) for n in route.nodes)
    picture = write_image(png, draw_map(graph, route=list(route.nodes))) if png is not None else None
    return PlanReport(map_path, route, frame_ids, start_text, goal_text, picture, seconds)


__all__ = ["LocaliseEval", "LocaliseOptions", "LocaliseReport", "PlanReport", "QueryAnswer", "average_precision",
           "eval_localise", "localise_inputs", "localise_with", "open_localiser", "plan_route"]  # fmt: skip

