"""Load :class:`imgnav.params.Params` from a parsed TOML table: one table per stage, unknown keys rejected.

::

    [floor]
    prior_strength = 1.5
    [frontier]
    min_width_deg = 30      # angles may be given in degrees with a ``_deg`` key for a ``_rad`` field
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

from imgnav.errors import ConfigError
from imgnav.params import Params
from imgnav.session.config_values import describe, reject_unknown, replace_from_table


def params_from_dict(data: Mapping[str, object], source: str, base: Params | None = None) -> Params:
    """``base`` (the defaults) with the stages and fields the table names replaced."""
    params = base or Params()
    stages = [f.name for f in dataclasses.fields(params)]
    reject_unknown(data, stages, source, error=ConfigError)
    changes = {name: _stage(getattr(params, name), table, name, source) for name, table in data.items()}
    return dataclasses.replace(params, **changes)


# fields that describe the robot, not a stage: they moved to the robot profile (imgnav.robot.RobotModel)
MOVED_TO_PROFILE = {
    "capture": ("floor_tilt", "floor_pans", "first_stop_pans", "panorama_pans"),
    "guard": ("near_tilt",),
    "explore": ("robot_radius",),
    "home": ("robot_radius", "station_marker_id"),
    "graph": ("station_marker_id",),
}


# the guarded drive's checks moved from [explore] to their own [guard] table
MOVED_TO_GUARD = {f"check_{k}": k for k in ("creep_m", "near_tilt_rad", "near_tilt_deg", "colour_before_creep",
                                            "near_on_routes", "back_within_rad", "back_within_deg", "back_from_rad",
                                            "back_from_deg", "back_before_turn")} | {
    "check_drive": "check", "seen_obstacle_stops": "seen_obstacle_stops"}


# exploration knobs removed (issue 22): what each now is
REMOVED = {
    "explore": {
        "seen_beyond_open_m": "seen_beyond_m applies to views free as far as they see too",
        "back_off_m": "a bump backs off explore.clearance_m",
        "route_weights": "exploration plans over [S08] II-D travel times",
        "look_ahead": "the guarded drive's check looks along every drive",
        "open_view_frontiers": "a stop's frontiers always include the open views'",
        "locate_legs": "every route leg starts with a P3P look at its end node",
        "anchor_arrivals": "a route's arrival always puts the pose at its node",
        "visual_heading_min_inliers": "visual_heading uses graph.loop_min_inliers",
    },
    "guard": {
        "colour_before_creep": "a step into the unknown never creeps past where its floor colours end",
        "near_on_routes": "route legs look with the steep views too",
        "back_before_turn": "a frontier step backs before it turns where guard.back_from/back_within allow",
    },
    "parallax": {"align_min_std": "it is parallax.strong_std", "off_min_std": "it is parallax.strong_std"},
}


def _stage(stage: Any, table: object, name: str, source: str) -> Any:
    if not isinstance(table, Mapping):
        msg = f"{source}: [{name}] must be a table, got {describe(table)}"
        raise ConfigError(msg)
    for key in table:
        moved = MOVED_TO_GUARD.get(str(key)) if name == "explore" else None
        gone = REMOVED.get(name, {}).get(str(key)) or (REMOVED["guard"].get(moved) if moved else None)
        if gone is not None:
            msg = f"{source}: '{name}.{key}' was removed: {gone}; delete the key"
            raise ConfigError(msg)
        if moved is not None and moved.startswith("near_tilt"):
            msg = f"{source}: 'explore.{key}' describes the robot: set near_tilt_deg in the robot profile (--robot)"
            raise ConfigError(msg)
        if moved is not None:
            msg = f"{source}: 'explore.{key}' is now 'guard.{MOVED_TO_GUARD[key]}' (the guarded drive's own table)"
            raise ConfigError(msg)
        if str(key).removesuffix("_deg").removesuffix("_rad").removesuffix("_m") in MOVED_TO_PROFILE.get(name, ()):
            msg = (f"{source}: '{name}.{key}' describes the robot: set it in the robot profile (--robot PROFILE.toml; "
                   "robot_width_m for the radius), not in the params file")  # fmt: skip
            raise ConfigError(msg)
    return replace_from_table(stage, table, source, prefix=f"{name}.", error=ConfigError)
