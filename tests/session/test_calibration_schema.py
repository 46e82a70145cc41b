"""Tests for the pure calibration and robot-profile schemas."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from imgnav.errors import CalibrationError
from imgnav.session.calibration import CameraCalibration, DistortionModel
from imgnav.session.calibration_schema import (
    calibration_from_opencv,
    calibration_from_opencv_dict,
    calibration_from_ros_dict,
    ros_dict_from_calibration,
)

K_LIST = [430.2, 0.0, 306.7, 0.0, 430.5, 227.2, 0.0, 0.0, 1.0]
D_LIST = [-0.3376, 0.1116, -0.0002, -0.0005, 0.0]


def ros_dict() -> dict[str, object]:
    """A camera_info mapping as yaml.safe_load returns it for a camera_calibration_parsers file."""
    return {
        "image_width": 640,
        "image_height": 480,
        "camera_name": "narrow_stereo",
        "camera_matrix": {"rows": 3, "cols": 3, "data": list(K_LIST)},
        "distortion_model": "plumb_bob",
        "distortion_coefficients": {"rows": 1, "cols": 5, "data": list(D_LIST)},
        "rectification_matrix": {"rows": 3, "cols": 3, "data": [1, 0, 0, 0, 1, 0, 0, 0, 1]},
        "projection_matrix": {
            "rows": 3,
            "cols": 4,
            "data": [377.0, 0, 305.6, 0, 0, 405.8, 229.1, 0, 0, 0, 1, 0],
        },
    }


def with_changes(**changes: object) -> dict[str, object]:
    data = copy.deepcopy(ros_dict())
    for key, value in changes.items():
        if value is None:
            del data[key]
        else:
            data[key] = value
    return data


# --- ROS camera_info ---------------------------------------------------------------------------


def test_ros_dict_gives_the_file_values() -> None:
    calib = calibration_from_ros_dict(ros_dict(), "calib.yaml")
    assert (calib.width_px, calib.height_px) == (640, 480)
    assert calib.K.shape == (3, 3) and calib.K.dtype == np.float64
    np.testing.assert_array_equal(calib.K, np.reshape(K_LIST, (3, 3)))
    assert calib.D.shape == (5,)
    np.testing.assert_array_equal(calib.D, D_LIST)
    assert calib.distortion_model is DistortionModel.PLUMB_BOB
    assert calib.frame_id == "narrow_stereo"
    assert (calib.fx, calib.cy) == (430.2, 227.2)


def test_ros_dict_defaults_like_ros() -> None:
    data = with_changes(distortion_model=None, camera_name=None, rectification_matrix=None, projection_matrix=None)
    calib = calibration_from_ros_dict(data, "calib.yaml")
    assert calib.distortion_model is DistortionModel.PLUMB_BOB
    assert calib.frame_id == "camera_optical"


def test_unknown_key_is_named() -> None:
    data = ros_dict()
    data["camera_matrx"] = data.pop("camera_matrix")
    with pytest.raises(CalibrationError, match=r"^calib\.yaml: unknown key 'camera_matrx'; expected one of") as info:
        calibration_from_ros_dict(data, "calib.yaml")
    assert "did you mean 'camera_matrix'?" in str(info.value)


def test_unknown_matrix_key_is_named() -> None:
    data = with_changes(camera_matrix={"rows": 3, "cols": 3, "data": K_LIST, "dt": "d"})
    with pytest.raises(CalibrationError, match=r"unknown key 'camera_matrix\.dt'"):
        calibration_from_ros_dict(data, "calib.yaml")


def test_rows_times_cols_must_match_data() -> None:
    data = with_changes(distortion_coefficients={"rows": 1, "cols": 4, "data": D_LIST})
    with pytest.raises(CalibrationError, match=r"'distortion_coefficients' has rows\*cols = 1\*4 = 4 but 5 data"):
        calibration_from_ros_dict(data, "calib.yaml")


@pytest.mark.parametrize(
    ("changes", "pattern"),
    [
        ({"image_width": None}, r"missing key 'image_width'"),
        ({"image_width": "640"}, r"'image_width' must be an integer, got str '640'"),
        ({"image_height": True}, r"'image_height' must be an integer, got bool"),
        (
            {"camera_matrix": {"rows": 3, "cols": 4, "data": [*K_LIST, 0, 0, 0]}},
            r"'camera_matrix' must be 3x3",
        ),
        ({"camera_matrix": [1, 2, 3]}, r"'camera_matrix' must be a mapping"),
        ({"camera_matrix": {"rows": 3, "cols": 3}}, r"'camera_matrix' lacks 'data'"),
        (
            {"camera_matrix": {"rows": 3, "cols": 3, "data": [*K_LIST[:8], "x"]}},
            r"'camera_matrix\.data\[8\]'",
        ),
        ({"projection_matrix": {"rows": 3, "cols": 3, "data": K_LIST}}, r"'projection_matrix' must be 3x4"),
        ({"distortion_model": "brown"}, r"unknown distortion_model 'brown'; expected one of plumb_bob"),
        ({"distortion_model": "rational_polynomial"}, r"rational_polynomial takes 8 or 12 or 14 .* got 5"),
        ({"distortion_model": "equidistant"}, r"equidistant takes 4 distortion coefficients, got 5"),
        ({"distortion_model": "none"}, r"'none' with non-zero coefficients"),
        ({"camera_name": 7}, r"'camera_name' must be a string"),
    ],
)
def test_bad_ros_dicts_are_rejected(changes: dict[str, object], pattern: str) -> None:
    with pytest.raises(CalibrationError, match=r"^calib\.yaml: .*" + pattern):
        calibration_from_ros_dict(with_changes(**changes), "calib.yaml")


def test_transposed_camera_matrix_is_rejected() -> None:
    transposed = np.reshape(K_LIST, (3, 3)).T.ravel().tolist()
    with pytest.raises(CalibrationError, match="transposed"):
        calibration_from_ros_dict(with_changes(camera_matrix={"rows": 3, "cols": 3, "data": transposed}), "c.yaml")


def test_record_errors_carry_the_file_name() -> None:
    data = with_changes(image_width=0)
    with pytest.raises(CalibrationError, match=r"^calib\.yaml: calibration image size must be positive, got 0x480"):
        calibration_from_ros_dict(data, "calib.yaml")


@pytest.mark.parametrize(
    ("name", "count", "model"),
    [
        ("plumb_bob", 4, DistortionModel.PLUMB_BOB),
        ("rational_polynomial", 8, DistortionModel.RATIONAL_POLYNOMIAL),
        ("equidistant", 4, DistortionModel.EQUIDISTANT),
        ("fisheye", 4, DistortionModel.EQUIDISTANT),
        ("Plumb_Bob", 5, DistortionModel.PLUMB_BOB),
    ],
)
def test_models_and_counts_ros_accepts(name: str, count: int, model: DistortionModel) -> None:
    coefficients = [0.01 * (i + 1) for i in range(count)]
    data = with_changes(distortion_model=name, distortion_coefficients={"rows": 1, "cols": count, "data": coefficients})
    calib = calibration_from_ros_dict(data, "calib.yaml")
    assert calib.distortion_model is model
    np.testing.assert_array_equal(calib.D, coefficients)


def test_none_model_with_zero_coefficients_has_empty_d() -> None:
    data = with_changes(distortion_model="", distortion_coefficients={"rows": 1, "cols": 5, "data": [0] * 5})
    calib = calibration_from_ros_dict(data, "calib.yaml")
    assert calib.distortion_model is DistortionModel.NONE
    assert calib.D.shape == (0,)


# --- writing camera_info -----------------------------------------------------------------------


def test_ros_dict_from_calibration_layout() -> None:
    calib = calibration_from_ros_dict(ros_dict(), "calib.yaml")
    data = ros_dict_from_calibration(calib)
    assert list(data) == list(ros_dict())
    assert data["camera_matrix"] == {"rows": 3, "cols": 3, "data": K_LIST}
    assert data["distortion_coefficients"] == {"rows": 1, "cols": 5, "data": D_LIST}
    assert data["rectification_matrix"] == {"rows": 3, "cols": 3, "data": [1.0, 0, 0, 0, 1, 0, 0, 0, 1]}
    assert data["projection_matrix"] == {
        "rows": 3,
        "cols": 4,
        "data": [*K_LIST[:3], 0, *K_LIST[3:6], 0, 0, 0, 1, 0],
    }
    assert calibration_from_ros_dict(data, "again.yaml").same_as(calib)


def test_none_model_is_written_as_plumb_bob_zeros() -> None:
    calib = CameraCalibration.from_fov(320, 240, math.radians(60.0))
    data = ros_dict_from_calibration(calib)
    assert data["distortion_model"] == "plumb_bob"
    assert data["distortion_coefficients"] == {"rows": 1, "cols": 5, "data": [0.0] * 5}
    back = calibration_from_ros_dict(data, "c.yaml")
    assert not back.has_distortion
    np.testing.assert_array_equal(back.K, calib.K)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    size=st.tuples(st.integers(1, 4096), st.integers(1, 4096)),
    f=st.tuples(st.floats(1.0, 5e3), st.floats(1.0, 5e3)),
    c=st.tuples(st.floats(-1e3, 5e3), st.floats(-1e3, 5e3)),
    model_count=st.sampled_from([("plumb_bob", 5), ("plumb_bob", 4), ("rational_polynomial", 8), ("equidistant", 4)]),
    coefficient=st.floats(-2.0, 2.0),
)
def test_ros_dict_round_trip(
    size: tuple[int, int],
    f: tuple[float, float],
    c: tuple[float, float],
    model_count: tuple[str, int],
    coefficient: float,
) -> None:
    K = np.array([[f[0], 0.0, c[0]], [0.0, f[1], c[1]], [0.0, 0.0, 1.0]])
    model, count = DistortionModel(model_count[0]), model_count[1]
    calib = CameraCalibration(size[0], size[1], K, np.full(count, coefficient), model, "cam_1")
    assert calibration_from_ros_dict(ros_dict_from_calibration(calib), "rt.yaml").same_as(calib)


# --- OpenCV ------------------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("shape", "model"),
    [
        ((1, 5), DistortionModel.PLUMB_BOB),
        ((5, 1), DistortionModel.PLUMB_BOB),
        ((8,), DistortionModel.RATIONAL_POLYNOMIAL),
        ((1, 14), DistortionModel.RATIONAL_POLYNOMIAL),
        ((0,), DistortionModel.NONE),
    ],
)
def test_opencv_model_from_count(shape: tuple[int, ...], model: DistortionModel) -> None:
    D = np.arange(1, 1 + int(np.prod(shape)), dtype=np.float64).reshape(shape) * 1e-3
    calib = calibration_from_opencv(np.reshape(K_LIST, (3, 3)), D, 640, 480, "cv.yaml")
    assert calib.distortion_model is model
    assert calib.D.shape == (D.size,)
    np.testing.assert_array_equal(calib.D, D.ravel())
    assert calib.frame_id == "camera_optical"


def test_opencv_fisheye_needs_the_model() -> None:
    D = np.array([0.1, 0.01, 0.001, 0.0001])
    calib = calibration_from_opencv(np.reshape(K_LIST, (3, 3)), D, 640, 480, "cv.yaml", DistortionModel.EQUIDISTANT)
    assert calib.distortion_model is DistortionModel.EQUIDISTANT


@pytest.mark.parametrize(
    ("K", "D", "pattern"),
    [
        (np.eye(3)[:2], np.zeros(5), r"camera matrix must be 3x3, got shape \(2, 3\)"),
        (np.reshape(K_LIST, (3, 3)), np.zeros(6), r"6 distortion coefficients fit no OpenCV model"),
    ],
)
def test_opencv_bad_input(K: np.ndarray, D: np.ndarray, pattern: str) -> None:
    with pytest.raises(CalibrationError, match=r"^cv\.yaml: " + pattern):
        calibration_from_opencv(K, D, 640, 480, "cv.yaml")


def test_opencv_dict_aliases_and_extras() -> None:
    nodes = {
        "K": np.reshape(K_LIST, (3, 3)),
        "D": np.array([[0.1, 0.01, 0.0, 0.0]]),
        "width": 800,
        "height": 600,
        "fisheye_model": 1,
        "avg_reprojection_error": 0.3,
        "camera_name": "fish",
    }
    calib = calibration_from_opencv_dict(nodes, "cv.yaml")
    assert (calib.width_px, calib.height_px, calib.frame_id) == (800, 600, "fish")
    assert calib.distortion_model is DistortionModel.EQUIDISTANT
    np.testing.assert_array_equal(calib.D, [0.1, 0.01, 0.0, 0.0])


@pytest.mark.parametrize(
    ("nodes", "pattern"),
    [
        (
            {"K": np.eye(3), "camera_matrix": np.eye(3)},
            r"camera_matrix and K both give the camera_matrix; expected exactly one of camera_matrix, K,",
        ),
        (
            {"K": np.eye(3), "D": np.zeros(5)},
            r"no image_width found; expected exactly one of image_width, width",
        ),
        (
            {"K": [1, 2], "D": np.zeros(5), "width": 1, "height": 1},
            r"'camera_matrix' must be an !!opencv-matrix, got list \[1, 2\]",
        ),
        ({"K": np.eye(3), "D": np.zeros(5), "width": 1.5, "height": 1}, r"'image_width' must be an integer"),
    ],
)
def test_opencv_dict_bad_input(nodes: dict[str, object], pattern: str) -> None:
    with pytest.raises(CalibrationError, match=r"^cv\.yaml: " + pattern):
        calibration_from_opencv_dict(nodes, "cv.yaml")
