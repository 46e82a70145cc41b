"""Boundary refinement of the default floor mask with GrabCut (colour GMMs + a contrast-sensitive graph cut).

The histogram/superpixel classification decides *which colours* are floor; GrabCut then moves the
boundary onto image edges and fixes superpixels that straddle the wall-floor line. It runs at a
small working size (``grabcut_width_px`` wide) and is initialised from the first result:

* definite floor: the seed trapezoid where the first pass called it floor;
* probable floor: the rest of the first-pass mask;
* probable background: everything else;
* definite background: the top band (``background_height``) where the first pass saw no floor.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams


def grabcut_refine(
    image_bgr: NDArray[np.uint8], mask: NDArray[np.bool_], seed: NDArray[np.bool_], params: FloorParams
) -> NDArray[np.bool_]:
    """Refine a working-resolution floor mask with ``grabcut_iterations`` GrabCut iterations.

    Args:
        image_bgr: (H, W, 3) uint8 working image.
        mask: (H, W) bool first-pass floor mask.
        seed: (H, W) bool seed trapezoid.
        params: ``grabcut_width_px``, ``grabcut_iterations``, ``background_height``.

    Returns:
        (H, W) bool refined mask; the input mask when GrabCut cannot run (one class empty).
    """
    h, w = mask.shape
    scale = min(1.0, params.grabcut_width_px / w)
    size = (max(1, round(w * scale)), max(1, round(h * scale)))
    image = cv2.resize(image_bgr, size, interpolation=cv2.INTER_AREA) if scale < 1.0 else image_bgr
    small = _shrink(mask, size)
    init = np.where(small, cv2.GC_PR_FGD, cv2.GC_PR_BGD).astype(np.uint8)
    init[_shrink(seed & mask, size)] = cv2.GC_FGD
    top = max(1, round(size[1] * params.background_height))
    band = init[:top]
    band[band == cv2.GC_PR_BGD] = cv2.GC_BGD
    foreground = (init == cv2.GC_FGD) | (init == cv2.GC_PR_FGD)
    if not foreground.any() or foreground.all():
        return mask
    bgd, fgd = np.zeros((1, 65), np.float64), np.zeros((1, 65), np.float64)
    # GrabCut's GMM initialisation draws from OpenCV's global RNG: seed it so that a frame's mask does
    # not depend on what ran before it in the process (tests, batch order)
    cv2.setRNGSeed(0)
    cv2.grabCut(image, init, (0, 0, 1, 1), bgd, fgd, params.grabcut_iterations, cv2.GC_INIT_WITH_MASK)
    out = ((init == cv2.GC_FGD) | (init == cv2.GC_PR_FGD)).astype(np.uint8) * 255
    up = cv2.resize(out, (w, h), interpolation=cv2.INTER_LINEAR) if scale < 1.0 else out
    result: NDArray[np.bool_] = up > 127
    return result


def _shrink(mask: NDArray[np.bool_], size: tuple[int, int]) -> NDArray[np.bool_]:
    """A bool mask resized to ``size`` (W, H), thresholded at 1/2."""
    if mask.shape == (size[1], size[0]):
        return mask
    up = cv2.resize(mask.astype(np.uint8) * 255, size, interpolation=cv2.INTER_AREA)
    out: NDArray[np.bool_] = up > 127
    return out


def edge_log_odds(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.float64]:
    """Per-pixel log-odds penalty above the first strong roughly-horizontal edge of each column.

    Scanning up each column from the bottom row, the first Canny edge whose gradient is mostly
    vertical (``|gy| > |gx| / 2``: a wall-floor line, not a door frame) is taken as the floor's
    far boundary; pixels above it get ``-edge_penalty``, those below 0. Edge fragments (8-connected)
    spanning fewer than ``edge_min_width_px`` columns are ignored: specks of floor texture, glints
    and grout ends rather than a line along the wall's foot.

    Args:
        image_bgr: (H, W, 3) uint8 working image.
        params: ``edge_penalty``, ``edge_canny_low``, ``edge_canny_high``, ``edge_skip``,
            ``edge_min_width_px``.

    Returns:
        (H, W) float64 log-odds term.
    """
    gray = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY)
    edges = cv2.Canny(gray, params.edge_canny_low, params.edge_canny_high) > 0
    gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3)
    horizontal = _wide_edges(edges & (np.abs(gy) > 0.5 * np.abs(gx)), params.edge_min_width_px)
    h = gray.shape[0]
    skip = max(1, round(h * params.edge_skip))
    flipped = horizontal[::-1][skip:]
    hit = flipped.any(axis=0)
    first = np.where(hit, h - 1 - skip - np.argmax(flipped, axis=0), -1)
    above = np.arange(h)[:, None] < first[None, :]
    out: NDArray[np.float64] = np.where(above, -params.edge_penalty, 0.0)
    return out


def _wide_edges(edges: NDArray[np.bool_], min_width_px: int) -> NDArray[np.bool_]:
    """The edge pixels whose 8-connected fragment spans at least ``min_width_px`` columns (all if <= 1)."""
    if min_width_px <= 1:
        return edges
    _, labels, stats, _ = cv2.connectedComponentsWithStats(edges.astype(np.uint8), connectivity=8)
    comp = np.asarray(labels, dtype=np.intp)
    keep = stats[:, cv2.CC_STAT_WIDTH] >= min_width_px
    keep[0] = False
    out: NDArray[np.bool_] = keep[comp]
    return out


def edge_bounded_growth(
    image_bgr: NDArray[np.uint8],
    labels: NDArray[np.int32],
    floor: NDArray[np.bool_],
    seeded: NDArray[np.bool_],
    params: FloorParams,
) -> NDArray[np.bool_]:
    """Floor superpixels reachable from the seeded ones without crossing a strong edge.

    Two adjacent superpixels are linked when the fraction of their shared boundary that lies on
    a Canny edge (either pixel of a boundary pair) is below ``grow_edge_max``; the floor is grown
    from the seeded superpixels over links between floor superpixels.

    Args:
        image_bgr: (H, W, 3) uint8 working image.
        labels: (H, W) superpixel labels.
        floor: (n,) bool colour classification of the superpixels.
        seeded: (n,) bool superpixels of the seed trapezoid.
        params: ``grow_edge_max``, ``edge_canny_low``, ``edge_canny_high``.

    Returns:
        (n,) bool the reached floor superpixels.
    """
    n = floor.shape[0]
    gray = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY)
    edges = cv2.Canny(gray, params.edge_canny_low, params.edge_canny_high) > 0
    pairs = [
        (labels[:, :-1], labels[:, 1:], edges[:, :-1] | edges[:, 1:]),
        (labels[:-1], labels[1:], edges[:-1] | edges[1:]),
    ]
    first = np.concatenate([p[0].ravel() for p in pairs]).astype(np.int64)
    second = np.concatenate([p[1].ravel() for p in pairs]).astype(np.int64)
    on_edge = np.concatenate([p[2].ravel() for p in pairs]).astype(np.float64)
    cross = first != second
    key = np.minimum(first, second)[cross] * n + np.maximum(first, second)[cross]
    counts = np.bincount(key, minlength=n * n)
    hits = np.bincount(key, weights=on_edge[cross], minlength=n * n)
    links = np.nonzero(counts)[0]
    u, v = links // n, links % n
    weak = (hits[links] / counts[links] < params.grow_edge_max) & floor[u] & floor[v]
    u, v = u[weak], v[weak]
    reached = seeded & floor
    while True:
        grown = reached.copy()
        grown[v[reached[u]]] = True
        grown[u[reached[v]]] = True
        if (grown == reached).all():
            return reached | seeded
        reached = grown
