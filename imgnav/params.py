"""Every tunable constant, grouped per stage; paper values are the defaults, cited on their line.

One frozen dataclass per stage, gathered in :class:`Params`. A TOML file loads it (unknown keys
are errors) and command-line flags override it; outputs record the resolved values.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field


@dataclass(frozen=True, slots=True)
class RandomWalkParams:
    """[M07] III-A random exploration: mostly straight, sometimes turn, never into a wall."""

    straight_probability: float = 0.66  # [M07] III-A: 66% go straight
    straight_m: float = 0.50  # [M07] III-A: 50 cm forward
    turn_rad: float = math.radians(50.0)  # [M07] III-A: 33% turn 50 deg (either way)


@dataclass(frozen=True, slots=True)
class CaptureParams:
    """What the robot photographs at each stop ([S08] Fig. 3 and Sect. II-C)."""

    floor_tilt_rad: float = math.radians(30.0)  # [S08] Fig. 3: floor view tilted down
    floor_pans_rad: tuple[float, ...] = (math.radians(-50.0), 0.0, math.radians(50.0))  # cover the front
    panorama_pans: int = 8  # [S08] II-C: zero-tilt panorama, 8 x 45 deg
    stop_spacing_m: float = 0.50  # [S08] Alg. 1: stop every 0.5 m to capture


@dataclass(frozen=True, slots=True)
class Params:
    """All stage parameters."""

    random_walk: RandomWalkParams = field(default_factory=RandomWalkParams)
    capture: CaptureParams = field(default_factory=CaptureParams)
