"""Stage parameters from TOML: replaced fields, degrees, unknown keys and wrong types rejected."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from imgnav.adapters.world_files import load_params
from imgnav.errors import ConfigError
from imgnav.params import Params
from imgnav.params_schema import params_from_dict


def test_fields_replaced_and_degrees_converted() -> None:
    p = params_from_dict(
        {"frontier": {"min_width_deg": 40, "min_range_m": 0.3}, "floor": {"keep_connected": False}}, "x"
    )
    assert p.frontier.min_width_rad == pytest.approx(math.radians(40))
    assert p.frontier.min_range_m == 0.3
    assert p.floor.keep_connected is False
    assert p.horizon == Params().horizon  # untouched stages keep their defaults


def test_string_fields_take_strings_only() -> None:
    assert params_from_dict({"explore": {"backtrack": "servo"}}, "x").explore.backtrack == "servo"
    with pytest.raises(ConfigError, match=r"'explore\.backtrack' must be like 'odometry', got"):
        params_from_dict({"explore": {"backtrack": 3}}, "x")


def test_angles_in_degrees() -> None:
    p = params_from_dict({"frontier": {"min_width_deg": 45}}, "x")
    assert p.frontier.min_width_rad == pytest.approx(math.radians(45.0))


@pytest.mark.parametrize("key", [("capture", "floor_pans_deg"), ("explore", "robot_radius_m"),
                                 ("home", "station_marker_id"), ("graph", "station_marker_id")])
def test_robot_fields_point_to_the_profile(key: tuple[str, str]) -> None:
    """What describes the robot lives in the robot model; a params file that sets it is told where it went."""
    with pytest.raises(ConfigError, match=rf"'{key[0]}\.{key[1]}' describes the robot: set it in the robot profile"):
        params_from_dict({key[0]: {key[1]: 1}}, "x")


@pytest.mark.parametrize(
    ("data", "match"),
    [
        ({"flor": {}}, "unknown key 'flor'.*did you mean 'floor'"),
        ({"frontier": {"min_widht_deg": 3}}, "unknown key 'frontier.min_widht_deg'"),
        ({"frontier": {"min_range_m": "far"}}, "'frontier.min_range_m' must be like 0.25"),
        ({"floor": {"keep_connected": 1}}, "'floor.keep_connected' must be like True"),
        ({"floor": 3}, r"\[floor\] must be a table"),
    ],
)
def test_bad_values_name_the_key(data: dict[str, object], match: str) -> None:
    with pytest.raises(ConfigError, match=match):
        params_from_dict(data, "p.toml")


def test_load_params_file(tmp_path: Path) -> None:
    path = tmp_path / "p.toml"
    path.write_text("[horizon]\nrange_max_m = 6.0\n")
    assert load_params(path).horizon.range_max_m == 6.0
    path.write_text("[horizon\n")
    with pytest.raises(ConfigError, match="TOML syntax error"):
        load_params(path)
    with pytest.raises(ConfigError, match="pass --params"):
        load_params(tmp_path / "missing.toml")


def test_the_drive_checks_have_their_own_table() -> None:
    """The guarded drive's checks live in [guard]; an [explore] key of theirs says where it went."""
    p = params_from_dict({"guard": {"creep_m": 0.2, "back_from_deg": 10}}, "x")
    assert p.guard.creep_m == 0.2 and p.guard.back_from_rad == pytest.approx(math.radians(10.0))
    with pytest.raises(ConfigError, match=r"'guard\.near_tilt_deg' describes the robot"):
        params_from_dict({"guard": {"near_tilt_deg": 45}}, "x")
    with pytest.raises(ConfigError, match=r"'explore\.check_creep_m' is now 'guard\.creep_m'"):
        params_from_dict({"explore": {"check_creep_m": 0.2}}, "x")


@pytest.mark.parametrize(("stage", "key"), [("explore", "look_ahead"), ("explore", "back_off_m"),
                                            ("explore", "route_weights"), ("guard", "colour_before_creep"),
                                            ("guard", "near_on_routes"), ("parallax", "off_min_std"),
                                            ("explore", "check_back_before_turn")])  # fmt: skip
def test_a_removed_exploration_knob_says_what_it_is_now(stage: str, key: str) -> None:
    with pytest.raises(ConfigError, match=rf"'{stage}\.{key}' was removed: .+; delete the key"):
        params_from_dict({stage: {key: 1}}, "p.toml")
