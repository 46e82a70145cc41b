"""SeqSLAM (Milford & Wyeth 2012): the best straight line through a contrast-normalised difference matrix.

The alternative to the HMM of :mod:`imgnav.localise.sequence` for a query that retraces the map's
route. Reference places are the map's nodes in node-id order (the order a sequence build made them:
the route as it was driven); as for the HMM a place is a node and any of its views may answer.

- **Difference matrix** ``D`` (reference places x query frames): ``1 - cos`` between a query
  frame's unit vector and the best of the node's views' unit vectors in the retrieval index
  (:class:`~imgnav.localise.index.RetrievalIndex`); a node the index lacks gets the column's worst
  difference. A query frame of several images (a stop's panorama) is the mean of their columns.
- **Local contrast normalisation** along the reference axis: each entry of a column less the mean,
  over the std, of the ``seqslam_window`` (R) entries around it (the window shifted inwards at the
  ends of the route, all of it when the route is shorter than R; a zero std divides by 1). A
  stretch of references that matches every query well (many features, bright) no longer wins.
- **Line search**: the score of reference place ``j`` at query frame ``k`` is the lowest mean of the
  normalised ``D`` along straight lines through ``(j, k)`` over ``seqslam_frames`` (ds) query
  frames, at ``seqslam_speeds`` speeds from ``seqslam_min_speed`` to ``seqslam_max_speed``
  reference places per query frame; lower is better and the answer is the argmin. A line between
  two places is interpolated linearly between them (rounding would put half the points of a line
  at speed 1.5 a place off); points beyond the ends of the route count 0 (the normalised mean: no
  evidence either way). The causal form (live use) takes the ds frames ending at ``k``; the
  smoothed form a window of ds frames around ``k``. Fewer frames than ds so far: the line is what
  there is.

Each step is vectorised over the reference places: per query frame one (V x P) product with the
index, one sliding-window normalisation and ``speeds x ds`` shifted vector additions (at 10k
stored views about 1.4 ms per query for 1,250 nodes of 8 views, 3.5 ms for 10,000 one-view nodes,
one core). The route is searched forwards only (speeds > 0), and the map's node order must be the
route's: an exploration map's node order is not, and a query on another route is not a line.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.params import LocaliseParams

F64 = NDArray[np.float64]
STD_FLOOR = 1e-9  # a window whose std is below this is flat: its entries are divided by 1 (they are ~0 anyway)
QUERY_CHUNK = 256  # query vectors per product with the index (bounds the (V, chunk) similarities' memory)


def speeds(params: LocaliseParams) -> F64:
    """The line speeds searched, in reference places per query frame.

    Raises:
        LocalisationError: fewer than one speed, or a range from high to low.
    """
    lo, hi, count = params.seqslam_min_speed, params.seqslam_max_speed, params.seqslam_speeds
    if count < 1 or lo > hi:
        msg = (f"localise.seqslam_speeds must be >= 1 and seqslam_min_speed <= seqslam_max_speed, got {count} "
               f"speeds from {lo} to {hi}")  # fmt: skip
        raise LocalisationError(msg)
    return np.linspace(lo, hi, count) if count > 1 else np.array([lo])


def difference_matrix(query_vectors: NDArray[np.float32], vectors: NDArray[np.float32], keys: NDArray[np.int64],
                      nodes: int) -> F64:  # fmt: skip
    """(nodes, T) cosine differences ``1 - max cos`` of each node's views to each query vector.

    Args:
        query_vectors: (T, P) unit vectors of the query frames (``RetrievalIndex.encode``).
        vectors: (V, P) the index's unit vectors.
        keys: (V, 2) the index's (node id, view index) per vector.
        nodes: how many nodes the map has (the reference places, in node-id order); a node without
            vectors gets its column's worst difference.
    """
    t = len(query_vectors)
    keep = (keys[:, 0] >= 0) & (keys[:, 0] < nodes) if len(keys) else np.zeros(0, bool)
    if nodes == 0 or t == 0 or not keep.any():
        return np.zeros((nodes, t))
    rows = np.flatnonzero(keep)
    node_ids = keys[rows, 0]
    if np.any(np.diff(node_ids) < 0):  # the index holds nodes in order after train/add/sync; sort otherwise
        order = np.argsort(node_ids, kind="stable")
        rows, node_ids = rows[order], node_ids[order]
    stored = vectors if len(rows) == len(vectors) and np.all(rows[1:] > rows[:-1]) else vectors[rows]
    present, starts = np.unique(node_ids, return_index=True)
    d = np.full((nodes, t), np.nan)
    queries = np.asarray(query_vectors, np.float32)
    for a in range(0, t, QUERY_CHUNK):
        sims = stored @ queries[a : a + QUERY_CHUNK].T  # (V', chunk)
        d[present, a : a + QUERY_CHUNK] = 1.0 - np.maximum.reduceat(sims, starts, axis=0)
    if len(present) < nodes:
        d = np.where(np.isnan(d), np.nanmax(d, axis=0, keepdims=True), d)
    return d


def frame_columns(d: F64, sizes: list[int]) -> F64:
    """Merge consecutive query columns into frames: the mean column of each group of ``sizes[i]`` queries."""
    if not sizes:
        return np.zeros((d.shape[0], 0))
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    if d.shape[0] == 0:
        return np.zeros((0, len(sizes)))
    return np.add.reduceat(d, starts, axis=1) / np.asarray(sizes, np.float64)[None, :]


def contrast_normalise(d: F64, window: int) -> F64:
    """Each column's entries less the mean, over the std, of the ``window`` entries around each (see the module)."""
    n = d.shape[0]
    if n == 0:
        return np.zeros_like(d, dtype=np.float64)
    w = max(1, min(int(window), n))
    win = np.lib.stride_tricks.sliding_window_view(np.asarray(d, np.float64), w, axis=0)  # (n - w + 1, T, w)
    start = np.clip(np.arange(n) - w // 2, 0, n - w)
    mean: F64 = win.mean(axis=-1)[start]
    std: F64 = win.std(axis=-1)[start]
    out: F64 = (d - mean) / np.where(std > STD_FLOOR, std, 1.0)
    return out


def line_scores(dn: F64, anchor: int, line_speeds: F64) -> F64:
    """(N,) lowest mean of ``dn`` (N, L) along straight lines through (j, ``anchor``), for each place j.

    The line at speed v visits place ``j + v * (l - anchor)`` at column l, linearly interpolated
    between the two places around it; places outside [0, N) count 0.
    """
    n, length = dn.shape
    if n == 0 or length == 0:
        return np.zeros(n)
    shifts = np.unique(np.outer(line_speeds, np.arange(length) - anchor), axis=0)  # (S', L) places along each line
    low = np.floor(shifts).astype(np.int64)
    frac = shifts - low
    pad = int(np.abs(low).max()) + 1
    padded = np.zeros((length, n + 2 * pad))
    padded[:, pad : pad + n] = dn.T
    best = np.full(n, np.inf)
    total = np.empty(n)
    for lows, fracs in zip(low, frac, strict=True):
        total[:] = 0.0
        for col, (o, f) in enumerate(zip(lows.tolist(), fracs.tolist(), strict=True)):
            row = padded[col]
            if f < 1e-9:
                total += row[pad + o : pad + o + n]
            else:
                total += (1.0 - f) * row[pad + o : pad + o + n]
                total += f * row[pad + o + 1 : pad + o + 1 + n]
        np.minimum(best, total, out=best)
    best /= length
    return best


def window_of(frame: int, frames: int, ds: int, causal: bool) -> tuple[int, int]:
    """The [start, stop) query frames of frame ``frame``'s lines among ``frames`` so far."""
    if causal:
        return max(0, frame - ds + 1), frame + 1
    start = min(max(0, frame - ds // 2), max(frames - ds, 0))
    return start, min(start + ds, frames)


def seqslam_nodes(d: F64, params: LocaliseParams, causal: bool) -> list[int]:
    """The reference place (node) of each query frame: the argmin of its line scores.

    Args:
        d: (N, T) the difference matrix, nodes in order x query frames in order.
        params: ``seqslam_frames``, ``seqslam_window`` and the speeds.
        causal: lines end at each frame (only past and present frames: live use) instead of around it.

    Raises:
        LocalisationError: ``seqslam_frames`` or ``seqslam_window`` below 1, or a bad speed range.
    """
    ds, window = params.seqslam_frames, params.seqslam_window
    if ds < 1 or window < 1:
        msg = f"localise.seqslam_frames and seqslam_window must be >= 1, got {ds} and {window}"
        raise LocalisationError(msg)
    line_speeds = speeds(params)
    n, t = d.shape
    if n == 0 or t == 0:
        return []
    dn = contrast_normalise(d, window)
    out = []
    for k in range(t):
        a, b = window_of(k, t, ds, causal)
        out.append(int(np.argmin(line_scores(dn[:, a:b], k - a, line_speeds))))
    return out


__all__ = ["contrast_normalise", "difference_matrix", "frame_columns", "line_scores", "seqslam_nodes", "speeds",
           "window_of"]  # fmt: skip
