"""The seed trapezoid in front of the robot, the working resolution, and the blocked-ahead test ([S08] II-A).

[S08] II-A initialises the floor histogram "by assuming that a small region directly in front of
the robot is open space and that hence a trapezoidal region near the bottom of the initial view
can be marked as a part of the ground plane". When that assumption fails (an obstacle fills the
seed) the obstacle must not be learned as floor: :func:`seed_check` detects it.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams, SuperpixelAlgorithm
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.histogram import entropy_threshold, hsv_bins_from_image
from imgnav.perception.superpixels import superpixels_from_image


def seed_mask(shape_hw: tuple[int, int], params: FloorParams) -> NDArray[np.bool_]:
    """The trapezoid at the bottom centre of the view, [S08] II-A.

    Args:
        shape_hw: (H, W) of the image.
        params: ``seed_bottom_width``, ``seed_top_width`` (fractions of W), ``seed_height`` (of H).

    Returns:
        (H, W) bool, True inside the trapezoid.
    """
    h, w = shape_hw
    ys, xs = np.mgrid[0:h, 0:w]
    top = h * (1.0 - params.seed_height)
    t = np.clip((ys + 0.5 - top) / max(h - top, 1.0), 0.0, 1.0)  # 0 at the top edge, 1 at the bottom
    half = 0.5 * w * (params.seed_top_width + t * (params.seed_bottom_width - params.seed_top_width))
    out: NDArray[np.bool_] = (ys + 0.5 >= top) & (np.abs(xs + 0.5 - 0.5 * w) <= half)
    return out


def work_image(image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.uint8]:
    """The image scaled (area-averaged) to ``work_width_px`` wide; unchanged if already narrower."""
    h, w = image_bgr.shape[:2]
    if w <= params.work_width_px:
        return image_bgr
    size = (params.work_width_px, max(1, round(h * params.work_width_px / w)))
    out = np.asarray(cv2.resize(image_bgr, size, interpolation=cv2.INTER_AREA), dtype=np.uint8)
    return out


def full_mask(mask_small: NDArray[np.bool_], shape_hw: tuple[int, int]) -> NDArray[np.bool_]:
    """Scale a working-resolution mask back to the input size (bilinear, then threshold at 1/2)."""
    h, w = shape_hw
    if mask_small.shape == (h, w):
        return mask_small
    up = np.asarray(
        cv2.resize(mask_small.astype(np.uint8) * 255, (w, h), interpolation=cv2.INTER_LINEAR), dtype=np.uint8
    )
    out: NDArray[np.bool_] = up > 127
    return out


@dataclass(frozen=True, slots=True)
class SeedCheck:
    """Whether the seed region can be trusted as floor in this frame.

    Attributes:
        blocked: the seed is not floor: it disagrees with the carried model or is split by an edge.
        agreement: 0..1, the fraction of seed pixels the model calls floor (1 - the split
            measure on a first frame).
        new_floor: the seed disagrees with the model but so does the whole image, frame after
            frame: the robot is on a different floor, and the model is re-initialised from the seed.
        unseen_streak: frames running in which no floor of the known colour was in view.
    """

    blocked: bool
    agreement: float
    new_floor: bool
    unseen_streak: int = 0


def seed_check(
    image_bgr: NDArray[np.uint8],
    bins: NDArray[np.intp],
    seed: NDArray[np.bool_],
    model: FloorModel,
    params: FloorParams,
) -> SeedCheck:
    """Test the seed trapezoid against the carried model, or for a strong split on a first frame.

    With a learned model, the agreement is the fraction of seed pixels whose histogram bin holds
    more than the model's entropy threshold T; below ``blocked_agreement`` the seed is blocked,
    unless under ``new_floor_agreement`` of the whole image agrees either, in ``new_floor_frames``
    frames running: no floor of the known colour has been in view for a while, so the floor itself
    has changed (a new room) rather than an obstacle filling one stop's views, and the caller
    re-initialises the model from the seed.
    On a first frame (nothing learned) the seed is blocked when its upper and lower halves, or its
    left and right halves, differ in mean colour by more than ``texture_rgb_threshold``: the
    seed is then split by a strong boundary ([S08]'s texture cue).

    Args:
        image_bgr: (H, W, 3) uint8 working image.
        bins: (H, W) HSV bin of each pixel.
        seed: (H, W) bool seed trapezoid.
        model: the carried model (``frames == 0`` for a first frame).
        params: thresholds.

    Returns:
        The verdict and the agreement.
    """
    if model.frames > 0:
        T = entropy_threshold(model.floor_hist, params.entropy_scale)
        votes = model.floor_hist[bins] > T
        agreement = float(votes[seed].mean())
        if agreement >= params.blocked_agreement:
            return SeedCheck(blocked=False, agreement=agreement, new_floor=False)
        unseen = float(votes.mean()) < params.new_floor_agreement
        streak = model.unseen_streak + 1 if unseen else 0
        new_floor = streak >= params.new_floor_frames
        return SeedCheck(blocked=not new_floor, agreement=agreement, new_floor=new_floor, unseen_streak=streak)
    ys, xs = np.nonzero(seed)
    colours = image_bgr[ys, xs].astype(np.float64)
    split = 0.0
    for coordinate in (ys, xs):
        lower = coordinate < np.median(coordinate)
        if lower.any() and (~lower).any():
            distance = float(np.linalg.norm(colours[lower].mean(axis=0) - colours[~lower].mean(axis=0)))
            split = max(split, distance / params.texture_rgb_threshold)
    agreement = float(np.clip(1.0 - 0.5 * split, 0.0, 1.0))
    return SeedCheck(blocked=split > 1.0, agreement=agreement, new_floor=False)


@dataclass(frozen=True, slots=True, eq=False)
class PreparedFrame:
    """What both methods compute first: the working image, its superpixels and HSV bins, the seed
    and its check, and the model to start from (emptied when the floor has changed)."""

    small: NDArray[np.uint8]
    labels: NDArray[np.int32]
    count: int
    bins: NDArray[np.intp]
    seed: NDArray[np.bool_]
    check: SeedCheck
    model: FloorModel


def prepare_frame(image_bgr: NDArray[np.uint8], model: FloorModel, params: FloorParams,
                  algorithm: SuperpixelAlgorithm) -> PreparedFrame:  # fmt: skip
    """Scale the image to the working width, over-segment it, bin its colours and test the seed."""
    small = work_image(image_bgr, params)
    labels, n = superpixels_from_image(small, params, algorithm)
    bins = hsv_bins_from_image(small, params)
    seed = seed_mask(labels.shape, params)
    check = seed_check(small, bins, seed, model, params)
    return PreparedFrame(small, labels, n, bins, seed, check, FloorModel.empty(params) if check.new_floor else model)


def blocked_result(mask: NDArray[np.bool_], frame: PreparedFrame, carried: FloorModel) -> FloorResult:
    """A blocked frame: its mask, low confidence, and the carried model with only its streak moved."""
    kept = dataclasses.replace(carried, unseen_streak=frame.check.unseen_streak)
    return FloorResult(mask=mask, confidence=frame.check.agreement, blocked=True, model=kept)
