"""The per-frame pose CSV of ``session import --poses``."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from imgnav.adapters.pose_table import read_pose_table
from imgnav.errors import InputError
from imgnav.session import HeadAngles, Pose2D


def _csv(tmp_path: Path, text: str, name: str = "poses.csv") -> Path:
    path = tmp_path / name
    path.write_text(text)
    return path


def _error(path: Path) -> str:
    with pytest.raises(InputError) as info:
        read_pose_table(path)
    return str(info.value)


def test_required_columns_only(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\nimg_a,1.5,-2.25,0.5\nimg_b,0,0,-3.0\n")
    rows = read_pose_table(path)
    assert list(rows) == ["img_a", "img_b"]
    assert rows["img_a"].pose == Pose2D(1.5, -2.25, 0.5)
    assert rows["img_b"].pose == Pose2D(0.0, 0.0, -3.0)
    assert rows["img_a"].stamp_ns is None and rows["img_a"].head is None


def test_optional_columns_any_order_and_spaces(tmp_path: Path) -> None:
    text = (
        "tilt_rad, frame_id, stamp_ns, x_m, y_m, yaw_rad, pan_rad\n"
        "0.5, f1, 1700000000123456789, 1, 2, 0.25, -1.5\n"
        ", f2, , 3, 4, 0.5, \n"
    )
    rows = read_pose_table(_csv(tmp_path, text))
    assert rows["f1"].pose == Pose2D(1.0, 2.0, 0.25)
    assert rows["f1"].stamp_ns == 1_700_000_000_123_456_789
    assert rows["f1"].head == HeadAngles(-1.5, 0.5)
    assert rows["f2"].stamp_ns is None and rows["f2"].head is None
    assert rows["f2"].pose == Pose2D(3.0, 4.0, 0.5)


def test_large_stamp_is_parsed_exactly(tmp_path: Path) -> None:
    stamp = 1_700_000_000_000_000_001  # float64 would round this to ...000_000
    assert float(stamp) != stamp
    path = _csv(tmp_path, f"frame_id,x_m,y_m,yaw_rad,stamp_ns\na,0,0,0,{stamp}\n")
    got = read_pose_table(path)["a"].stamp_ns
    assert got == stamp and isinstance(got, int)


def test_header_only_is_an_empty_table(tmp_path: Path) -> None:
    assert read_pose_table(_csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\n")) == {}


def test_missing_column(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,yaw_rad\na,0,0\n")
    message = _error(path)
    assert message.startswith(f"{path}:1: missing column(s) y_m;")
    assert "expected frame_id, x_m, y_m, yaw_rad" in message


def test_unknown_column(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad,z_m\na,0,0,0,1\n")
    message = _error(path)
    assert message.startswith(f"{path}:1: unknown column(s) z_m;")
    assert "optionally stamp_ns, pan_rad, tilt_rad" in message


def test_empty_file_names_the_missing_columns(tmp_path: Path) -> None:
    path = _csv(tmp_path, "")
    assert "missing column(s) frame_id, x_m, y_m, yaw_rad" in _error(path)


def test_not_a_number(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,0,0,0\nb,1,north,0\n")
    assert _error(path) == f"{path}:3: column 'y_m' is not a number: 'north'"


def test_line_numbers_count_blank_lines(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,0,0,0\n\nb,1,x,0\n")
    assert _error(path) == f"{path}:4: column 'y_m' is not a number: 'x'"


def test_empty_required_value(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,0,0,\n")
    assert _error(path) == f"{path}:2: column 'yaw_rad' is not a number: ''"


def test_short_row_is_an_error_not_nan(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,0,0,0\nb,1\n")
    message = _error(path)
    assert message.startswith(f"{path}:3: column 'y_m'")
    assert "missing" in message


def test_stamp_not_an_integer(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad,stamp_ns\na,0,0,0,1.7e18\n")
    assert _error(path) == f"{path}:2: column 'stamp_ns' is not an integer: '1.7e18'"


def test_bad_head_angle(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad,pan_rad,tilt_rad\na,0,0,0,0.1,down\n")
    assert _error(path) == f"{path}:2: column 'tilt_rad' is not a number: 'down'"


def test_duplicate_frame_id(tmp_path: Path) -> None:
    path = _csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,0,0,0\nb,1,1,1\na,2,2,2\n")
    message = _error(path)
    assert message.startswith(f"{path}:4: frame_id 'a' appears twice")


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "nope.csv"
    message = _error(path)
    assert message.startswith(f"{path}: ")
    assert "--poses" in message


def test_values_are_floats_with_signs_and_exponents(tmp_path: Path) -> None:
    rows = read_pose_table(_csv(tmp_path, "frame_id,x_m,y_m,yaw_rad\na,-1e-3,+2.5E2,3.14159\n"))
    pose = rows["a"].pose
    assert (pose.x_m, pose.y_m) == (-0.001, 250.0)
    assert pose.yaw_rad == pytest.approx(3.14159)
    assert not math.isnan(pose.yaw_rad)
