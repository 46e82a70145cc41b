"""Global image descriptors that survive low resolution and wide lenses (issue 23, item 2).

SIFT's detector finds few, small keypoints in a blurred 160x120 frame, and the ones it finds
are not the ones it finds in a sharp 320x240 map view; VLAD over them (:mod:`imgnav.localise.index`)
then compares two different samplings of the scene. Here every image is first brought to one
working size (``DenseParams.width_px``: the map's 320x240 views shrunk, a 160x120 query as it is),
and descriptors are computed where they are wanted instead of where a detector fires:

- :func:`dense_sift`: upright SIFT descriptors on a regular grid of keypoints (``step_px``
  apart, at each of ``sizes_px``), RootSIFT-transformed, only where the grid point's patch lies
  inside the valid area (:func:`valid_area`: the image circle of a fisheye, black borders
  excluded), all computed at once (vlfeat's dense-SIFT construction: about 3x faster than
  :func:`dense_rootsift`, OpenCV's SIFT on the same keypoints, with a mean cosine of 0.98 to it
  and the same recall on the validation set: 0.876 against 0.887); the index aggregates them
  by :func:`imgnav.localise.index.vlad` over their own vocabulary.
- :func:`colour_descriptor`: a small normalised histogram of the image's hue and saturation
  (and a grey-level histogram), square-rooted (Hellinger), a cue that needs no texture at all.
- :func:`thumbnail_descriptor`: the image shrunk to a few dozen pixels and patch-normalised
  (zero mean, unit norm per patch), the intensity pattern SeqSLAM compares.

Each returns one vector per image; :class:`DenseParams` holds the settings, chosen on the
validation variant of ``benchmarks/localise_hard.py`` (``--validation``), never on the reported set.
"""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

F32 = NDArray[np.float32]
U8 = NDArray[np.uint8]


@dataclass(frozen=True, slots=True)
class DenseParams:
    """Settings of the dense descriptors (pixels are at the working size)."""

    width_px: int = 160  # working width: every image (map view and query) resized to it, aspect kept
    step_px: int = 4  # grid spacing
    sizes_px: tuple[float, ...] = (6.0,)  # keypoint diameters (OpenCV size; the window is about 6x it)
    query_crop: float = 0.8  # a query is also described by its centre this fraction wide (1: not)


def centre_crop(image: U8, fraction: float) -> U8:
    """The centre ``fraction`` of an image's width and height (the whole image at 1)."""
    if fraction >= 1.0:
        return image
    h, w = image.shape[:2]
    cw, ch = max(1, round(w * fraction)), max(1, round(h * fraction))
    x0, y0 = (w - cw) // 2, (h - ch) // 2
    return image[y0 : y0 + ch, x0 : x0 + cw]


def working_grey(image: U8, width_px: int) -> U8:
    """The image in grey at ``width_px`` wide (aspect kept; INTER_AREA shrinking, linear enlarging)."""
    grey = cv2.cvtColor(image, cv2.COLOR_BGR2GRAY) if image.ndim == 3 else image
    h, w = grey.shape[:2]
    if w == width_px:
        return np.asarray(grey, np.uint8)
    height = max(1, round(h * width_px / w))
    interp = cv2.INTER_AREA if width_px < w else cv2.INTER_LINEAR
    return np.asarray(cv2.resize(grey, (width_px, height), interpolation=interp), np.uint8)


