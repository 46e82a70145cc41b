"""Localise a query image on the map: the stored image with most verified SIFT matches ([M07] Eq. 4, [S08] II-D).

The papers match the query against every stored image. Here the retrieval index proposes a
shortlist (:mod:`imgnav.localise.index`), and each candidate is matched with the ratio test and,
with ``verify = "fundamental"``, re-scored by the RANSAC inliers of a fundamental matrix; the
candidate with the highest score wins. Below ``min_score`` the answer is "not localised".

Queries narrower than ``verify_min_width_px`` (a 160x120 camera) are still matched and verified
(their score says whether they are localised), but ranked by the global similarity alone: at that
size the verified matches removed correct answers more often than wrong ones
(``benchmarks/localise_hard.py --validation``).
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.graph.features import SiftExtractor, descriptor_matrix, ratio_matches
from imgnav.graph.model import Features, MapGraph
from imgnav.localise.index import QueryFeatures, RetrievalIndex
from imgnav.params import Params


@dataclass(frozen=True, slots=True)
class Candidate:
    """A stored image and how well the query matched it."""

    node: int
    view: int
    frame_id: str
    similarity: float  # global-descriptor cosine
    matches: int  # ratio-test matches
    score: int  # verified matches (inliers), or the ratio-test matches without verification


@dataclass(frozen=True, slots=True)
class Localisation:
    """The answer for one query: the best candidate, or not localised."""

    query: str
    localised: bool
    best: Candidate | None
    candidates: tuple[Candidate, ...]
    keypoints: int

    @property
    def node(self) -> int | None:
        return self.best.node if self.best is not None and self.localised else None


def verified_score(query: Features, stored: Features, params: Params) -> tuple[int, int, NDArray[np.int64]]:
    """(ratio-test matches, score, the matched index pairs that count) of a query against a stored image."""
    f = params.features
    pairs = ratio_matches(descriptor_matrix(query, f.root_sift), descriptor_matrix(stored, f.root_sift), f.ratio)
    if params.localise.verify == "none" or len(pairs) < 8:
        return len(pairs), len(pairs) if params.localise.verify == "none" else 0, pairs
    try:
        fm, mask = cv2.findFundamentalMat(query.points[pairs[:, 0]], stored.points[pairs[:, 1]], cv2.USAC_FAST,
                                          1.0, 0.999)  # fmt: skip
    except cv2.error:  # degenerate (collinear) matches
        return len(pairs), 0, pairs[:0]
    found: object = fm  # OpenCV returns None when no model fits (its stubs say otherwise)
    if found is None or mask is None:
        return len(pairs), 0, pairs[:0]
    keep = np.asarray(mask).ravel().astype(bool)
    return len(pairs), int(keep.sum()), pairs[keep]


def rerank(candidates: list[Candidate], similarity_weight: float) -> list[Candidate]:
    """Best first by the fused cue: verified score and global similarity, each normalised over the query's candidates.

    Per-query normalisation makes a query with many matches everywhere and one with few weigh
    alike; the similarity breaks near-ties of the verified score between look-alike places
    (measured on lab-query with a 128-word index: recall@1 0.949 by score alone, 0.956 fused at 0.5).
    """
    if not candidates:
        return []
    top_score = max(c.score for c in candidates) or 1
    top_sim = max(c.similarity for c in candidates)
    top_sim = top_sim if top_sim > 0 else 1.0

    def fused(c: Candidate) -> float:
        return c.score / top_score + similarity_weight * c.similarity / top_sim

    return sorted(candidates, key=lambda c: (-fused(c), -c.score))


class Localiser:
    """Answers queries against one map and its index (both kept in memory)."""

    def __init__(self, graph: MapGraph, index: RetrievalIndex, params: Params) -> None:
        if params.localise.verify not in ("fundamental", "none"):
            msg = f"localise.verify must be 'fundamental' or 'none', got {params.localise.verify!r}"
            raise LocalisationError(msg)
        self.graph = graph
        self.index = index
        self.params = params
        self.extract = SiftExtractor(params.features)

    def features(self, image_bgr: NDArray[np.uint8]) -> Features:
        """SIFT of a query, upsampled first when it is narrower than ``min_detect_width_px``, with the image.

        The image travels with the features (:class:`QueryFeatures`): a dense index encodes it, and
        its width picks the ranking rule.
        """
        width = image_bgr.shape[1]
        scale = self.params.localise.min_detect_width_px / width if width else 1.0
        if scale <= 1.0:
            feats = self.extract(image_bgr)
            return QueryFeatures(feats.keypoints, feats.descriptors, image_bgr)
        big = np.asarray(cv2.resize(image_bgr, None, fx=scale, fy=scale, interpolation=cv2.INTER_LINEAR), np.uint8)
        feats = self.extract(big)
        kp = feats.keypoints.copy()
        kp[:, :3] /= scale  # back to the query's pixels (x, y, size)
        return QueryFeatures(kp, feats.descriptors, image_bgr)

    def by_similarity(self, query: Features) -> bool:
        """Whether this query is ranked by global similarity alone (its image narrower than ``verify_min_width_px``)."""
        image = query.image if isinstance(query, QueryFeatures) else None
        return image is not None and image.shape[1] < self.params.localise.verify_min_width_px

    def shortlist(self, query: Features, k: int | None = None, vector: NDArray[np.float32] | None = None
                  ) -> list[Candidate]:  # fmt: skip
        """The index's candidates, verified and sorted by score (then similarity); ``vector``: the query's
        ``index.encode`` when the caller has it already."""
        k = k or self.params.localise.shortlist
        rows, sims = self.index.search(self.index.encode(query) if vector is None else vector, k)
        out = []
        for row, sim in zip(rows, sims, strict=True):
            node, view = (int(x) for x in self.index.keys[row])
            stored = self.graph.nodes[node].views[view]
            matches, score, _pairs = verified_score(query, stored.features, self.params)
            out.append(Candidate(node, view, stored.frame_id, float(sim), matches, score))
        if self.by_similarity(query):
            return out  # the search's order: best similarity first
        return rerank(out, self.params.localise.similarity_weight)

    def localise(self, query_id: str, query: Features, top_k: int = 5, vector: NDArray[np.float32] | None = None
                 ) -> Localisation:  # fmt: skip
        """The best stored image for one query's features (``vector``: its ``index.encode``, if known)."""
        if len(query) == 0:
            msg = f"{query_id}: the query image has no SIFT features (blank, dark or too small); use another image"
            raise LocalisationError(msg)
        cands = self.shortlist(query, max(top_k, self.params.localise.shortlist), vector)
        best = cands[0] if cands else None
        ok = best is not None and best.score >= self.params.localise.min_score
        return Localisation(query_id, ok, best, tuple(cands[:top_k]), len(query))


    def localise_panorama(self, views: list[tuple[str, float, Features]], top_k: int = 5) -> list[Localisation]:
        """Localise the views of one stop together: the node whose panorama matches them, rotation-consistently.

        A robot that photographs a panorama at a stop ([S08] II-C) can use all of it: node ``n`` at
        rotation ``r`` scores the sum over query views ``k`` of the similarity to the node's view
        ``k + r`` (views in pan order). The best ``shortlist`` (node, rotation) pairs by global
        similarity are verified view pair by view pair and the highest total wins; each query view's
        answer is its aligned stored view. Views not spaced like the map's panoramas fall back to
        :meth:`localise` one by one.
        """
        if not views:
            return []
        count = len(views)
        nodes = [n for n in self.graph.nodes if len(n.views) == count]
        if count < 2 or not nodes:
            return [self.localise(fid, f, top_k) for fid, _pan, f in views]
        for fid, _pan, f in views:
            if len(f) == 0:
                msg = f"{fid}: the query image has no SIFT features (blank, dark or too small); use another image"
                raise LocalisationError(msg)
        order = sorted(range(count), key=lambda i: views[i][1])
        q = np.stack([self.index.encode(views[i][2]) for i in order])  # (m, P), pan order
        row_of = {(int(a), int(b)): r for r, (a, b) in enumerate(self.index.keys)}
        table = np.array([[row_of.get((n.node_id, j), -1) for j in range(count)] for n in nodes])  # (N, m)
        sims = q @ self.index.vectors.T  # (m, V)
        sims = np.concatenate([sims, np.full((count, 1), -1.0, np.float32)], axis=1)  # row -1: a missing view
        ks = np.arange(count)
        totals = np.stack([sims[ks[None, :], table[:, (ks + r) % count]].sum(axis=1) for r in range(count)], axis=1)
        flat = np.argsort(-totals, axis=None, kind="stable")[: max(self.params.localise.shortlist, 1)]
        scored = []
        for pick in flat:
            ni, r = divmod(int(pick), count)
            node = nodes[ni]
            pairs = [(order[k], (k + r) % count) for k in range(count)]
            cands = []
            for qi, j in pairs:
                stored = node.views[j]
                matches, score, _ = verified_score(views[qi][2], stored.features, self.params)
                sim = float(sims[order.index(qi), table[ni, j]])
                cands.append((qi, Candidate(node.node_id, j, stored.frame_id, sim, matches, score)))
            scored.append((sum(c.score for _qi, c in cands), float(totals[ni, r]), cands))
        if all(self.by_similarity(f) for _fid, _pan, f in views):  # small images: global similarity alone
            scored.sort(key=lambda t: -t[1])
        else:
            scored.sort(key=lambda t: (-t[0], -t[1]))
        total, _sim, best = scored[0]
        ok = total >= self.params.localise.min_score
        answers: dict[int, Localisation] = {}
        for qi, cand in best:
            others = [c for s_, _, cs in scored[1:top_k] for qj, c in cs if qj == qi]
            answers[qi] = Localisation(views[qi][0], ok, cand, (cand, *others)[:top_k], len(views[qi][2]))
        return [answers[i] for i in range(count)]


__all__ = ["Candidate", "Localisation", "Localiser", "rerank", "verified_score"]
