"""[S08] Sect. II-A floor segmentation, as the paper describes it.

1. Over-segment the image into superpixels.
2. Score every superpixel with Eq. 1 against the adaptive HSV floor histogram (initialised from
   the seed trapezoid on the first view) and the entropy threshold T; a score above
   ``score_threshold`` makes it "definitely floor".
3. Texture cue: across strong Sobel edges with a large texture change, the superpixel on the far
   side from a definite-floor superpixel is non-floor.
4. Recompute the histogram over the floor superpixels and label the remaining ones with Eq. 1.
5. Adapt: blend this frame's floor histogram into the carried one.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.floor_seed import blocked_result, full_mask, prepare_frame
from imgnav.perception.histogram import (
    blend_histograms,
    entropy_threshold,
    histogram_from_bins,
    membership_scores,
    n_bins,
)
from imgnav.perception.texture import non_floor_from_texture, texture_boundaries


def segment_floor_s08(image_bgr: NDArray[np.uint8], model: FloorModel, params: FloorParams) -> FloorResult:
    """Segment the floor with [S08] Sect. II-A's method (see the module docstring).

    Args:
        image_bgr: (H, W, 3) uint8 BGR image (already validated).
        model: the carried model; ``frames == 0`` initialises it from the seed trapezoid.
        params: floor parameters.

    Returns:
        The (H, W) floor mask, confidence, blocked flag and the adapted model (the carried
        model unchanged when blocked).
    """
    carried = model
    frame = prepare_frame(image_bgr, model, params, params.s08_superpixels)
    small, labels, n, bins, seed, check, model = (frame.small, frame.labels, frame.count, frame.bins, frame.seed,
                                                  frame.check, frame.model)  # fmt: skip
    first = model.frames == 0
    hist = histogram_from_bins(bins[seed], n_bins(params)) if first else model.floor_hist
    definite = _eq1_floor(hist, bins, labels, n, params)
    if not check.blocked:
        definite |= _seed_segments(labels, seed, n)
    non_floor = non_floor_from_texture(texture_boundaries(small, labels, params), definite)
    refit = histogram_from_bins(bins[definite[labels]], n_bins(params))
    floor = definite | (~non_floor & _eq1_floor(refit, bins, labels, n, params))
    mask = full_mask(floor[labels], image_bgr.shape[:2])
    if check.blocked:
        return blocked_result(mask, frame, carried)
    learned = histogram_from_bins(bins[floor[labels]], n_bins(params))
    adapted = learned if first else blend_histograms(model.floor_hist, learned, params.adapt_rate)
    new_model = FloorModel(floor_hist=adapted, background_hist=model.background_hist, frames=model.frames + 1)
    return FloorResult(mask=mask, confidence=check.agreement, blocked=False, model=new_model)


def _eq1_floor(
    hist: NDArray[np.float64], bins: NDArray[np.intp], labels: NDArray[np.int32], n: int, params: FloorParams
) -> NDArray[np.bool_]:
    """Superpixels whose [S08] Eq. 1 score under ``hist`` is above ``score_threshold``."""
    T = entropy_threshold(hist, params.entropy_scale)
    scores = membership_scores(hist[bins], labels, n, T)
    out: NDArray[np.bool_] = scores > params.score_threshold
    return out


def _seed_segments(labels: NDArray[np.int32], seed: NDArray[np.bool_], n: int) -> NDArray[np.bool_]:
    """Superpixels lying mostly inside the seed trapezoid."""
    inside = np.bincount(labels[seed], minlength=n)
    sizes = np.bincount(labels.ravel(), minlength=n)
    out: NDArray[np.bool_] = inside * 2 > sizes
    return out
