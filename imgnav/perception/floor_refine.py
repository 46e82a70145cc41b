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
    cv2.grabCut(image, init, None, bgd, fgd, params.grabcut_iterations, cv2.GC_INIT_WITH_MASK)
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
