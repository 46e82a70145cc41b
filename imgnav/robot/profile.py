"""The robot model from a parsed robot-profile TOML table (``--robot PROFILE.toml``).

::

    name = "aibo"
    camera_height_m = 0.28
    floor_tilt_deg = 30          # angles in degrees with a ``_deg`` key for each ``_rad`` field
    floor_pans_deg = [-50, 0, 50]
    station_marker_id = 3

Every key is a :class:`RobotModel` field; missing keys keep its defaults, unknown keys are errors.
"""

from __future__ import annotations

from collections.abc import Mapping

from imgnav.errors import CalibrationError
from imgnav.robot.model import RobotModel
from imgnav.session.config_values import field_keys, reject_unknown, replace_from_table, str_value

RENAMED = {"pan_angles_deg": "floor_pans_deg"}  # keys of earlier profiles, and what they are now


def profile_keys() -> list[str]:
    """The keys a robot profile may hold."""
    return ["name", *field_keys(RobotModel())]


def model_from_dict(data: Mapping[str, object], source: str) -> RobotModel:
    """The robot model a profile table describes; degrees become radians here.

    Raises:
        CalibrationError: a key is unknown (or renamed), a value has the wrong type or is out of range.
    """
    for old, new in RENAMED.items():
        if old in data:
            msg = f"{source}: '{old}' is now '{new}' (the pans of a stop's floor views); rename the key"
            raise CalibrationError(msg)
    reject_unknown(data, profile_keys(), source)
    table = dict(data)
    if "name" in table:
        str_value(table.pop("name"), "name", source)
    try:
        model: RobotModel = replace_from_table(RobotModel(), table, source)
    except CalibrationError as err:  # the model's own checks do not know the file
        if str(err).startswith(f"{source}: "):
            raise
        raise CalibrationError(f"{source}: {err}") from err
    return model


__all__ = ["model_from_dict", "profile_keys"]
