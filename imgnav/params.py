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


# --- floor segmentation ([S08] Sect. II-A); this block is owned by imgnav/perception/floor*.py ---
@dataclass(frozen=True, slots=True)
class FloorParams:
    """Floor segmentation constants; the paper's values are the defaults."""

    seed_bottom_width: float = 0.6  # [S08] II-A: trapezoid at the bottom of the first view (fraction of width)
    seed_top_width: float = 0.3  # its top edge, fraction of the image width
    seed_height: float = 0.2  # its height, fraction of the image height


# --- horizons and frontiers ([S08] Sect. II-B); owned by imgnav/perception/horizon.py, frontier.py ---
@dataclass(frozen=True, slots=True)
class HorizonParams:
    """How a floor mask becomes a polar range plot d(theta)."""

    bearing_step_rad: float = math.radians(0.5)  # resolution of the merged plot
    range_max_m: float = 10.0  # ranges beyond this are "free as far as seen"


@dataclass(frozen=True, slots=True)
class FrontierParams:
    """[S08] II-B: free intervals of the polar plot that the robot can drive into."""

    min_width_rad: float = math.radians(30.0)  # [S08] II-B: c = 30 deg, the robot's passable width
    min_range_m: float = 0.25  # [S08] II-B: D = 25 cm, the nearest floor a tilted camera sees
    split_width_rad: float = math.radians(60.0)  # [S08] II-B: wider than 60 deg splits in two


@dataclass(frozen=True, slots=True)
class Params:
    """All stage parameters."""

    random_walk: RandomWalkParams = field(default_factory=RandomWalkParams)
    capture: CaptureParams = field(default_factory=CaptureParams)
    floor: FloorParams = field(default_factory=FloorParams)
    horizon: HorizonParams = field(default_factory=HorizonParams)
    frontier: FrontierParams = field(default_factory=FrontierParams)
