"""Localisation after feature extraction: the retrieval index against the papers' brute-force matching.

Rows (value: milliseconds, a fraction, seconds or MB; ratio: against the baseline row of its group):
- localise ms, Nk stored: the median per-query time of :meth:`Localiser.localise` given the
  query's precomputed features: its SIFT and the descriptors the index aggregates (the default
  dense grid RootSIFT, extracted like SIFT before the clock starts), so the time is the VLAD
  encoding, exact search and verification of the shortlist. At 1k stored
  images the baseline is brute force, [M07] Eq. 4 / [S08] II-D: :func:`verified_score` of the
  query against every stored image, best score wins, measured. At 10k the brute-force baseline
  is estimated from the 1k run's per-pair times, per query: its lab-teach pairs plus its
  distractor pairs scaled to the 10k map's distractor count (the synthesised copies verify
  their source's real features, so their pairs cost what their source's do). At 100k the
  baseline is the 20 ms budget. Targets: ratio <= 0.01 at 10k, <= 1 at 100k.
- localise recall@1: the fraction of queries whose top answer is a lab-teach view within 1 m
  (robot position) and 45 deg (robot yaw + head pan) of the query's ground truth; brute force
  at 1k is the baseline (target: the index's ratio >= 1 at every size).
- localise index: ``train_index`` time against building the lab-teach map; the 100k index's
  vectors against the SIFT descriptors brute force would hold for 100k images (estimated from
  the mean keypoint count).

The stored images: the lab-teach map (45 nodes x 8 views = 360 real views), then the zero-tilt
views of corridor-t and aibo-arena (688 real views with real SIFT, grouped 8 to a node), then
copies of those distractors' index vectors plus Gaussian noise, re-normalised to a cosine of
``COPY_COSINE`` with their source, each keyed to its source view so that verification runs on
real features. The vocabulary and PCA are trained once on the lab-teach views only; smaller
maps are prefixes of the 100k one. Queries: every ``QUERY_STEP``-th zero-tilt frame of
lab-query, the same set for every variant. A copy verifies exactly as its source does, so brute
force would answer the 10k and 100k maps as it answers the 1k one, while the index must keep the
true match in its shortlist among ~150 near-copies of each distractor: the synthesised maps are
harder for the index than for brute force. Nothing here is a test.
"""

from __future__ import annotations

import math
import statistics
import time
from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.mcap import open_session
from imgnav.api.graph import build_graph
from imgnav.graph.build import JPEG_QUALITY
from imgnav.graph.features import SiftExtractor, descriptor_matrix
from imgnav.graph.model import Features, MapGraph, Node, View
from imgnav.localise.index import RetrievalIndex, query_descriptor_sets
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser, verified_score
from imgnav.params import Params
from imgnav.session import Frame

Row = tuple[str, str, float, float]
RUNS = Path(__file__).resolve().parents[1] / "sample_runs"
TEACH = RUNS / "lab-teach.mcap"
QUERY = RUNS / "lab-query.mcap"
DISTRACTORS = (RUNS / "corridor-t.mcap", RUNS / "aibo-arena.mcap")
SIZES = (1_000, 10_000, 100_000)
QUERY_STEP = 6  # every 6th zero-tilt query frame (50): brute force costs 1.3-2.4 s a query at 1k
VIEWS_PER_NODE = 8  # distractor views grouped like the lab-teach panoramas
COPY_COSINE = 0.9  # a synthesised stored view's cosine with the real view it copies
BUDGET_MS = 20.0
NEAR_M = 1.0
NEAR_RAD = math.radians(45.0)
SEED = 0


@dataclass(frozen=True, slots=True)
class Place:
    """Where a camera was: robot position (m, world frame) and camera heading (yaw + pan, rad)."""

    x_m: float
    y_m: float
    heading_rad: float

    def near(self, other: Place) -> bool:
        turn = abs(math.remainder(self.heading_rad - other.heading_rad, 2.0 * math.pi))
        return math.hypot(self.x_m - other.x_m, self.y_m - other.y_m) <= NEAR_M and turn <= NEAR_RAD


@dataclass(frozen=True, slots=True)
class Query:
    frame_id: str
    features: Features
    place: Place
    descriptors: list[NDArray[np.float32]]  # what the index encodes: dense grid RootSIFT (image, centre) or RootSIFT


