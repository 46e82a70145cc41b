"""The adaptive HSV colour histogram of the floor and the membership score, [S08] Sect. II-A Eq. 1.

[S08] models the floor's colours with an adaptive Hue-Saturation-Value histogram ([S08] ref. [13]),
scores each superpixel by Eq. 1 against a threshold derived from the histogram's entropy, and
re-estimates the histogram from the floor it found. The functions here are that model; the floor
methods in ``floor_s08.py`` and ``floor_default.py`` compose them.

A histogram is a flat ``(n_bins,)`` float64 array of probabilities (sums to 1) over the bins of
:func:`hsv_bins_from_image`, bin ``(h * n_s + s) * n_v + v``.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams

#: OpenCV's 8-bit hue range is 0..179 (degrees / 2); saturation and value are 0..255.
_HUE_LEVELS = 180
_SV_LEVELS = 256


def n_bins(params: FloorParams) -> int:
    """Number of bins of the flattened HSV histogram."""
    return params.hist_bins_h * params.hist_bins_s * params.hist_bins_v


def hsv_bins_from_image(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.intp]:
    """Bin index of every pixel's (h, s, v) tuple.

    Args:
        image_bgr: (H, W, 3) uint8 BGR image.
        params: bin counts ``hist_bins_h/s/v``.

    Returns:
        (H, W) intp bin indices in ``[0, n_bins)``.
    """
    hsv = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2HSV).astype(np.intp)
    h = hsv[..., 0] * params.hist_bins_h // _HUE_LEVELS
    s = hsv[..., 1] * params.hist_bins_s // _SV_LEVELS
    v = hsv[..., 2] * params.hist_bins_v // _SV_LEVELS
    out: NDArray[np.intp] = (h * params.hist_bins_s + s) * params.hist_bins_v + v
    return out


def histogram_from_bins(bins: NDArray[np.intp], size: int) -> NDArray[np.float64]:
    """Normalised histogram of bin indices; uniform when ``bins`` is empty.

    Args:
        bins: (N,) or (H, W) bin indices.
        size: number of bins.

    Returns:
        (size,) float64 probabilities summing to 1.
    """
    counts = np.bincount(bins.ravel(), minlength=size).astype(np.float64)
    total = counts.sum()
    if total == 0.0:
        return np.full(size, 1.0 / size)
    out: NDArray[np.float64] = counts / total
    return out


def entropy_threshold(histogram: NDArray[np.float64], scale: float) -> float:
    """The threshold T of [S08] Eq. 1, derived from the histogram's entropy.

    [S08] says only that T is "determined based on the entropy of the histogram". The rule used
    here: with Shannon entropy E = -sum p log p (nats), exp(E) is the histogram's effective number
    of occupied bins (perplexity), and a bin counts as floor colour when it holds at least
    ``scale`` times the mass of one such bin: ``T = scale * exp(-E)``. A peaked histogram (low E)
    gives a high T; a spread-out one a low T.

    Args:
        histogram: (n_bins,) probabilities summing to 1.
        scale: the fraction of an "average occupied bin" a bin must hold (``FloorParams.entropy_scale``).

    Returns:
        T, a probability threshold in (0, 1].
    """
    p = histogram[histogram > 0.0]
    entropy = float(-(p * np.log(p)).sum())
    return scale * float(np.exp(-entropy))


def membership_scores(
    probabilities: NDArray[np.float64], labels: NDArray[np.int32], n_segments: int, T: float
) -> NDArray[np.float64]:
    """[S08] Eq. 1: X(S_i) = (1/|S_i|) sum_{p_j in S_i} U(H(p_j) - T) for every superpixel S_i.

    U is the Heaviside step with U(0) = 0: a pixel votes for floor when its bin's probability
    H(p_j) is strictly above T.

    Args:
        probabilities: (H, W) float64, H(p_j): the histogram probability of each pixel's bin.
        labels: (H, W) int32 superpixel index of each pixel, in ``[0, n_segments)``.
        n_segments: number of superpixels.
        T: the threshold (see :func:`entropy_threshold`).

    Returns:
        (n_segments,) float64 scores in [0, 1]; 0 for an empty superpixel.
    """
    votes = (probabilities > T).astype(np.float64)
    sums = np.bincount(labels.ravel(), weights=votes.ravel(), minlength=n_segments)
    sizes = np.bincount(labels.ravel(), minlength=n_segments)
    out: NDArray[np.float64] = sums / np.maximum(sizes, 1)
    return out


def blend_histograms(carried: NDArray[np.float64], new: NDArray[np.float64], rate: float) -> NDArray[np.float64]:
    """Adapt the carried histogram towards this frame's: ``(1 - rate) * carried + rate * new``.

    Args:
        carried: (n_bins,) the model from earlier frames.
        new: (n_bins,) this frame's histogram.
        rate: learning rate in [0, 1] (``FloorParams.adapt_rate``).

    Returns:
        (n_bins,) the blended histogram, renormalised.
    """
    mixed = (1.0 - rate) * carried + rate * new
    out: NDArray[np.float64] = mixed / mixed.sum()
    return out


def smooth_histogram(histogram: NDArray[np.float64], params: FloorParams) -> NDArray[np.float64]:
    """Spread each bin's mass to its neighbours (weights 1/4, 1/2, 1/4 along h, s and v; hue wraps).

    Neighbouring HSV bins are similar colours, so a floor seen under slightly different light
    still scores; used by the default method.

    Args:
        histogram: (n_bins,) probabilities.
        params: the bin counts.

    Returns:
        (n_bins,) smoothed probabilities summing to 1.
    """
    grid = histogram.reshape(params.hist_bins_h, params.hist_bins_s, params.hist_bins_v)
    grid = 0.5 * grid + 0.25 * (np.roll(grid, 1, axis=0) + np.roll(grid, -1, axis=0))
    for axis in (1, 2):
        padded = np.concatenate([grid.take([0], axis=axis), grid, grid.take([-1], axis=axis)], axis=axis)
        size = grid.shape[axis]
        grid = 0.5 * grid + 0.25 * (padded.take(range(size), axis=axis) + padded.take(range(2, size + 2), axis=axis))
    out: NDArray[np.float64] = (grid / grid.sum()).ravel()
    return out
