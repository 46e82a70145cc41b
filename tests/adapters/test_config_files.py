"""Tests for reading and writing calibration and robot profile files (real files in tmp_path)."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from imgnav.adapters.config_files import load_calibration, load_robot_profile, save_calibration
from imgnav.errors import CalibrationError
from imgnav.robot import RobotModel
from imgnav.session.calibration import CameraCalibration, DistortionModel

# As camera_calibration_parsers (writeCalibrationYml) writes it.
ROS_YAML = """\
image_width: 640
image_height: 480
camera_name: narrow_stereo
camera_matrix:
  rows: 3
  cols: 3
  data: [430.21554, 0, 306.6913, 0, 430.53977, 227.22101, 0, 0, 1]
distortion_model: plumb_bob
distortion_coefficients:
  rows: 1
  cols: 5
  data: [-0.337586, 0.111612, -0.000218, -0.000459, 0]
rectification_matrix:
  rows: 3
  cols: 3
  data: [1, 0, 0, 0, 1, 0, 0, 0, 1]
projection_matrix:
  rows: 3
  cols: 4
  data: [377.02316, 0, 305.60015, 0, 0, 405.78455, 229.10496, 0, 0, 0, 1, 0]
"""
K_ROS = np.array([[430.21554, 0.0, 306.6913], [0.0, 430.53977, 227.22101], [0.0, 0.0, 1.0]])
K_CV = np.array([[512.5, 0.0, 319.25], [0.0, 511.75, 241.5], [0.0, 0.0, 1.0]])


def write_opencv(path: Path, nodes: dict[str, object]) -> None:
    """Write nodes with a real cv2.FileStorage, as OpenCV's calibration sample does."""
    storage = cv2.FileStorage(str(path), cv2.FILE_STORAGE_WRITE)
    for name, value in nodes.items():
        storage.write(name, value)  # type: ignore[call-overload]
    storage.release()


def raised(call: object, *args: object) -> str:
    with pytest.raises(CalibrationError) as info:
        call(*args)  # type: ignore[operator]
    message = str(info.value)
    assert "\n" not in message
    return message


# --- ROS YAML ----------------------------------------------------------------------------------


