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
    "explore": ("robot_radius",),
    "home": ("robot_radius", "station_marker_id"),
    "graph": ("station_marker_id",),
}


# the guarded drive's checks moved from [explore] to their own [guard] table
MOVED_TO_GUARD = {f"check_{k}": k for k in ("creep_m", "near_tilt_rad", "near_tilt_deg", "colour_before_creep",
                                            "near_on_routes", "back_within_rad", "back_within_deg", "back_from_rad",
                                            "back_from_deg", "back_before_turn")} | {
    "check_drive": "check", "seen_obstacle_stops": "seen_obstacle_stops"}


def _stage(stage: Any, table: object, name: str, source: str) -> Any:
    if not isinstance(table, Mapping):
        msg = f"{source}: [{name}] must be a table, got {describe(table)}"
        raise ConfigError(msg)
    for key in table:
        if name == "explore" and key in MOVED_TO_GUARD:
            msg = f"{source}: 'explore.{key}' is now 'guard.{MOVED_TO_GUARD[key]}' (the guarded drive's own table)"
            raise ConfigError(msg)
        if str(key).removesuffix("_deg").removesuffix("_rad").removesuffix("_m") in MOVED_TO_PROFILE.get(name, ()):
            msg = (f"{source}: '{name}.{key}' describes the robot: set it in the robot profile (--robot PROFILE.toml; "
                   "robot_width_m for the radius), not in the params file")  # fmt: skip
            raise ConfigError(msg)
    return replace_from_table(stage, table, source, prefix=f"{name}.", error=ConfigError)
