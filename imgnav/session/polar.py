"""The polar range plot d(theta): a LaserScan-like record ([S08] Sect. II-B, Fig. 1(f))."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError


@dataclass(frozen=True, slots=True, eq=False)
class PolarRange:
    """Ranges to obstacles by bearing, as sensor_msgs/LaserScan stores them.

    Attributes:
        angle_min_rad: bearing of ``ranges_m[0]`` in the robot frame (CCW from its heading).
        angle_increment_rad: bearing step between consecutive ranges.
        ranges_m: (N,) float32 horizontal distances, metres; inf means free as far as seen.
        range_max_m: the largest range the source can report.
    """

    angle_min_rad: float
    angle_increment_rad: float
    ranges_m: NDArray[np.float32]
    range_max_m: float

    def __post_init__(self) -> None:
        if np.ndim(self.ranges_m) != 1:
            msg = f"PolarRange.ranges_m must be 1-D, got shape {np.shape(self.ranges_m)}"
            raise ShapeError(msg)

    @property
    def angles_rad(self) -> NDArray[np.float64]:
        """(N,) bearing of every range."""
        angles: NDArray[np.float64] = self.angle_min_rad + np.arange(len(self.ranges_m), dtype=np.float64) * (
            self.angle_increment_rad
        )
        return angles

    @property
    def angle_max_rad(self) -> float:
        return self.angle_min_rad + (len(self.ranges_m) - 1) * self.angle_increment_rad
