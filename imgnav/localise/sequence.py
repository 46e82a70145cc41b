"""Sequence localisation: an HMM over the map's nodes resolves places that look alike.

A query session is a sequence; the robot moves at most a hop or two along the graph between
consecutive queries. The hidden state is the node; the transition from node m to n falls off with
their hop distance ``k`` as ``exp(-k / sequence_hops)`` (k <= 2), plus a small ``sequence_floor``
jump to anywhere (a kidnapped robot, a stretch of failed queries). The emission of a query is its
candidates' verified scores normalised over the candidates (so a query with many matches
everywhere and one with few weigh alike; the issue's advice against fixed-window contrast
enhancement, which promotes every local minimum on short routes), plus the floor for nodes
that were not candidates.

``causal=True`` is the forward filter (each answer uses only past and present queries: live use);
``causal=False`` is forward-backward smoothing (each answer uses the whole session).

The other method, :mod:`imgnav.localise.seqslam` (SeqSLAM: straight lines through a locally
contrast-normalised difference matrix), answers in the same terms (a node per query) for a query
that retraces the map's route in node order; :data:`SEQUENCE_METHODS` names both. ``hmm`` stays
the default until a benchmark decides.
"""

from __future__ import annotations

import math

import numpy as np
import scipy.sparse as sp  # type: ignore[import-untyped]
from numpy.typing import NDArray

from imgnav.graph.model import MapGraph
from imgnav.params import LocaliseParams

SEQUENCE_METHODS = ("hmm", "seqslam")  # --sequence-method: this module's HMM, or imgnav.localise.seqslam


def transition_matrix(graph: MapGraph, params: LocaliseParams) -> sp.csr_matrix:
    """Row-stochastic sparse transitions over hops 0, 1 and 2 (without the uniform jump); a map without edges (built
    from images with no poses) is a chain in node order, the order its images were taken in."""
    n = len(graph.nodes)
    if n == 0:
        return sp.csr_matrix((0, 0))
    pairs = list(graph.edges) or [(k, k + 1) for k in range(n - 1)]  # a retrieval-only map: its sequence order
    rows = [a for a, b in pairs] + [b for a, b in pairs]
    cols = [b for a, b in pairs] + [a for a, b in pairs]
    adj = sp.csr_matrix((np.ones(len(rows)), (rows, cols)), shape=(n, n))
    adj.data[:] = 1.0
    eye = sp.identity(n, format="csr")
    one = ((adj - eye.multiply(adj)) > 0).astype(np.float64)
    two = ((one @ one + one) > 0).astype(np.float64) - one - eye
    two = (two > 0).astype(np.float64)
    w = [math.exp(-k / params.sequence_hops) for k in (0, 1, 2)]
    t = (w[0] * eye + w[1] * one + w[2] * two).tocsr()
    sums = np.asarray(t.sum(axis=1)).ravel()
    return sp.diags(1.0 / sums) @ t


def emissions(node_scores: dict[int, float], n: int, floor: float) -> NDArray[np.float64]:
    """One query's emission over all nodes: candidate scores normalised to sum 1, plus the floor."""
    e = np.full(n, floor)
    total = sum(max(s, 0.0) for s in node_scores.values())
    if total > 0:
        for node, score in node_scores.items():
            e[node] += max(score, 0.0) / total
    return e


def hmm_nodes(scores: list[dict[int, float]], graph: MapGraph, params: LocaliseParams, causal: bool
              ) -> list[int]:  # fmt: skip
    """The most probable node for each query of a sequence.

    Args:
        scores: per query, its candidate nodes' verified scores.
        graph: the map (its edges define the motion model).
        params: ``sequence_hops`` and ``sequence_floor``.
        causal: forward filter only (live) instead of forward-backward smoothing.
    """
    n = len(graph.nodes)
    if n == 0 or not scores:
        return []
    t = transition_matrix(graph, params)
    tt = t.T.tocsr()
    jump = params.sequence_floor
    es = [emissions(s, n, params.sequence_floor) for s in scores]
    alphas = []
    alpha = es[0] / es[0].sum()
    alphas.append(alpha)
    for e in es[1:]:
        pred = (1.0 - jump) * (tt @ alpha) + jump / n
        alpha = pred * e
        alpha /= alpha.sum()
        alphas.append(alpha)
    if causal:
        return [int(np.argmax(a)) for a in alphas]
    beta = np.ones(n) / n
    posts = [alphas[-1]]
    for k in range(len(es) - 1, 0, -1):
        msg = es[k] * beta
        beta = (1.0 - jump) * (t @ msg) + jump * msg.sum() / n
        beta /= beta.sum()
        posts.append(alphas[k - 1] * beta)
    posts.reverse()
    return [int(np.argmax(p)) for p in posts]


__all__ = ["SEQUENCE_METHODS", "emissions", "hmm_nodes", "transition_matrix"]
