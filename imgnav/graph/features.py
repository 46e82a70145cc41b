"""SIFT features of stored views and ratio-test matching ([S08] II-C, [M07] II)."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import Features
from imgnav.params import FeatureParams


class SiftExtractor:
    """OpenCV SIFT with the params' feature count and contrast threshold (one detector, reused)."""

    def __init__(self, params: FeatureParams) -> None:
        self.params = params
        self._sift = cv2.SIFT.create(nfeatures=params.max_features, contrastThreshold=params.contrast_threshold)

    def __call__(self, image_bgr: NDArray[np.uint8], mask: NDArray[np.uint8] | None = None) -> Features:
        """Keypoints and uint8 descriptors of a BGR (or grey) image."""
        grey = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY) if image_bgr.ndim == 3 else image_bgr
        keypoints, descriptors = self._sift.detectAndCompute(grey, mask)
        if descriptors is None or not keypoints:
            return Features(np.zeros((0, 6), np.float32), np.zeros((0, 128), np.uint8))
        kp = np.array([(k.pt[0], k.pt[1], k.size, k.angle, k.response, k.octave) for k in keypoints], np.float32)
        desc = np.clip(np.rint(descriptors), 0, 255).astype(np.uint8)
        return Features(kp, desc)


def descriptor_matrix(features: Features, root_sift: bool) -> NDArray[np.float32]:
    """Float descriptors for matching; RootSIFT (L1 normalise, square root) when asked."""
    d = features.descriptors.astype(np.float32)
    if root_sift:
        d = np.sqrt(d / np.maximum(d.sum(axis=1, keepdims=True), 1e-6))
    return d


_MATCHER = cv2.BFMatcher(cv2.NORM_L2)


def ratio_matches(query: NDArray[np.float32], train: NDArray[np.float32], ratio: float) -> NDArray[np.int64]:
    """Lowe's ratio test ([M07] II): (M, 2) index pairs (query, train), one per query keypoint at most.

    A train keypoint claimed by several query keypoints keeps only its best (a one-to-one set,
    as the essential-matrix fit needs).
    """
    if len(query) < 2 or len(train) < 2:
        return np.zeros((0, 2), np.int64)
    knn = _MATCHER.knnMatch(query, train, k=2)
    rows = [(m[0].queryIdx, m[0].trainIdx, m[0].distance)
            for m in knn if len(m) == 2 and m[0].distance < ratio * m[1].distance]  # fmt: skip
    if not rows:
        return np.zeros((0, 2), np.int64)
    arr = np.array(rows, dtype=np.float64)
    order = np.argsort(arr[:, 2], kind="stable")
    _, first = np.unique(arr[order, 1], return_index=True)
    keep = np.sort(order[first])
    return arr[keep, :2].astype(np.int64)


__all__ = ["SiftExtractor", "descriptor_matrix", "ratio_matches"]