@dataclass(slots=True)
class Bench:
    """The combined map, the full (100k) index, and the lab-teach views' ground truth."""

    graph: MapGraph
    index: RetrievalIndex
    truth: dict[tuple[int, int], Place]  # (node, view) -> place, lab-teach views only
    queries: list[Query]
    teach_views: int
    real_views: int
    build_s: float
    train_s: float


def _zero_tilt(path: Path, params: Params) -> list[Frame]:
    limit = params.graph.panorama_max_tilt_rad
    return [f for f in open_session(path).frames() if f.head is not None and abs(f.head.tilt_rad) <= limit]


def _jpeg(image: NDArray[np.uint8]) -> bytes:
    return cv2.imencode(".jpg", image, [cv2.IMWRITE_JPEG_QUALITY, JPEG_QUALITY])[1].tobytes()


def _distractor_nodes(first_id: int, params: Params) -> list[Node]:
    extract = SiftExtractor(params.features)
    views = [View(f.frame_id, f.head.pan_rad if f.head else 0.0, f.stamp_ns, _jpeg(f.image), extract(f.image))
             for run in DISTRACTORS for f in _zero_tilt(run, params)]  # fmt: skip
    chunks = [tuple(views[i : i + VIEWS_PER_NODE]) for i in range(0, len(views), VIEWS_PER_NODE)]
    return [Node(first_id + k, chunk, None, chunk[0].stamp_ns, source=1) for k, chunk in enumerate(chunks)]


def _teach_truth(graph: MapGraph) -> dict[tuple[int, int], Place]:
    keys = [(n.node_id, i) for n in graph.nodes for i in range(len(n.views))]
    views = [graph.nodes[n].views[i] for n, i in keys]
    poses = open_session(TEACH).truth_at([v.stamp_ns for v in views])
    return {key: Place(p.x_m, p.y_m, p.yaw_rad + v.pan_rad)
            for key, v, p in zip(keys, views, poses, strict=True) if p is not None}  # fmt: skip


def _queries(localiser: Localiser, params: Params) -> list[Query]:
    out = []
    index = localiser.index
    for f in _zero_tilt(QUERY, params)[::QUERY_STEP]:
        if f.truth is None or f.head is None:
            continue
        p = f.truth.pose
        feats = localiser.features(f.image)
        desc = (query_descriptor_sets(f.image, index.dense) if index.descriptor == "dense"
                else [descriptor_matrix(feats, index.root_sift)])  # fmt: skip
        out.append(Query(f.frame_id, feats, Place(p.x_m, p.y_m, p.yaw_rad + f.head.pan_rad), desc))
    return out


def _synthesised(vectors: NDArray[np.float32], count: int, rng: np.random.Generator) -> NDArray[np.float32]:
    """(count, P) noisy unit copies of random rows of ``vectors``, cosine ~``COPY_COSINE`` with their source."""
    dims = vectors.shape[1]
    sigma = math.sqrt((1.0 / COPY_COSINE**2 - 1.0) / dims)  # E|noise|^2 = dims sigma^2 = tan^2 of the angle
    out = rng.standard_normal((count, dims), dtype=np.float32)
    out *= np.float32(sigma)
    out += vectors
    out /= np.linalg.norm(out, axis=1, keepdims=True)
    return out


def _bench(params: Params) -> Bench:
    t0 = time.perf_counter()
    teach, _report = build_graph([TEACH])
    build_s = time.perf_counter() - t0
    t0 = time.perf_counter()
    index = train_index(teach, params.localise)
    train_s = time.perf_counter() - t0
    graph = MapGraph(nodes=list(teach.nodes), sources=[str(TEACH), *map(str, DISTRACTORS)])
    teach_views = len(index)
    for node in _distractor_nodes(len(graph.nodes), params):
        graph.add_node(node)
    index.sync(graph)
    real_views = len(index)
    rng = np.random.default_rng(SEED)
    sources = rng.integers(teach_views, real_views, SIZES[-1] - real_views)
    copies = _synthesised(index.vectors[sources], len(sources), rng)
    index.vectors = np.vstack([index.vectors, copies])
    index.keys = np.vstack([index.keys, index.keys[sources]])
    queries = _queries(Localiser(graph, index, params), params)
    return Bench(graph, index, _teach_truth(teach), queries, teach_views, real_views, build_s, train_s)


