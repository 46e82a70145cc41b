"""The default floor segmentation: [S08] Sect. II-A with a background model and spatial clean-up.

Built on the [S08] pipeline (superpixels, adaptive HSV histogram from the seed trapezoid) with
what measured better on the simulator and floor-dev (ablation in ``benchmarks/floor_eval.py``):

* a background colour model, learned on a first view from the top band of the image (pixels
  the floor model does not already explain) and afterwards from the non-floor of earlier
  frames, so a superpixel is floor when its mean log-likelihood ratio floor / background,
  plus a soft vertical position prior (floor is likelier low in a tilted view), is positive,
  instead of [S08]'s fixed Eq. 1 threshold;
* histograms smoothed over neighbouring HSV bins (a floor under slightly different light);
* SLIC superpixels (graph-based ones, [S08] ref. [12], scored 0.01 IoU higher on floor-dev but
  took 1.4x as long, over the time budget);
* a first view (no carried model, or one that has learned nothing) has no learned floor, so it
  leans on geometry and position: it runs with ``FloorParams.first_view()``, the
  ``first_view_*`` values in place of the plain ones (tuned on floor-dev, every photo of which
  is a first view, 2-fold by clip: ``benchmarks/floor_search.py``); later frames of a session
  keep the plain values. Two cues are on for the first view only (on later frames they cost IoU
  on the simulator runs, whose floors have grid lines):

  - an edge cue: each column's pixels above its first strong roughly-horizontal edge, scanning
    up from the bottom (the wall-floor line; fragments narrower than ``edge_min_width_px`` are
    floor texture and ignored), get a log-odds penalty (``edge_penalty``), and
    optionally also train the background model (``first_view_background_above_edge``);
  - edge-bounded growth (:func:`floor_refine.edge_bounded_growth`): floor superpixels are kept
    only when reachable from the seed across superpixel boundaries that are less than
    ``grow_edge_max`` on Canny edges;

* the floor kept only where connected to the seed region, closed morphologically, and small
  holes filled; optionally (``grabcut_iterations``) the boundary refined with GrabCut
  (:mod:`floor_refine`).

Optional, off by default because they measured worse: a second pass with both models refitted
to the first (``refit``) and [S08]'s texture cue from the seed superpixels (``use_texture``).
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.floor_refine import edge_bounded_growth, edge_log_odds, grabcut_refine
from imgnav.perception.floor_seed import blocked_result, full_mask, prepare_frame
from imgnav.perception.histogram import (
    blend_histograms,
    entropy_threshold,
    histogram_from_bins,
    n_bins,
    smooth_histogram,
)
from imgnav.perception.texture import non_floor_from_texture, texture_boundaries


def segment_floor_default(image_bgr: NDArray[np.uint8], model: FloorModel, params: FloorParams) -> FloorResult:
    """Segment the floor with the default method (see the module docstring).

    Args:
        image_bgr: (H, W, 3) uint8 BGR image (already validated).
        model: the carried model; ``frames == 0`` initialises it from the seed and the top band.
        params: floor parameters.

    Returns:
        The (H, W) floor mask, confidence, blocked flag and the adapted model (the carried
        model unchanged when blocked).
    """
    carried = model
    frame = prepare_frame(image_bgr, model, params, params.default_superpixels)
    small, labels, n, bins, seed, check, model = (frame.small, frame.labels, frame.count, frame.bins, frame.seed,
                                                  frame.check, frame.model)  # fmt: skip
    first = model.frames == 0
    p = params.first_view() if first else params
    floor_hist = histogram_from_bins(bins[seed], n_bins(p)) if first else model.floor_hist
    extra = edge_log_odds(small, p) if p.edge_penalty > 0.0 else None
    above = extra < 0.0 if extra is not None and first and p.first_view_background_above_edge else None
    background_hist = _first_background(bins, floor_hist, p, above) if first else model.background_hist
    seeded = np.zeros(n, dtype=bool) if check.blocked else _seed_segments(labels, seed, n)
    floor = _classify(floor_hist, background_hist, bins, labels, n, p, extra) | seeded
    if p.grow_edge_max > 0.0 and not check.blocked:
        floor = edge_bounded_growth(small, labels, floor, seeded, p)
    if p.refit or p.use_texture:
        floor = _optional_passes(small, bins, labels, floor, seeded, p)
    mask_small = _clean(floor[labels], seed, p)
    if p.grabcut_iterations > 0 and not check.blocked:
        mask_small = _clean(grabcut_refine(small, mask_small, seed, p), seed, p)
    mask = full_mask(mask_small, image_bgr.shape[:2])
    if check.blocked:
        return blocked_result(mask, frame, carried)
    new_model = _adapted_model(model, bins, mask_small, params)
    return FloorResult(mask=mask, confidence=check.agreement, blocked=False, model=new_model)


def _optional_passes(
    small: NDArray[np.uint8],
    bins: NDArray[np.intp],
    labels: NDArray[np.int32],
    floor: NDArray[np.bool_],
    seeded: NDArray[np.bool_],
    params: FloorParams,
) -> NDArray[np.bool_]:
    """The off-by-default passes: a refit of both models to the first result, [S08]'s texture cue."""
    n = floor.shape[0]
    if params.refit:
        refit_floor = histogram_from_bins(bins[floor[labels]], n_bins(params))
        refit_background = histogram_from_bins(bins[~floor[labels]], n_bins(params))
        floor = _classify(refit_floor, refit_background, bins, labels, n, params) | seeded
    if params.use_texture:
        floor = floor & ~non_floor_from_texture(texture_boundaries(small, labels, params), seeded)
    return floor