def test_load_ros_yaml(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text(ROS_YAML)
    calib = load_calibration(path)
    assert (calib.width_px, calib.height_px, calib.frame_id) == (640, 480, "narrow_stereo")
    np.testing.assert_array_equal(calib.K, K_ROS)
    np.testing.assert_array_equal(calib.D, [-0.337586, 0.111612, -0.000218, -0.000459, 0.0])
    assert calib.distortion_model is DistortionModel.PLUMB_BOB


def test_save_then_load_round_trips(tmp_path: Path) -> None:
    calib = CameraCalibration(
        1280,
        720,
        K_CV,
        np.array([0.1, -0.2, 0.001, 0.002, 0.05, 0.0, 0.01, 0.02]),
        DistortionModel.RATIONAL_POLYNOMIAL,
        "head_camera",
    )
    path = tmp_path / "out.yaml"
    save_calibration(calib, path)
    assert load_calibration(path).same_as(calib)
    text = path.read_text()
    assert text.startswith("image_width: 1280\nimage_height: 720\ncamera_name: head_camera\ncamera_matrix:\n")
    assert "  rows: 3\n  cols: 3\n  data: [512.5, 0.0, 319.25, 0.0, 511.75, 241.5, 0.0, 0.0, 1.0]\n" in text
    assert "distortion_model: rational_polynomial\n" in text


def test_handwritten_file_survives_save(tmp_path: Path) -> None:
    source, copy = tmp_path / "camera.yaml", tmp_path / "copy.yml"
    source.write_text(ROS_YAML)
    save_calibration(load_calibration(source), copy)
    assert load_calibration(copy).same_as(load_calibration(source))


def test_save_none_model_writes_plumb_bob(tmp_path: Path) -> None:
    path = tmp_path / "ideal.yaml"
    save_calibration(CameraCalibration.from_fov(640, 480, math.radians(90.0)), path)
    assert "distortion_model: plumb_bob\n" in path.read_text()
    assert "data: [0.0, 0.0, 0.0, 0.0, 0.0]" in path.read_text()
    assert load_calibration(path).fx == pytest.approx(320.0)


def test_save_refuses_non_yaml_names(tmp_path: Path) -> None:
    message = raised(save_calibration, CameraCalibration.from_fov(64, 48, 1.0), tmp_path / "c.xml")
    assert "give the file a .yaml name" in message
    assert not (tmp_path / "c.xml").exists()


def test_save_into_missing_folder(tmp_path: Path) -> None:
    message = raised(save_calibration, CameraCalibration.from_fov(64, 48, 1.0), tmp_path / "no" / "c.yaml")
    assert "cannot be written" in message and "folder exists" in message


def test_unknown_key_in_file_is_named(tmp_path: Path) -> None:
    path = tmp_path / "calib.yaml"
    path.write_text(ROS_YAML.replace("camera_matrix:", "camera_matrx:"))
    message = raised(load_calibration, path)
    assert message.startswith(f"{path}: unknown key 'camera_matrx'; expected one of image_width")


def test_wrong_rows_cols_in_file(tmp_path: Path) -> None:
    path = tmp_path / "calib.yaml"
    path.write_text(ROS_YAML.replace("  rows: 1\n  cols: 5", "  rows: 1\n  cols: 4"))
    message = raised(load_calibration, path)
    assert "'distortion_coefficients' has rows*cols = 1*4 = 4 but 5 data values" in message


def test_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    message = raised(load_calibration, path)
    assert message == f"{path}: not found; pass --calib with a ROS camera_info YAML or an OpenCV calibration file"


def test_folder_instead_of_file(tmp_path: Path) -> None:
    assert "is a folder, not a file" in raised(load_calibration, tmp_path)


def test_bad_yaml_syntax_names_the_line(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text(ROS_YAML.replace("data: [1, 0, 0, 0, 1, 0, 0, 0, 1]", "data: [1, 0, 0, 0, 1, 0"))
    message = raised(load_calibration, path)
    assert message.startswith(f"{path}: YAML syntax error at line 17, column 18: expected ',' or ']'")


@pytest.mark.parametrize(("text", "got"), [("", "nothing"), ("- 1\n- 2\n", "a list"), ("just text\n", "a str")])
def test_yaml_that_is_not_a_mapping(tmp_path: Path, text: str, got: str) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text(text)
    assert f"holds {got}, not a mapping" in raised(load_calibration, path)


def test_binary_file(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_bytes(b"\xff\xfe\x00\x81")
    assert "not a text file" in raised(load_calibration, path)


# --- OpenCV FileStorage ------------------------------------------------------------------------


def test_load_opencv_yaml_written_by_filestorage(tmp_path: Path) -> None:
    path = tmp_path / "out_camera_data.yml"
    D = np.array([[0.12], [-0.25], [0.001], [-0.002], [0.08]])
    write_opencv(
        path,
        {
            "calibration_time": "today",
            "nr_of_frames": 25,
            "image_width": 640,
            "image_height": 480,
            "board_width": 9,
            "flags": 0,
            "fisheye_model": 0,
            "camera_matrix": K_CV,
            "distortion_coefficients": D,
            "avg_reprojection_error": 0.31,
            "per_view_reprojection_errors": np.ones((25, 1)),
        },
    )
    assert path.read_text().startswith("%YAML:1.0")
    calib = load_calibration(path)
    assert (calib.width_px, calib.height_px) == (640, 480)
    np.testing.assert_array_equal(calib.K, K_CV)
    np.testing.assert_array_equal(calib.D, D.ravel())
    assert calib.distortion_model is DistortionModel.PLUMB_BOB


def test_load_opencv_fisheye_with_aliases(tmp_path: Path) -> None:
    path = tmp_path / "fisheye.yaml"
    write_opencv(
        path,
        {
            "K": K_CV,
            "D": np.array([[0.1, 0.02, 0.003, 0.0004]]),
            "width": 1024,
            "height": 768,
            "fisheye_model": 1,
        },
    )
    calib = load_calibration(path)
    assert calib.distortion_model is DistortionModel.EQUIDISTANT
    assert (calib.width_px, calib.height_px) == (1024, 768)
    np.testing.assert_array_equal(calib.D, [0.1, 0.02, 0.003, 0.0004])


def test_load_opencv_xml(tmp_path: Path) -> None:
    path = tmp_path / "camera.xml"
    write_opencv(path, {"image_width": 320, "image_height": 240, "cameraMatrix": K_CV, "distCoeffs": np.zeros((1, 8))})
    calib = load_calibration(path)
    assert calib.distortion_model is DistortionModel.RATIONAL_POLYNOMIAL
    np.testing.assert_array_equal(calib.K, K_CV)


def test_opencv_yaml_without_header(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    write_opencv(
        path,
        {
            "image_width": 640,
            "image_height": 480,
            "camera_matrix": K_CV,
            "distortion_coefficients": np.zeros(5),
        },
    )
    path.write_text(path.read_text().split("\n", 1)[1])  # drop "%YAML:1.0", as hand-edited files often do
    np.testing.assert_array_equal(load_calibration(path).K, K_CV)


def test_opencv_malformed_matrix(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    write_opencv(
        path,
        {
            "image_width": 640,
            "image_height": 480,
            "camera_matrix": K_CV,
            "distortion_coefficients": np.zeros(5),
        },
    )
    path.write_text(path.read_text().replace("   rows: 3\n   cols: 3", "   rows: 3\n   cols: 2", 1))
    message = raised(load_calibration, path)
    assert "matrix 'camera_matrix' is malformed" in message


def test_opencv_syntax_error(tmp_path: Path) -> None:
    path = tmp_path / "camera.yaml"
    path.write_text("%YAML:1.0\n---\ncamera_matrix: !!opencv-matrix\n   rows: [3\n")
    message = raised(load_calibration, path)
    assert message.startswith(f"{path}: not a readable OpenCV FileStorage file (line 4: Missing , between")


def test_opencv_missing_camera_matrix(tmp_path: Path) -> None:
    path = tmp_path / "camera.xml"
    write_opencv(path, {"image_width": 640, "image_height": 480, "distortion_coefficients": np.zeros(5)})
    assert "no camera_matrix found; expected exactly one of camera_matrix, K, cameraMatrix" in raised(
        load_calibration, path
    )


# --- robot profile -----------------------------------------------------------------------------

PROFILE_TOML = """\
name = "pioneer-3dx"
camera_height_m = 0.52
floor_tilt_deg = 40.0
floor_pans_deg = [-80, -40, 0, 40, 80]
robot_width_m = 0.45
wheel_base_m = 0.38
"""


def test_load_robot_profile(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text(PROFILE_TOML)
    profile = load_robot_profile(path)
    assert profile.camera_height_m == 0.52
    assert profile.floor_tilt_rad == pytest.approx(math.radians(40.0))
    assert profile.floor_pans_rad == pytest.approx(tuple(math.radians(a) for a in (-80, -40, 0, 40, 80)))
    assert (profile.robot_width_m, profile.wheel_base_m) == (0.45, 0.38)


def test_robot_profile_defaults(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text("# nothing set\ncamera_height_m = 0.3\n")
    profile = load_robot_profile(path)
    assert profile.camera_height_m == 0.3
    assert profile.floor_tilt_rad == RobotModel().floor_tilt_rad
    assert profile.floor_pans_rad == RobotModel().floor_pans_rad


def test_robot_profile_wrong_type(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text(PROFILE_TOML.replace("camera_height_m = 0.52", 'camera_height_m = "0.52"'))
    assert raised(load_robot_profile, path) == f"{path}: 'camera_height_m' must be like 0.4, got str '0.52'"


def test_robot_profile_unknown_key(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text(PROFILE_TOML + "tilt_deg = 3\n")
    assert raised(load_robot_profile, path).startswith(f"{path}: unknown key 'tilt_deg'; expected one of name,")


def test_robot_profile_syntax_error(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    path.write_text("camera_height_m = = 0.4\n")
    message = raised(load_robot_profile, path)
    assert message.startswith(f"{path}: TOML syntax error: ") and "line 1" in message


def test_robot_profile_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "robot.toml"
    assert raised(load_robot_profile, path) == f"{path}: not found; pass --robot with a robot profile TOML"
