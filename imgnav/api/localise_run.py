"""Running query images through the localiser: the options, the queries and how they are answered.

What ``imgnav localise`` and ``eval localise`` share: :class:`LocaliseOptions`, opening a map's
localiser, reading the query frames of the inputs (a session's zero-tilt frames only), and
answering them one image at a time, a stop's views together (panorama) or re-decided over the
sequence (the HMM, or SeqSLAM with ``sequence_method="seqslam"``). The results stay per query
(``_Query``) for :mod:`imgnav.api.localise` to report and :mod:`imgnav.api.localise_eval` to score.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.frame_sources import InputFailure, SourcedFrame, iter_inputs
from imgnav.adapters.map_store import load_index, load_map
from imgnav.errors import LocalisationError
from imgnav.graph.model import Features, MapGraph
from imgnav.graph.stops import grouped
from imgnav.localise.localiser import Candidate, Localisation, Localiser, verified_score
from imgnav.localise.seqslam import difference_matrix, frame_columns, seqslam_nodes
from imgnav.localise.sequence import SEQUENCE_METHODS, hmm_nodes
from imgnav.params import Params
from imgnav.session import Frame

OnFrame = Callable[[str], None]
PANORAMA_MAX_TILT_RAD = math.radians(1.0)  # session frames tilted more than this are floor views, not queries


@dataclass(frozen=True, slots=True)
class LocaliseOptions:
    """How ``localise`` runs."""

    top_k: int = 5
    sequence: bool = False  # re-decide over the query sequence ([S08]/[M07] have none)
    causal: bool = False  # with ``sequence``: only past queries (live use)
    panorama: bool = False  # localise each stop's views together (rotation-consistent)
    params: Params = field(default_factory=Params)
    sequence_method: str = "hmm"  # with ``sequence``: "hmm" (over the graph) or "seqslam" (along the node order)


@dataclass(slots=True)
class _Query:
    item: SourcedFrame
    features: Features
    result: Localisation | None = None
    latency_ms: float = 0.0
    vector: NDArray[np.float32] | None = None  # the index's encoding (kept for SeqSLAM's difference matrix)


def open_localiser(map_path: Path, params: Params | None = None) -> Localiser:
    """The map and its index, ready to answer queries.

    Raises:
        MappingError: the map cannot be read or has no index.
    """
    graph = load_map(map_path)
    return Localiser(graph, load_index(map_path), params or Params())


ASPECT_TOLERANCE = 0.02  # a query whose width/height differs more than this (relative) from the map's views'
# comes from another camera (a smaller image of the same camera, as a low-resolution query, is fine)


def _map_size(graph: MapGraph) -> tuple[int, int] | None:
    """(width, height) of the map's stored views (the first one's), or None for a map without views."""
    for node in graph.nodes:
        for view in node.views:
            image = cv2.imdecode(np.frombuffer(view.jpeg, np.uint8), cv2.IMREAD_GRAYSCALE)
            if image is not None:
                return int(image.shape[1]), int(image.shape[0])
    return None


def check_camera(frame: Frame, map_size: tuple[int, int] | None) -> None:
    """A query from another camera than the map's (another aspect ratio) is an error.

    Raises:
        LocalisationError: the query's width/height differs from the map views' by more than ``ASPECT_TOLERANCE``.
    """
    if map_size is None:
        return
    (w, h), (mw, mh) = (frame.image.shape[1], frame.image.shape[0]), map_size
    if abs((w / h) / (mw / mh) - 1.0) > ASPECT_TOLERANCE:
        msg = (f"query {frame.frame_id} is {w}x{h} but the map holds {mw}x{mh} views: it was built from another "
               "camera; build a map from this camera's images (a smaller image of the map's camera is fine)")
        raise LocalisationError(msg)


def _queries(loc: Localiser, inputs: list[Path], failures: list[InputFailure], on_frame: OnFrame | None
             ) -> Iterator[_Query]:  # fmt: skip
    size = _map_size(loc.graph)
    for item in iter_inputs(inputs):
        if isinstance(item, InputFailure):
            failures.append(item)
            continue
        head = item.frame.head
        if item.is_session and head is not None and abs(head.tilt_rad) > PANORAMA_MAX_TILT_RAD:
            continue  # a floor view: the map holds zero-tilt panoramas ([S08] II-C)
        check_camera(item.frame, size)
        if on_frame is not None:
            on_frame(item.frame.frame_id)
        yield _Query(item, loc.features(item.frame.image))


def _stops(queries: list[_Query]) -> list[list[_Query]]:
    """The queries grouped into stops by the one stop rule (:class:`imgnav.graph.stops.StopGrouper`)."""
    return list(grouped(queries, lambda q: q.item.frame, lambda q: q.item.source))


def _localise(loc: Localiser, inputs: list[Path], opts: LocaliseOptions, on_frame: OnFrame | None
              ) -> tuple[list[_Query], list[InputFailure]]:  # fmt: skip
    if opts.sequence and opts.sequence_method not in SEQUENCE_METHODS:
        msg = f"the sequence method must be one of {', '.join(SEQUENCE_METHODS)}, got {opts.sequence_method!r}"
        raise LocalisationError(msg)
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
            q.vector = loc.index.encode(q.features)
            q.result = loc.localise(q.item.frame.frame_id, q.features, opts.top_k, q.vector)
            q.latency_ms = (time.perf_counter() - t0) * 1e3
    if opts.sequence:
        _run_sequence(loc, queries, opts)
    return queries, failures


def _mode(opts: LocaliseOptions) -> str:
    notes = [n for n, on in (("seqslam", opts.sequence_method == "seqslam"), ("causal", opts.causal)) if on]
    seq = " + sequence" + (f" ({', '.join(notes)})" if notes else "") if opts.sequence else ""
    return ("panorama" if opts.panorama else "image") + seq


def _run_panoramas(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> None:
    for stop in _stops(queries):
        t0 = time.perf_counter()
        views = [(q.item.frame.frame_id, q.item.frame.head.pan_rad if q.item.frame.head else 0.0, q.features)
                 for q in stop]  # fmt: skip
        results = loc.localise_panorama(views, opts.top_k)
        per = (time.perf_counter() - t0) * 1e3 / len(stop)
        for q, r in zip(stop, results, strict=True):
            q.result, q.latency_ms = r, per


def _hmm_nodes(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> list[int]:
    scores = []
    for q in queries:
        assert q.result is not None
        by_node: dict[int, float] = {}
        for c in q.result.candidates:
            by_node[c.node] = max(by_node.get(c.node, 0.0), float(c.score))
        scores.append(by_node)
    return hmm_nodes(scores, loc.graph, opts.params.localise, opts.causal)


def _seqslam_nodes(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> list[int]:
    """SeqSLAM over the query frames: a stop's views (same source and odometry) are one frame, each image else."""
    if not queries:
        return []
    t0 = time.perf_counter()
    vectors = np.stack([loc.index.encode(q.features) if q.vector is None else q.vector for q in queries])
    d = difference_matrix(vectors, loc.index.vectors, loc.index.keys, len(loc.graph.nodes))
    sizes = [len(stop) for stop in _stops(queries)]
    frames = seqslam_nodes(frame_columns(d, sizes), opts.params.localise, opts.causal)
    per = (time.perf_counter() - t0) * 1e3 / len(queries)
    for q in queries:
        q.latency_ms += per
    return [node for node, size in zip(frames, sizes, strict=True) for _ in range(size)]


def _run_sequence(loc: Localiser, queries: list[_Query], opts: LocaliseOptions) -> None:
    """Re-decide each query's node (HMM or SeqSLAM); its stored image is then that node's best match."""
    pick = _seqslam_nodes if opts.sequence_method == "seqslam" else _hmm_nodes
    nodes = pick(loc, queries, opts)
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


__all__ = ["PANORAMA_MAX_TILT_RAD", "LocaliseOptions", "OnFrame", "open_localiser"]