def _adapted_model(
    model: FloorModel, bins: NDArray[np.intp], mask_small: NDArray[np.bool_], params: FloorParams
) -> FloorModel:
    """The model to carry: this frame's floor / non-floor colours, blended into a learned model."""
    new_floor = histogram_from_bins(bins[mask_small], n_bins(params))
    new_background = histogram_from_bins(bins[~mask_small], n_bins(params))
    if model.frames > 0:
        new_floor = blend_histograms(model.floor_hist, new_floor, params.adapt_rate)
        new_background = blend_histograms(model.background_hist, new_background, params.adapt_rate)
    return FloorModel(floor_hist=new_floor, background_hist=new_background, frames=model.frames + 1)


def _first_background(
    bins: NDArray[np.intp],
    floor_hist: NDArray[np.float64],
    params: FloorParams,
    above: NDArray[np.bool_] | None = None,
) -> NDArray[np.float64]:
    """Background colours of a first view: the top band's pixels that the floor histogram does not explain.

    With ``above`` (pixels above each column's first horizontal edge), those pixels count too.
    """
    region = np.zeros(bins.shape, dtype=bool)
    region[: max(1, round(bins.shape[0] * params.background_height))] = True
    if above is not None:
        region |= above
    T = entropy_threshold(floor_hist, params.entropy_scale)
    candidates = bins[region]
    return histogram_from_bins(candidates[floor_hist[candidates] <= T], n_bins(params))


def _classify(
    floor_hist: NDArray[np.float64],
    background_hist: NDArray[np.float64],
    bins: NDArray[np.intp],
    labels: NDArray[np.int32],
    n: int,
    params: FloorParams,
    extra: NDArray[np.float64] | None = None,
) -> NDArray[np.bool_]:
    """Superpixels whose mean log-likelihood ratio floor/background plus the position prior is positive."""
    uniform = 1.0 / n_bins(params)
    if params.smooth_histograms:
        floor_hist, background_hist = smooth_histogram(floor_hist, params), smooth_histogram(background_hist, params)
    floor_p = (1.0 - params.floor_mix) * floor_hist + params.floor_mix * uniform
    background_p = (1.0 - params.background_weight) * background_hist + params.background_weight * uniform
    ratio = np.log(floor_p / background_p)[bins]
    if extra is not None:
        ratio = ratio + extra
    sizes = np.maximum(np.bincount(labels.ravel(), minlength=n), 1)
    mean_ratio = np.bincount(labels.ravel(), weights=ratio.ravel(), minlength=n) / sizes
    rows = np.broadcast_to(np.arange(labels.shape[0], dtype=np.float64)[:, None], labels.shape)
    centre_row = np.bincount(labels.ravel(), weights=rows.ravel(), minlength=n) / sizes
    prior = params.prior_strength * (2.0 * (centre_row + 0.5) / labels.shape[0] - 1.0)
    out: NDArray[np.bool_] = mean_ratio + prior > 0.0
    return out


def _seed_segments(labels: NDArray[np.int32], seed: NDArray[np.bool_], n: int) -> NDArray[np.bool_]:
    """Superpixels lying mostly inside the seed trapezoid."""
    inside = np.bincount(labels[seed], minlength=n)
    sizes = np.bincount(labels.ravel(), minlength=n)
    out: NDArray[np.bool_] = inside * 2 > sizes
    return out


def _clean(mask: NDArray[np.bool_], seed: NDArray[np.bool_], params: FloorParams) -> NDArray[np.bool_]:
    """Close, keep what touches the seed region (else the bottom rows), fill small holes."""
    out = mask.astype(np.uint8)
    if params.close_px > 0:
        kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (params.close_px, params.close_px))
        out = np.asarray(cv2.morphologyEx(out, cv2.MORPH_CLOSE, kernel), dtype=np.uint8)
    if params.keep_connected:
        count, labels = cv2.connectedComponents(out, connectivity=4)
        comp = np.asarray(labels, dtype=np.intp)
        anchor = seed if (out[seed] > 0).any() else np.zeros_like(seed)
        keep = np.zeros(count, dtype=bool)
        keep[np.unique(comp[anchor])] = True
        keep[0] = False
        out = keep[comp].astype(np.uint8) if anchor.any() else out
    if params.hole_max_fraction > 0.0:
        out = _fill_holes(out, params.hole_max_fraction)
    result: NDArray[np.bool_] = out > 0
    return result


def _fill_holes(mask: NDArray[np.uint8], max_fraction: float) -> NDArray[np.uint8]:
    """Fill non-floor regions that touch no image border and are at most ``max_fraction`` of the image."""
    _, comp, stats, _ = cv2.connectedComponentsWithStats(1 - mask, connectivity=4)
    h, w = mask.shape
    left, top = stats[:, cv2.CC_STAT_LEFT], stats[:, cv2.CC_STAT_TOP]
    right, bottom = left + stats[:, cv2.CC_STAT_WIDTH], top + stats[:, cv2.CC_STAT_HEIGHT]
    inner = (left > 0) & (top > 0) & (right < w) & (bottom < h)
    fill = inner & (stats[:, cv2.CC_STAT_AREA] <= max_fraction * mask.size)
    out: NDArray[np.uint8] = np.where(fill[comp] & (mask == 0), 1, mask).astype(np.uint8)
    return out
