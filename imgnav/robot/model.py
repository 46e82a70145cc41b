"""The robot model: the one description of the robot's body and head that every stage reads.

Built once from the robot profile (``--robot PROFILE.toml``, :func:`imgnav.robot.profile.model_from_dict`)
or left at its defaults (the simulator's robot). The simulator, capture, exploration, homing and
drive all take it; none keeps a copy of a field.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from imgnav.errors import CalibrationError


def _deg(*angles: float) -> tuple[float, ...]:
    return tuple(math.radians(a) for a in angles)


@dataclass(frozen=True, slots=True)
class RobotModel:
    """The robot's geometry, as [S08] Sect. II-B, Fig. 2 and [M07] III-C need it.

    Attributes:
        camera_height_m: height h of the camera centre above the floor ([S08] Eq. d = h cot(beta + phi)).
        floor_tilt_rad: tilt beta of the floor views (down positive) ([S08] Fig. 3).
        near_tilt_rad: tilt of the drive checks' second, steeper views, which see the band just ahead of
            the body that the floor views miss (0: no such views).
        floor_pans_rad: pans alpha of a stop's floor views, left positive: they cover the front.
        first_stop_pans_rad: the first stop's floor views all round (within the head's pan range),
            so what lies behind the start is a frontier too.
        panorama_pans: views of a stop's zero-tilt panorama, evenly round the circle ([S08] II-C: 8 x 45 deg).
        robot_width_m: the body's width; its footprint is a disc of half that radius.
        wheel_base_m: distance between the two drive wheels' contact points (odometry).
        pan_min_rad, pan_max_rad: the head's pan limits (left positive).
        tilt_min_rad, tilt_max_rad: the head's tilt limits (down positive).
        station_marker_id: the station's ArUco (DICT_4X4_50) id ([M07] III-C); -1: any marker.
    """

    camera_height_m: float = 0.40
    floor_tilt_rad: float = math.radians(30.0)
    near_tilt_rad: float = math.radians(55.0)
    floor_pans_rad: tuple[float, ...] = _deg(-50.0, 0.0, 50.0)
    first_stop_pans_rad: tuple[float, ...] = _deg(-165.0, -110.0, -55.0, 0.0, 55.0, 110.0, 165.0)
    panorama_pans: int = 8
    robot_width_m: float = 0.40
    wheel_base_m: float = 0.33
    pan_min_rad: float = math.radians(-170.0)
    pan_max_rad: float = math.radians(170.0)
    tilt_min_rad: float = math.radians(-30.0)
    tilt_max_rad: float = math.radians(60.0)
    station_marker_id: int = -1

    def __post_init__(self) -> None:
        for name in ("camera_height_m", "robot_width_m", "wheel_base_m"):
            value = getattr(self, name)
            if not (math.isfinite(value) and value > 0.0):
                msg = f"robot profile: {name} must be a positive number of metres, got {value}"
                raise CalibrationError(msg)
        if not (self.pan_min_rad <= self.pan_max_rad and self.tilt_min_rad <= self.tilt_max_rad):
            msg = "robot profile: the head limits must satisfy pan_min <= pan_max and tilt_min <= tilt_max"
            raise CalibrationError(msg)
        if not self.tilt_min_rad <= self.floor_tilt_rad <= self.tilt_max_rad or self.floor_tilt_rad >= math.pi / 2:
            tilt_deg = math.degrees(self.floor_tilt_rad)
            msg = (f"robot profile: floor tilt {tilt_deg:.1f} deg lies outside the head's tilt range "
                   f"[{math.degrees(self.tilt_min_rad):.0f}, {math.degrees(self.tilt_max_rad):.0f}] deg")  # fmt: skip
            raise CalibrationError(msg)
        if self.near_tilt_rad != 0.0 and not (self.tilt_min_rad <= self.near_tilt_rad <= self.tilt_max_rad
                                              and self.near_tilt_rad < math.pi / 2):  # fmt: skip
            tilt_deg, low, high = (math.degrees(a) for a in (self.near_tilt_rad, self.tilt_min_rad, self.tilt_max_rad))
            msg = f"robot profile: near tilt {tilt_deg:.1f} deg is outside the head tilt range [{low:.0f}, {high:.0f}]"
            raise CalibrationError(msg)
        if not self.floor_pans_rad:
            msg = "robot profile: floor_pans_deg must list at least one angle"
            raise CalibrationError(msg)
        for name in ("floor_pans_rad", "first_stop_pans_rad"):
            outside = [a for a in getattr(self, name) if not self.pan_min_rad <= a <= self.pan_max_rad]
            if outside:
                msg = (f"robot profile: {name.removesuffix('_rad')}_deg has {math.degrees(outside[0]):.0f} deg, "
                       f"outside the head's pan range [{math.degrees(self.pan_min_rad):.0f}, "
                       f"{math.degrees(self.pan_max_rad):.0f}] deg")  # fmt: skip
                raise CalibrationError(msg)
        if self.panorama_pans < 1:
            msg = f"robot profile: panorama_pans must be at least 1, got {self.panorama_pans}"
            raise CalibrationError(msg)
        if self.station_marker_id < -1 or self.station_marker_id >= 50:
            marker = self.station_marker_id
            msg = f"robot profile: station_marker_id must be a DICT_4X4_50 id (0-49) or -1 (any), got {marker}"
            raise CalibrationError(msg)

    @property
    def radius_m(self) -> float:
        """The footprint disc's radius: half the body's width."""
        return self.robot_width_m / 2.0

    @property
    def panorama_pans_rad(self) -> tuple[float, ...]:
        """The panorama's pans evenly round the circle, offset half a step so none lands on +-180 deg."""
        step = 2.0 * math.pi / self.panorama_pans
        return tuple(-math.pi + step * (k + 0.5) for k in range(self.panorama_pans))


__all__ = ["RobotModel"]
