"""The texture cue of [S08] Sect. II-A: floor/non-floor boundaries are edges across which texture changes.

[S08]: "The texture-based segmenter finds possible boundaries between the ground and non-ground
regions by identifying edges across which large changes in image texture take place (using an
Sobel operator). Texture information is measured at regular intervals in small patches on both
sides along each edge. If there is a large difference in texture between two patches, and one of
the patches is in a super-pixel marked as definitely floor and the second does not, then the
second super-pixel is labelled as non-floor. Texture here primarily refers to the mean RGB value
and the variance of intensity."
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams


@dataclass(frozen=True, slots=True, eq=False)
class TextureBoundaries:
    """Patch pairs straddling strong edges whose textures differ.

    Attributes:
        side_a: (N,) int32 superpixel label of the patch on the gradient's positive side.
        side_b: (N,) int32 superpixel label of the patch on the other side.
    """

    side_a: NDArray[np.int32]
    side_b: NDArray[np.int32]


def texture_boundaries(
    image_bgr: NDArray[np.uint8], labels: NDArray[np.int32], params: FloorParams
) -> TextureBoundaries:
    """Find patch pairs across strong Sobel edges with a large texture difference.

    Edge pixels (Sobel magnitude above ``edge_threshold``) are sampled on a grid of step
    ``edge_step_px``; at each, two (2r+1)^2 patches ``patch_offset_px`` either side along the
    gradient are compared by mean RGB (Euclidean distance) and intensity variance (ratio).

    Args:
        image_bgr: (H, W, 3) uint8 BGR image.
        labels: (H, W) int32 superpixel labels.
        params: edge and patch knobs.

    Returns:
        The superpixel labels on both sides of every differing pair.
    """
    gray = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY).astype(np.float32)
    gx = cv2.Sobel(gray, cv2.CV_32F, 1, 0, ksize=3)
    gy = cv2.Sobel(gray, cv2.CV_32F, 0, 1, ksize=3)
    magnitude = np.hypot(gx, gy)
    step = params.edge_step_px
    sub = magnitude[::step, ::step] > params.edge_threshold
    ys, xs = np.nonzero(sub)
    ys, xs = ys * step, xs * step
    norm = magnitude[ys, xs]
    ny, nx = gy[ys, xs] / norm, gx[ys, xs] / norm
    h, w = gray.shape
    o = params.patch_offset_px
    ya = np.clip(np.rint(ys + o * ny), 0, h - 1).astype(np.intp)
    xa = np.clip(np.rint(xs + o * nx), 0, w - 1).astype(np.intp)
    yb = np.clip(np.rint(ys - o * ny), 0, h - 1).astype(np.intp)
    xb = np.clip(np.rint(xs - o * nx), 0, w - 1).astype(np.intp)
    mean_rgb, variance = _patch_statistics(image_bgr, gray, params.patch_radius_px)
    rgb_distance = np.linalg.norm(mean_rgb[ya, xa] - mean_rgb[yb, xb], axis=1)
    va, vb = variance[ya, xa] + 1.0, variance[yb, xb] + 1.0
    var_ratio = np.maximum(va, vb) / np.minimum(va, vb)
    differ = (rgb_distance > params.texture_rgb_threshold) | (var_ratio > params.texture_var_ratio)
    return TextureBoundaries(side_a=labels[ya, xa][differ], side_b=labels[yb, xb][differ])


def _patch_statistics(
    image_bgr: NDArray[np.uint8], gray: NDArray[np.float32], radius: int
) -> tuple[NDArray[np.float32], NDArray[np.float32]]:
    """Per-pixel mean BGR (H, W, 3) and intensity variance (H, W) over a (2r+1)^2 patch."""
    size = (2 * radius + 1, 2 * radius + 1)
    mean_rgb = np.asarray(cv2.blur(image_bgr.astype(np.float32), size), dtype=np.float32)
    mean = np.asarray(cv2.blur(gray, size), dtype=np.float32)
    mean_sq = np.asarray(cv2.blur(gray * gray, size), dtype=np.float32)
    variance = np.maximum(mean_sq - mean * mean, np.float32(0.0))
    return mean_rgb, variance


def non_floor_from_texture(boundaries: TextureBoundaries, definite_floor: NDArray[np.bool_]) -> NDArray[np.bool_]:
    """[S08] II-A: a superpixel across a texture boundary from a definite-floor superpixel is non-floor.

    Args:
        boundaries: patch pairs from :func:`texture_boundaries`.
        definite_floor: (n_segments,) bool, the superpixels already labelled floor.

    Returns:
        (n_segments,) bool, the superpixels labelled non-floor (never a definite-floor one).
    """
    non_floor = np.zeros_like(definite_floor)
    a, b = boundaries.side_a, boundaries.side_b
    floor_a, floor_b = definite_floor[a], definite_floor[b]
    non_floor[b[floor_a & ~floor_b]] = True
    non_floor[a[floor_b & ~floor_a]] = True
    return non_floor
