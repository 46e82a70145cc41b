"""Polar-plot scores: range errors against the true ranges, frontier precision and recall."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.perception.frontier import Frontier
from imgnav.session import PolarRange


@dataclass(frozen=True, slots=True)
class RangeErrors:
    """Per-bearing errors of one plot against the truth, where both are known.

    Attributes:
        absolute_m: |predicted - true| at bearings where both are finite.
        relative_near: |predicted - true| / true at bearings whose true range is within
            ``near_m`` and that the camera could see; a prediction of "free" there counts as 1.0.
    """

    absolute_m: NDArray[np.float64]
    relative_near: NDArray[np.float64]


def _on_grid(plot: PolarRange, bearings: NDArray[np.float64]) -> NDArray[np.float64]:
    """``plot`` sampled at ``bearings`` (nearest bin; NaN outside its span)."""
    idx = np.rint((bearings - plot.angle_min_rad) / plot.angle_increment_rad).astype(np.int64)
    inside = (idx >= 0) & (idx < len(plot.ranges_m))
    out = np.full(bearings.shape, np.nan)
    out[inside] = np.asarray(plot.ranges_m, dtype=np.float64)[idx[inside]]
    return out


def visible_truth(truth: PolarRange, visible_max: PolarRange) -> PolarRange:
    """The truth as a camera could see it: ranges beyond the farthest visible floor become inf."""
    limit = _on_grid(visible_max, truth.angles_rad)
    ranges = np.asarray(truth.ranges_m, dtype=np.float64).copy()
    ranges[np.isfinite(limit) & (ranges > limit)] = np.inf
    return PolarRange(truth.angle_min_rad, truth.angle_increment_rad, ranges.astype(np.float32), truth.range_max_m)


def restricted_to(predicted: PolarRange, truth: PolarRange) -> PolarRange:
    """``predicted`` with bearings the truth does not cover set unknown (NaN), so that frontiers
    are compared over the same span (a tilted view's corners see wider than the horizon's FOV)."""
    t = _on_grid(truth, predicted.angles_rad)
    ranges = np.where(np.isnan(t), np.nan, np.asarray(predicted.ranges_m, dtype=np.float64)).astype(np.float32)
    return PolarRange(predicted.angle_min_rad, predicted.angle_increment_rad, ranges, predicted.range_max_m)


def range_errors(predicted: PolarRange, truth: PolarRange, near_m: float = 3.0) -> RangeErrors:
    """Compare a predicted plot with the (visible) true one at the predicted plot's bearings."""
    bearings = predicted.angles_rad
    p = np.asarray(predicted.ranges_m, dtype=np.float64)
    t = _on_grid(truth, bearings)
    known = ~np.isnan(p) & ~np.isnan(t)
    both = known & np.isfinite(p) & np.isfinite(t)
    near = known & np.isfinite(t) & (t <= near_m) & (t > 0)
    rel = np.where(np.isfinite(p[near]), np.abs(p[near] - t[near]) / t[near], 1.0)
    return RangeErrors(np.abs(p[both] - t[both]), np.minimum(rel, 1.0))


@dataclass(frozen=True, slots=True)
class FrontierMatch:
    true_positives: int
    predicted: int
    expected: int

    @property
    def precision(self) -> float:
        return self.true_positives / self.predicted if self.predicted else 1.0

    @property
    def recall(self) -> float:
        return self.true_positives / self.expected if self.expected else 1.0


def match_frontiers(predicted: Sequence[Frontier], expected: Sequence[Frontier],
                    tolerance_rad: float = math.radians(15.0)) -> FrontierMatch:  # fmt: skip
    """Greedy one-to-one matching of frontier bearings within ``tolerance_rad`` (half of [S08]'s c)."""
    used: set[int] = set()
    hits = 0
    for e in expected:
        best, best_d = -1, tolerance_rad
        for i, p in enumerate(predicted):
            d = abs(math.remainder(p.bearing_rad - e.bearing_rad, 2 * math.pi))
            if i not in used and d <= best_d:
                best, best_d = i, d
        if best >= 0:
            used.add(best)
            hits += 1
    return FrontierMatch(hits, len(predicted), len(expected))
