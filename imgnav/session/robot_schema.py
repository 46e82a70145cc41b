"""Robot profiles from a parsed TOML table ([S08] Sect. II-B, Fig. 2: h, beta, alpha)."""

from __future__ import annotations

import math
from collections.abc import Mapping

from imgnav.errors import CalibrationError
from imgnav.session.calibration import RobotProfile
from imgnav.session.config_values import describe, float_value, reject_unknown, str_value, with_source

PROFILE_KEYS = (
    "name", "camera_height_m", "floor_tilt_deg", "pan_angles_deg", "robot_width_m", "wheel_base_m",
)  # fmt: skip


def robot_profile_from_dict(data: Mapping[str, object], source: str) -> RobotProfile:
    """Build a robot profile from a parsed TOML table; degrees become radians here.

    Args:
        data: keys of :data:`PROFILE_KEYS`: ``camera_height_m``, ``robot_width_m``,
            ``wheel_base_m`` (m), ``floor_tilt_deg`` (deg, down positive), ``pan_angles_deg``
            (list, deg, left positive), ``name`` (string, checked and ignored).
        source: the file name, for messages.

    Returns:
        The profile; missing keys take the :class:`RobotProfile` defaults.

    Raises:
        CalibrationError: a key is unknown, a value has the wrong type or is out of range.
    """
    reject_unknown(data, PROFILE_KEYS, source)
    if "name" in data:
        str_value(data["name"], "name", source)
    scalar_keys = ("camera_height_m", "floor_tilt_deg", "robot_width_m", "wheel_base_m")
    numbers = {key: float_value(data[key], key, source) for key in scalar_keys if key in data}
    defaults = RobotProfile()
    pan_rad = defaults.pan_angles_rad
    if "pan_angles_deg" in data:
        angles = data["pan_angles_deg"]
        if not isinstance(angles, list | tuple):
            msg = f"{source}: 'pan_angles_deg' must be a list of numbers, got {describe(angles)}"
            raise CalibrationError(msg)
        pan_rad = tuple(math.radians(float_value(a, f"pan_angles_deg[{i}]", source)) for i, a in enumerate(angles))
    tilt_deg = numbers.get("floor_tilt_deg")
    tilt_rad = defaults.floor_tilt_rad if tilt_deg is None else math.radians(tilt_deg)
    height_m = numbers.get("camera_height_m", defaults.camera_height_m)
    width_m = numbers.get("robot_width_m", defaults.robot_width_m)
    base_m = numbers.get("wheel_base_m", defaults.wheel_base_m)
    return with_source(source, lambda: RobotProfile(height_m, tilt_rad, pan_rad, width_m, base_m))
