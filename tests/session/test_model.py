"""Session records: poses, frames, calibrations, robot profiles and damage reports."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from imgnav.errors import CalibrationError, ShapeError
from imgnav.session import CameraCalibration, DamageReport, DistortionModel, Frame, Pose2D

# --- Pose2D -----------------------------------------------------------------------------------

_YAW = st.floats(min_value=-math.pi, max_value=math.pi, exclude_min=True, allow_nan=False)


@given(yaw=_YAW, x=st.floats(-1e3, 1e3), y=st.floats(-1e3, 1e3))
def test_pose_quaternion_round_trip(yaw: float, x: float, y: float) -> None:
    pose = Pose2D(x, y, yaw)
    qx, qy, qz, qw = pose.quaternion()
    assert (qx, qy) == (0.0, 0.0)
    assert qx * qx + qy * qy + qz * qz + qw * qw == pytest.approx(1.0, abs=1e-12)
    back = Pose2D.from_quaternion(x, y, qz, qw, qx, qy)
    assert (back.x_m, back.y_m) == (x, y)
    assert back.yaw_rad == pytest.approx(yaw, abs=1e-9)


def test_pose_quaternion_hand_computed() -> None:
    s = math.sqrt(0.5)
    assert Pose2D(0.0, 0.0, math.pi / 2).quaternion() == pytest.approx((0.0, 0.0, s, s))
    assert Pose2D(0.0, 0.0, 0.0).quaternion() == (0.0, 0.0, 0.0, 1.0)
    # a half turn: q = (0, 0, 1, 0) -> yaw pi (not -pi)
    assert Pose2D.from_quaternion(1.0, 2.0, 1.0, 0.0).yaw_rad == pytest.approx(math.pi)


def test_pose_from_quaternion_keeps_only_the_rotation_about_z() -> None:
    # yaw 90 deg composed with a roll of 10 deg: q = q_z(90) * q_x(10)
    half_yaw, half_roll = math.pi / 4, math.radians(10.0) / 2
    qw = math.cos(half_yaw) * math.cos(half_roll)
    qx = math.cos(half_yaw) * math.sin(half_roll)
    qy = math.sin(half_yaw) * math.sin(half_roll)
    qz = math.sin(half_yaw) * math.cos(half_roll)
    assert Pose2D.from_quaternion(0.0, 0.0, qz, qw, qx, qy).yaw_rad == pytest.approx(math.pi / 2, abs=1e-12)


# --- Frame ------------------------------------------------------------------------------------


def test_frame_accepts_bgr_uint8() -> None:
    image = np.zeros((48, 64, 3), dtype=np.uint8)
    frame = Frame("img_0001", 5, image)
    assert frame.image.shape == (48, 64, 3)
    assert frame.calibration is None and frame.odom is None and frame.head is None


@pytest.mark.parametrize(
    "image",
    [
        np.zeros((48, 64), dtype=np.uint8),  # grey
        np.zeros((48, 64, 4), dtype=np.uint8),  # BGRA
        np.zeros((48, 64, 3), dtype=np.float32),  # float
        np.zeros((48, 64, 3), dtype=np.uint16),  # 16-bit
        np.zeros((2, 48, 64, 3), dtype=np.uint8),  # a batch
    ],
    ids=["grey", "bgra", "float32", "uint16", "4d"],
)
def test_frame_rejects_other_images_naming_the_frame(image: np.ndarray) -> None:
    with pytest.raises(ShapeError, match=r"\(H, W, 3\) uint8") as info:
        Frame("cam_0042", 0, image)
    assert "cam_0042" in str(info.value)
    assert str(image.shape) in str(info.value)


# --- CameraCalibration ------------------------------------------------------------------------


def _camera_matrix(fx: float = 500.0, fy: float = 500.0) -> np.ndarray:
    return np.array([[fx, 0.0, 319.5], [0.0, fy, 239.5], [0.0, 0.0, 1.0]])


def test_calibration_properties() -> None:
    calib = CameraCalibration(640, 480, _camera_matrix(500.0, 510.0), np.array([0.1, 0.0, 0.0, 0.0, 0.0]))
    assert (calib.fx, calib.fy, calib.cx, calib.cy) == (500.0, 510.0, 319.5, 239.5)
    assert calib.has_distortion
    assert not CameraCalibration(640, 480, _camera_matrix(), np.zeros(5)).has_distortion


@pytest.mark.parametrize(
    ("width", "height", "K", "match"),
    [
        (0, 480, _camera_matrix(), "image size must be positive, got 0x480"),
        (640, -1, _camera_matrix(), "image size must be positive, got 640x-1"),
        (640, 480, np.eye(2), r"finite 3x3 matrix, got shape \(2, 2\)"),
        (640, 480, np.full((3, 3), np.nan), "finite 3x3"),
        (640, 480, _camera_matrix(fx=0.0), "focal lengths must be positive, got fx=0.0"),
        (640, 480, _camera_matrix(fy=-5.0), "fy=-5.0"),
    ],
    ids=["zero-width", "negative-height", "2x2", "nan", "zero-fx", "negative-fy"],
)
def test_calibration_validation(width: int, height: int, K: np.ndarray, match: str) -> None:
    with pytest.raises(CalibrationError, match=match):
        CameraCalibration(width, height, K, np.zeros(5))


@pytest.mark.parametrize(
    ("hfov_deg", "f_px"),
    [(90.0, 320.0), (60.0, 320.0 * math.sqrt(3.0))],  # f = (w / 2) / tan(hfov / 2)
)
def test_calibration_from_fov_focal_length(hfov_deg: float, f_px: float) -> None:
    calib = CameraCalibration.from_fov(640, 480, math.radians(hfov_deg))
    assert calib.fx == pytest.approx(f_px, rel=1e-12)
    assert calib.fy == calib.fx
    assert (calib.cx, calib.cy) == (319.5, 239.5)
    assert (calib.width_px, calib.height_px) == (640, 480)
    assert calib.distortion_model is DistortionModel.NONE
    assert not calib.has_distortion


@pytest.mark.parametrize("hfov_rad", [0.0, -0.5, math.pi, 4.0, math.nan])
def test_calibration_from_fov_rejects_impossible_fields_of_view(hfov_rad: float) -> None:
    with pytest.raises(CalibrationError, match="field of view"):
        CameraCalibration.from_fov(640, 480, hfov_rad)


def test_calibration_same_as() -> None:
    a = CameraCalibration(640, 480, _camera_matrix(), np.zeros(5))
    assert a.same_as(CameraCalibration(640, 480, _camera_matrix(), np.zeros(5)))
    assert not a.same_as(CameraCalibration(640, 480, _camera_matrix(501.0), np.zeros(5)))
    assert not a.same_as(CameraCalibration(640, 480, _camera_matrix(), np.zeros(5), frame_id="other"))


# --- DamageReport -----------------------------------------------------------------------------


def test_damage_describe_exact_count() -> None:
    report = DamageReport(
        file_size_bytes=2000,
        readable_until_byte=1500,
        truncated=True,
        bad_chunks=((700, "CRC mismatch"),),
        messages_read=40,
        messages_lost=13,
        lost_is_exact=True,
    )
    assert report.describe() == (
        "truncated: readable up to byte 1500 of 2000; corrupt chunk at byte 700 (CRC mismatch); "
        "40 messages readable, 13 lost"
    )
    assert report.anything_lost


def test_damage_describe_lower_bound() -> None:
    report = DamageReport(
        file_size_bytes=2000, readable_until_byte=1500, truncated=True, messages_read=40, messages_lost=7
    )
    assert report.describe() == (
        "truncated: readable up to byte 1500 of 2000; 40 messages readable, at least 7 lost "
        "(the exact number went with the file's cut-off summary)"
    )


def test_damage_describe_unknown_loss_says_at_least_zero() -> None:
    report = DamageReport(file_size_bytes=10, readable_until_byte=8, truncated=True, messages_read=3)
    assert "3 messages readable, at least 0 lost" in report.describe()
    assert report.anything_lost


def test_damage_describe_bad_chunk_without_truncation() -> None:
    report = DamageReport(
        file_size_bytes=100,
        readable_until_byte=100,
        truncated=False,
        bad_chunks=((10, "zstd error"), (50, "CRC mismatch")),
        messages_read=5,
        messages_lost=2,
        lost_is_exact=True,
    )
    text = report.describe()
    assert not text.startswith("truncated")
    assert (
        text
        == "corrupt chunk at byte 10 (zstd error); corrupt chunk at byte 50 (CRC mismatch); 5 messages readable, 2 lost"
    )


def test_damage_nothing_lost_only_when_the_count_is_exact_and_zero() -> None:
    cut_summary = DamageReport(
        file_size_bytes=100, readable_until_byte=90, truncated=True, lost_is_exact=True, messages_lost=0
    )
    assert not cut_summary.anything_lost
    unknown = DamageReport(file_size_bytes=100, readable_until_byte=90, truncated=True, messages_lost=0)
    assert unknown.anything_lost, "a lower bound of 0 does not prove nothing was lost"
