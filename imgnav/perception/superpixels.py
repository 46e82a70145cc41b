"""Over-segmentation into superpixels, [S08] Sect. II-A ("contiguous regions with fairly uniform colour").

[S08] uses Felzenszwalb-Huttenlocher graph segmentation ([S08] ref. [12]). ``cv2.ximgproc`` offers
that (``GRAPH``) and three faster grid-seeded algorithms (SEEDS, SLIC, ScanSegment); which one a
method uses is a :class:`~imgnav.params.SuperpixelAlgorithm` in :class:`~imgnav.params.FloorParams`
(see ``benchmarks/floor_eval.py --superpixels`` for the measured trade-off).
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams, SuperpixelAlgorithm


def superpixels_from_image(
    image_bgr: NDArray[np.uint8], params: FloorParams, algorithm: SuperpixelAlgorithm
) -> tuple[NDArray[np.int32], int]:
    """Over-segment an image into superpixels.

    Args:
        image_bgr: (H, W, 3) uint8 BGR image (already at the working resolution).
        params: superpixel size and algorithm knobs.
        algorithm: which ``cv2.ximgproc`` algorithm to run.

    Returns:
        (labels, n): (H, W) int32 labels in ``[0, n)`` (consecutive) and the number of superpixels.
    """
    if algorithm is SuperpixelAlgorithm.GRAPH:
        raw = _graph_labels(image_bgr, params)
    elif algorithm is SuperpixelAlgorithm.SLIC:
        raw = _slic_labels(image_bgr, params)
    elif algorithm is SuperpixelAlgorithm.SEEDS:
        raw = _seeds_labels(image_bgr, params)
    else:
        raw = _scan_labels(image_bgr, params)
    _, inverse = np.unique(raw, return_inverse=True)
    labels: NDArray[np.int32] = np.asarray(inverse, dtype=np.int32).reshape(raw.shape)
    return labels, int(labels.max()) + 1


def _graph_labels(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.int32]:
    segmenter = cv2.ximgproc.segmentation.createGraphSegmentation(
        sigma=params.graph_sigma, k=params.graph_k, min_size=params.graph_min_size_px
    )
    out: NDArray[np.int32] = segmenter.processImage(image_bgr).astype(np.int32)
    return out


def _slic_labels(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.int32]:
    lab = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2LAB)
    slic = cv2.ximgproc.createSuperpixelSLIC(lab, algorithm=cv2.ximgproc.SLICO, region_size=params.superpixel_size_px)
    slic.iterate(params.superpixel_iterations)
    out: NDArray[np.int32] = slic.getLabels().astype(np.int32)
    return out


def _seeds_labels(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.int32]:
    h, w = image_bgr.shape[:2]
    count = max(1, (h * w) // (params.superpixel_size_px**2))
    hsv = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2HSV)
    seeds = cv2.ximgproc.createSuperpixelSEEDS(w, h, 3, count, num_levels=4, prior=2, histogram_bins=5)
    seeds.iterate(hsv, params.superpixel_iterations)
    out: NDArray[np.int32] = seeds.getLabels().astype(np.int32)
    return out


def _scan_labels(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.int32]:
    h, w = image_bgr.shape[:2]
    count = max(1, (h * w) // (params.superpixel_size_px**2))
    scan = cv2.ximgproc.createScanSegment(w, h, count, slices=1, merge_small=True)
    scan.iterate(image_bgr)
    out: NDArray[np.int32] = np.asarray(scan.getLabels(), dtype=np.int32)
    return out
