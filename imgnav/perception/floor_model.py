"""The records of floor segmentation: the adaptive floor model and a frame's result ([S08] Sect. II-A)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams
from imgnav.perception.histogram import (
    blend_histograms,
    entropy_threshold,
    histogram_from_bins,
    hsv_bins_from_image,
    n_bins,
)


@dataclass(frozen=True, slots=True, eq=False)
class DrivenColours:
    """A session's floor colours learned from its own driving (``imgnav.perception.floor_adapt``).

    Attributes:
        floor_hist: (n_bins,) float64 HSV histogram of pixels the robot later drove over, summing to 1.
        background_hist: (n_bins,) float64 HSV histogram of pixels the network is sure are not floor.
        pixels: driven-over pixels learned so far.
    """

    floor_hist: NDArray[np.float64]
    background_hist: NDArray[np.float64]
    pixels: int


@dataclass(frozen=True, slots=True)
class FloorModel:
    """The adaptive state carried from frame to frame of one session.

    Attributes:
        floor_hist: (n_bins,) float64 HSV histogram of the floor, probabilities summing to 1.
        background_hist: (n_bins,) float64 HSV histogram of the non-floor (default method only;
            uniform for [S08]'s method, which has no background model).
        frames: number of frames the model has learned from; 0 = nothing learned yet (the next
            frame initialises it from the seed trapezoid, like ``model=None``).
        unseen_streak: frames running with no floor of the model's colour in view (bookkeeping
            for the new-floor test; not part of equality).
        driven: the learned method's adaptation: colours of the floor the robot drove over (None:
            not adapting, or nothing driven over yet; not part of equality).
    """

    floor_hist: NDArray[np.float64]
    background_hist: NDArray[np.float64]
    frames: int
    unseen_streak: int = 0
    driven: DrivenColours | None = None

    def __eq__(self, other: object) -> bool:
        if not isinstance(other, FloorModel):
            return NotImplemented
        return (
            self.frames == other.frames
            and np.array_equal(self.floor_hist, other.floor_hist)
            and np.array_equal(self.background_hist, other.background_hist)
        )

    __hash__ = None  # type: ignore[assignment]  # arrays are not hashable

    @classmethod
    def empty(cls, params: FloorParams) -> FloorModel:
        """A model that has learned nothing (uniform histograms, ``frames=0``)."""
        uniform = np.full(n_bins(params), 1.0 / n_bins(params))
        return cls(floor_hist=uniform, background_hist=uniform.copy(), frames=0)


@dataclass(frozen=True, slots=True, eq=False)
class FloorResult:
    """One frame's floor segmentation.

    Attributes:
        mask: (H, W) bool, True = floor, the size of the input image.
        confidence: 0..1, how well the seed region in front of the robot agrees with the floor model.
        blocked: the seed region is not floor (an obstacle right ahead, or low confidence); the
            model was then not updated.
        model: pass to the next frame of the same session.
        probability: (H, W) float32 floor probability, where the method gives one (learned), else None.
    """

    mask: NDArray[np.bool_]
    confidence: float
    blocked: bool
    model: FloorModel
    probability: NDArray[np.float32] | None = None


def learn_floor_region(model: FloorModel, image_bgr: NDArray[np.uint8], region: NDArray[np.bool_],
                       params: FloorParams, rate: float = 0.5) -> FloorModel:  # fmt: skip
    """The model with ``region``'s colours learned as floor: a second floor material beside the first.

    The region's histogram is blended into the floor histogram with weight ``rate``, and the bins it
    fills (above its entropy threshold T, [S08] Eq. 1) are all but removed from the background
    histogram, so that a wall of the same colours seen earlier does not veto the new floor (the
    default method's connectivity to the seed still keeps such a wall out).

    Args:
        model: the carried model (it must have learned something).
        image_bgr: (H, W, 3) uint8 view the region belongs to.
        region: (H, W) bool pixels known to be floor by another cue (motion parallax).
        params: histogram binning.
        rate: weight of the new material in the floor histogram.
    """
    bins = hsv_bins_from_image(image_bgr, params)
    new = histogram_from_bins(bins[region], n_bins(params))
    background = np.where(new > entropy_threshold(new, params.entropy_scale), 0.05, 1.0) * model.background_hist
    return FloorModel(floor_hist=blend_histograms(model.floor_hist, new, rate),
                      background_hist=background / background.sum(), frames=model.frames + 1)  # fmt: skip
