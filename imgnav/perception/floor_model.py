"""The records of floor segmentation: the adaptive floor model and a frame's result ([S08] Sect. II-A)."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams
from imgnav.perception.histogram import n_bins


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
    """

    floor_hist: NDArray[np.float64]
    background_hist: NDArray[np.float64]
    frames: int
    unseen_streak: int = 0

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
    """

    mask: NDArray[np.bool_]
    confidence: float
    blocked: bool
    model: FloorModel
