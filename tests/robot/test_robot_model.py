"""The robot model: built once from a robot profile, validated, and read by every stage that needs the robot."""

from __future__ import annotations

import math

import pytest
from synthetic import box_world

from imgnav.errors import CalibrationError
from imgnav.robot import RobotModel
from imgnav.robot.profile import model_from_dict, profile_keys
from imgnav.sim.robot import RobotParams
from imgnav.sim.sim_robot import SimRobot


def test_defaults_are_the_simulators_robot() -> None:
    body = RobotModel()
    assert body.camera_height_m == 0.40
    assert body.floor_tilt_rad == pytest.approx(math.radians(30.0))
    assert body.radius_m == pytest.approx(0.20)
    assert body.station_marker_id == -1
    assert len(body.panorama_pans_rad) == 8


def test_panorama_pans_are_even_and_avoid_the_seam() -> None:
    pans = RobotModel(panorama_pans=4).panorama_pans_rad
    assert pans == pytest.approx(tuple(math.radians(a) for a in (-135.0, -45.0, 45.0, 135.0)))


@pytest.mark.parametrize(
    ("kwargs", "match"),
    [
        ({"camera_height_m": 0.0}, "camera_height_m must be a positive number of metres, got 0.0"),
        ({"robot_width_m": math.nan}, "robot_width_m must be a positive"),
        ({"wheel_base_m": math.inf}, "wheel_base_m must be a positive"),
        ({"floor_tilt_rad": math.radians(70.0)}, r"floor tilt 70.0 deg lies outside the head's tilt range \[-30, 60\]"),
        ({"floor_pans_rad": ()}, "at least one angle"),
        ({"first_stop_pans_rad": (math.radians(175.0),)}, r"first_stop_pans_deg has 175 deg, outside"),
        ({"pan_min_rad": 1.0, "pan_max_rad": 0.0}, "head limits"),
        ({"panorama_pans": 0}, "panorama_pans must be at least 1"),
        ({"station_marker_id": 50}, "station_marker_id must be a DICT_4X4_50 id"),
    ],
    ids=["zero-height", "nan-width", "inf-base", "tilt-outside-head", "no-pans", "pan-outside-head", "limits",
         "no-panorama", "marker-id"],
)
def test_bad_models_are_rejected(kwargs: dict[str, object], match: str) -> None:
    with pytest.raises(CalibrationError, match=match):
        RobotModel(**kwargs)  # type: ignore[arg-type]


def test_profile_keys_are_the_model_fields_in_degrees() -> None:
    keys = profile_keys()
    assert {"name", "camera_height_m", "floor_tilt_deg", "floor_pans_deg", "station_marker_id"} <= set(keys)


def test_empty_profile_takes_the_defaults() -> None:
    assert model_from_dict({}, "robot.toml") == RobotModel()


def test_profile_degrees_become_radians() -> None:
    data = {"name": "pioneer", "camera_height_m": 0.55, "floor_tilt_deg": 45, "floor_pans_deg": [-60, 0, 60.0],
            "robot_width_m": 0.5, "wheel_base_m": 0.4, "station_marker_id": 3, "tilt_max_deg": 70}
    body = model_from_dict(data, "robot.toml")
    assert body.camera_height_m == 0.55
    assert body.floor_tilt_rad == pytest.approx(math.pi / 4)
    assert body.floor_pans_rad == pytest.approx((-math.pi / 3, 0.0, math.pi / 3))
    assert (body.robot_width_m, body.radius_m, body.wheel_base_m) == (0.5, 0.25, 0.4)
    assert body.station_marker_id == 3
    assert body.tilt_max_rad == pytest.approx(math.radians(70.0))


@pytest.mark.parametrize(
    ("data", "pattern"),
    [
        ({"camera_hieght_m": 0.4}, r"unknown key 'camera_hieght_m'; expected one of .*did you mean 'camera_height_m'"),
        ({"camera_height_m": "0.4"}, r"'camera_height_m' must be like 0.4, got str '0.4'"),
        ({"wheel_base_m": True}, r"'wheel_base_m' must be like 0.33, got bool"),
        ({"floor_pans_deg": 30}, r"'floor_pans_deg' must be like"),
        ({"floor_pans_deg": [0, "45"]}, r"'floor_pans_deg\[1\]' must be a number of degrees"),
        ({"floor_pans_deg": []}, r"floor_pans_deg must list at least one angle"),
        ({"floor_tilt_deg": math.nan}, r"'floor_tilt_deg' must be finite"),
        ({"floor_tilt_deg": 95}, r"floor tilt 95.0 deg lies outside the head's tilt range"),
        ({"camera_height_m": -0.1}, r"camera_height_m must be a positive number of metres"),
        ({"name": 3}, r"'name' must be a string, got int"),
        ({"pan_angles_deg": [0.0]}, r"'pan_angles_deg' is now 'floor_pans_deg'"),
    ],
)
def test_bad_profiles_are_rejected(data: dict[str, object], pattern: str) -> None:
    with pytest.raises(CalibrationError, match=r"^robot\.toml: .*" + pattern):
        model_from_dict(data, "robot.toml")


def test_the_simulated_robot_is_built_from_the_model() -> None:
    """Camera height, footprint and head limits of the simulated body all come from the one model."""
    body = RobotModel(camera_height_m=0.9, robot_width_m=0.6, pan_min_rad=-2.0, pan_max_rad=2.0,
                      first_stop_pans_rad=(-1.5, 0.0, 1.5))
    sim = SimRobot(box_world(), model=body)
    assert sim.model is body
    assert sim.params.body.radius_m == pytest.approx(0.30)
    assert RobotParams(body=body).body.pan_max_rad == 2.0
    low, high = sim.capture(0.0, body.floor_tilt_rad), SimRobot(box_world()).capture(0.0, body.floor_tilt_rad)
    assert low.truth is not None and high.truth is not None
    # a camera 0.9 m up sees more floor in the same tilted view than one at 0.4 m
    assert low.truth.floor_mask.mean() != pytest.approx(high.truth.floor_mask.mean(), abs=0.01)
    with pytest.raises(Exception, match="pan"):
        sim.capture(2.5, 0.0)