def valid_area(grey: U8, dark: int = 6) -> NDArray[np.bool_]:
    """Pixels inside the picture: all of it, unless its corners are black (a fisheye's image circle).

    With black corners (each corner patch's mean below ``dark``), the valid area is the largest
    bright connected region, filled.
    """
    h, w = grey.shape[:2]
    c = max(2, min(h, w) // 16)
    corners = [grey[:c, :c], grey[:c, -c:], grey[-c:, :c], grey[-c:, -c:]]
    if not all(float(p.mean()) < dark for p in corners):
        return np.ones((h, w), bool)
    bright = (grey > dark).astype(np.uint8)
    n, labels, stats, _ = cv2.connectedComponentsWithStats(bright)
    if n <= 1:
        return np.zeros((h, w), bool)
    big = 1 + int(np.argmax(stats[1:, cv2.CC_STAT_AREA]))
    region = (labels == big).astype(np.uint8)
    contours, _ = cv2.findContours(region, cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_SIMPLE)
    filled = np.zeros((h, w), np.uint8)
    cv2.drawContours(filled, contours, -1, 1, -1)
    return filled.astype(bool)


def grid_points(shape: tuple[int, int], step_px: int, size_px: float, valid: NDArray[np.bool_] | None = None
                ) -> NDArray[np.float32]:  # fmt: skip
    """(N, 2) x, y of a regular grid whose patches (half a keypoint size around) lie in the image and ``valid``."""
    h, w = shape
    margin = max(1.0, size_px / 2.0)
    axes = []
    for extent in (w, h):
        span = extent - 1 - 2.0 * margin
        if span < 0:
            return np.zeros((0, 2), np.float32)
        n = int(span // step_px) + 1
        axes.append(margin + (span - (n - 1) * step_px) / 2.0 + step_px * np.arange(n, dtype=np.float32))
    gx, gy = np.meshgrid(*axes)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1).astype(np.float32)
    if valid is not None and len(pts):
        r = int(np.ceil(margin))
        ok = np.ones(len(pts), bool)
        for dx, dy in ((-r, -r), (r, -r), (-r, r), (r, r), (0, 0)):
            x = np.clip(np.rint(pts[:, 0] + dx).astype(int), 0, w - 1)
            y = np.clip(np.rint(pts[:, 1] + dy).astype(int), 0, h - 1)
            ok &= valid[y, x]
        pts = pts[ok]
    return pts


_SIFT = cv2.SIFT.create()


def dense_rootsift(grey: U8, step_px: int, sizes_px: tuple[float, ...], valid: NDArray[np.bool_] | None = None
                   ) -> F32:  # fmt: skip
    """(N, 128) RootSIFT descriptors of upright keypoints on a grid, at each size, inside ``valid``."""
    keypoints = [cv2.KeyPoint(float(x), float(y), float(s), 0.0)
                 for s in sizes_px for x, y in grid_points(grey.shape[:2], step_px, s, valid)]  # fmt: skip
    if not keypoints:
        return np.zeros((0, 128), np.float32)
    _kps, desc = _SIFT.compute(grey, keypoints)
    if desc is None or not len(desc):
        return np.zeros((0, 128), np.float32)
    d = np.asarray(desc, np.float32)
    return np.asarray(np.sqrt(d / np.maximum(d.sum(axis=1, keepdims=True), 1e-6)), np.float32)


def colour_descriptor(image: U8, width_px: int = 160, hue_bins: int = 8, sat_bins: int = 3, grey_bins: int = 8,
                      valid: NDArray[np.bool_] | None = None) -> F32:  # fmt: skip
    """Unit vector of the square-rooted hue x saturation and grey histograms (Hellinger kernel as a cosine)."""
    small = image
    h, w = image.shape[:2]
    if w != width_px:
        size = (width_px, max(1, round(h * width_px / w)))
        small = np.asarray(cv2.resize(image, size, interpolation=cv2.INTER_AREA), np.uint8)
    mask = None if valid is None else valid.astype(np.uint8)
    if small.ndim == 3:
        hsv = cv2.cvtColor(small, cv2.COLOR_BGR2HSV)
        hs = cv2.calcHist([hsv], [0, 1], mask, [hue_bins, sat_bins], [0, 180, 0, 256]).ravel()
        grey = cv2.cvtColor(small, cv2.COLOR_BGR2GRAY)
    else:
        hs = np.zeros(hue_bins * sat_bins, np.float32)
        grey = small
    g = cv2.calcHist([grey], [0], mask, [grey_bins], [0, 256]).ravel()
    parts = []
    for hist in (hs, g):
        total = float(hist.sum())
        parts.append(np.sqrt(hist / total) if total > 0 else hist)
    v = np.concatenate(parts).astype(np.float32)
    n = float(np.linalg.norm(v))
    return v / n if n > 0 else v


def thumbnail_descriptor(grey: U8, width_px: int = 32, patch_px: int = 8) -> F32:
    """The image shrunk to ``width_px`` wide, each ``patch_px`` square normalised (zero mean), as a unit vector."""
    h, w = grey.shape[:2]
    height = max(patch_px, round(h * width_px / w) // patch_px * patch_px)
    t = np.asarray(cv2.resize(grey, (width_px, height), interpolation=cv2.INTER_AREA), np.float32)
    blocks = t.reshape(height // patch_px, patch_px, width_px // patch_px, patch_px)
    blocks = blocks - blocks.mean(axis=(1, 3), keepdims=True)
    norms = np.sqrt((blocks * blocks).sum(axis=(1, 3), keepdims=True))
    blocks = blocks / np.maximum(norms, 1e-6)
    v = np.asarray(blocks.ravel(), np.float32)
    n = float(np.linalg.norm(v))
    return np.asarray(v / n, np.float32) if n > 0 else v


__all__ = ["DenseParams", "centre_crop", "colour_descriptor", "dense_rootsift", "grid_points", "thumbnail_descriptor",
           "valid_area", "working_grey"]  # fmt: skip


def _triangle(half_px: float) -> NDArray[np.float32]:
    r = int(np.ceil(half_px))
    t = 1.0 - np.abs(np.arange(-r, r + 1, dtype=np.float32)) / np.float32(half_px)
    return np.maximum(t, 0.0).astype(np.float32)


def dense_sift(grey: U8, step_px: int, sizes_px: tuple[float, ...], valid: NDArray[np.bool_] | None = None) -> F32:
    """(N, 128) RootSIFT-like descriptors on a grid, computed for all points at once (about 1 ms at 160x120).

    SIFT's descriptor of an upright keypoint of diameter ``size`` (Lowe 2004; OpenCV's layout:
    4 x 4 cells of ``1.5 size`` pixels, 8 orientations, bilinear in space and orientation,
    normalised, clipped at 0.2, renormalised), built as vlfeat's dense SIFT does: the gradient
    magnitude split into 8 orientation planes, each filtered once with the cells' bilinear
    (triangle) kernel and sampled at the cell centres, the Gaussian window applied per cell
    rather than per pixel. RootSIFT-transformed (L1 normalised, square-rooted).
    """
    g = cv2.GaussianBlur(grey.astype(np.float32), (0, 0), 1.52)  # OpenCV SIFT's base layer: sigma 1.6 over 0.5
    gx = cv2.Sobel(g, cv2.CV_32F, 1, 0, ksize=1)
    gy = cv2.Sobel(g, cv2.CV_32F, 0, 1, ksize=1)
    mag = np.sqrt(gx * gx + gy * gy)
    pos = (np.arctan2(-gy, gx) % (2.0 * np.pi)) * (8.0 / (2.0 * np.pi))
    lo = np.floor(pos).astype(np.int32) % 8
    frac = (pos - np.floor(pos)).astype(np.float32)
    planes = np.zeros((8, *grey.shape[:2]), np.float32)
    for b in range(8):
        planes[b] = np.where(lo == b, mag * (1.0 - frac), 0.0) + np.where((lo + 1) % 8 == b, mag * frac, 0.0)
    h, w = grey.shape[:2]
    out = []
    for size in sizes_px:
        pts = grid_points((h, w), step_px, size, valid)
        if not len(pts):
            continue
        cell = 1.5 * size  # OpenCV: 3 x scale, scale = size / 2
        kernel = _triangle(cell)
        binned = np.stack([cv2.sepFilter2D(p, -1, kernel, kernel, borderType=cv2.BORDER_CONSTANT) for p in planes])
        offsets = (np.arange(4, dtype=np.float32) - 1.5) * cell
        window = np.exp(-((np.arange(4) - 1.5)[:, None] ** 2 + (np.arange(4) - 1.5)[None, :] ** 2) / 8.0)
        ys = np.rint(pts[:, 1, None] + offsets[None, :]).astype(np.int64)  # (N, 4) rows of the cell centres
        xs = np.rint(pts[:, 0, None] + offsets[None, :]).astype(np.int64)
        inside_y, inside_x = (ys >= 0) & (ys < h), (xs >= 0) & (xs < w)
        yc, xc = np.clip(ys, 0, h - 1), np.clip(xs, 0, w - 1)
        d = binned[:, yc[:, :, None], xc[:, None, :]]  # (8, N, 4 rows, 4 cols)
        d = d * (inside_y[:, :, None] & inside_x[:, None, :])[None] * window[None, None].astype(np.float32)
        flat = np.asarray(np.transpose(d, (1, 2, 3, 0)).reshape(len(pts), 128), np.float32)  # OpenCV's order
        flat = np.minimum(flat / np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1e-9), 0.2)
        out.append(np.asarray(flat / np.maximum(np.linalg.norm(flat, axis=1, keepdims=True), 1e-9), np.float32))
    if not out:
        return np.zeros((0, 128), np.float32)
    d = np.vstack(out)
    return np.asarray(np.sqrt(d / np.maximum(d.sum(axis=1, keepdims=True), 1e-9)), np.float32)