def _prefix(index: RetrievalIndex, size: int) -> RetrievalIndex:
    """The first ``size`` stored views (array views, no copies)."""
    return RetrievalIndex(index.centres, index.mean, index.components, index.vectors[:size], index.keys[:size],
                          index.root_sift, index.descriptor, index.dense, index.vocabularies)  # fmt: skip


def _correct(bench: Bench, key: tuple[int, int] | None, query: Query) -> bool:
    place = bench.truth.get(key) if key is not None else None
    return place is not None and place.near(query.place)


def _brute_force(bench: Bench, params: Params, size: int) -> tuple[list[float], list[float], float]:
    """Per query: measured ms at ``size``, estimated ms at 10k; and the recall@1."""
    keys = [(int(n), int(v)) for n, v in bench.index.keys[:size]]
    stored = [(key, bench.graph.nodes[key[0]].views[key[1]].features, 0 if key in bench.truth else 1) for key in keys]
    measured, estimated, hits = [], [], 0
    scale = (SIZES[1] - bench.teach_views) / (size - bench.teach_views)
    for q in bench.queries:
        best, best_key, spent = (-1, -1), None, [0.0, 0.0]  # spent: lab-teach pairs, distractor pairs
        for key, features, kind in stored:
            t0 = time.perf_counter()
            matches, score, _pairs = verified_score(q.features, features, params)
            spent[kind] += time.perf_counter() - t0
            if (score, matches) > best:
                best, best_key = (score, matches), key
        hits += _correct(bench, best_key, q)
        measured.append((spent[0] + spent[1]) * 1e3)
        estimated.append((spent[0] + scale * spent[1]) * 1e3)
    return measured, estimated, hits / len(bench.queries)


def _indexed(bench: Bench, params: Params, size: int) -> tuple[float, float]:
    """Median ms per query and recall@1 of the index over the first ``size`` stored views."""
    localiser = Localiser(bench.graph, _prefix(bench.index, size), params)
    times, hits = [], 0
    for q in bench.queries:
        t0 = time.perf_counter()  # from the query's descriptors: VLAD, projection, search, verification
        answer = localiser.localise(q.frame_id, q.features, vector=localiser.index.encode_sets(q.descriptors))
        times.append((time.perf_counter() - t0) * 1e3)
        best = answer.best
        hits += _correct(bench, (best.node, best.view) if best is not None else None, q)
    return statistics.median(times), hits / len(bench.queries)


def rows() -> list[Row]:
    params = Params()
    bench = _bench(params)
    n = len(bench.queries)
    bf_ms, bf10k_ms, bf_recall = _brute_force(bench, params, SIZES[0])
    bf, bf10k = statistics.median(bf_ms), statistics.median(bf10k_ms)
    timed = {size: _indexed(bench, params, size) for size in SIZES}
    out: list[Row] = [
        ("localise ms, 1k stored", f"brute force, {n} queries (baseline)", bf, 1.0),
        ("localise ms, 1k stored", "index", timed[1_000][0], timed[1_000][0] / bf),
        ("localise ms, 10k stored", "brute force est. from 1k (baseline)", bf10k, 1.0),
        ("localise ms, 10k stored", "index", timed[10_000][0], timed[10_000][0] / bf10k),
        ("localise ms, 100k stored", "20 ms budget (baseline)", BUDGET_MS, 1.0),
        ("localise ms, 100k stored", "index", timed[100_000][0], timed[100_000][0] / BUDGET_MS),
        ("localise recall@1", "brute force, 1k (baseline)", bf_recall, 1.0),
    ]
    for size in SIZES:
        recall = timed[size][1]
        ratio = recall / bf_recall if bf_recall else math.nan
        out.append(("localise recall@1", f"index, {size // 1000}k", recall, ratio))
    kp = statistics.fmean(len(v.features) for node in bench.graph.nodes for v in node.views)
    sift_mb = SIZES[-1] * kp * 128 / 1e6
    index_mb = bench.index.vectors.nbytes / 1e6
    return [
        *out,
        ("localise index s", "build lab-teach map (baseline)", bench.build_s, 1.0),
        ("localise index s", f"train_index, {bench.teach_views} views", bench.train_s, bench.train_s / bench.build_s),
        ("localise memory MB", f"SIFT of 100k views, {kp:.0f} kp (base)", sift_mb, 1.0),
        ("localise memory MB", f"index vectors, 100k x {bench.index.vectors.shape[1]}", index_mb, index_mb / sift_mb),
    ]


if __name__ == "__main__":
    for row in rows():
        print(row)
