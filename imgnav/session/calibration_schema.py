"""Camera calibrations and robot profiles from the values their config files parse to, and back.

Pure: the functions here take already-parsed values (YAML/TOML mappings, OpenCV matrices) and
return :class:`CameraCalibration`; reading and writing files is
``imgnav.adapters.config_files``'s job. ``source`` names the file and appears in every message.

Formats (decisions documented on each function):
    ROS camera_info YAML: keys :data:`ROS_KEYS`, unknown keys are errors, ``camera_name`` is
    the ``frame_id``. OpenCV FileStorage: keys :data:`OPENCV_KEY_ALIASES` plus optional
    ``distortion_model``, ``fisheye_model`` and ``camera_name``; other keys are ignored (OpenCV's
    calibration sample also writes board sizes, flags, reprojection errors, extrinsics).
    Robot profiles: :mod:`imgnav.session.robot_schema`.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import TypeVar

import numpy as np
from numpy.typing import ArrayLike, NDArray

from imgnav.errors import CalibrationError
from imgnav.session.calibration import CameraCalibration, DistortionModel
from imgnav.session.config_values import describe, float_value, int_value, reject_unknown, str_value, with_source

_T = TypeVar("_T")

ROS_KEYS = (
    "image_width", "image_height", "camera_name", "camera_matrix", "distortion_model",
    "distortion_coefficients", "rectification_matrix", "projection_matrix",
)  # fmt: skip
_ROS_REQUIRED = ("image_width", "image_height", "camera_matrix", "distortion_coefficients")
_MATRIX_KEYS = ("rows", "cols", "data")

OPENCV_KEY_ALIASES: Mapping[str, tuple[str, ...]] = {
    "camera_matrix": ("camera_matrix", "K", "cameraMatrix"),
    "distortion_coefficients": ("distortion_coefficients", "D", "distCoeffs", "dist_coeffs"),
    "image_width": ("image_width", "width"),
    "image_height": ("image_height", "height"),
}

_MODEL_NAMES: Mapping[str, DistortionModel] = {
    "plumb_bob": DistortionModel.PLUMB_BOB,
    "rational_polynomial": DistortionModel.RATIONAL_POLYNOMIAL,
    "equidistant": DistortionModel.EQUIDISTANT,
    "fisheye": DistortionModel.EQUIDISTANT,  # the name some drivers and Kalibr use
    "none": DistortionModel.NONE,
    "": DistortionModel.NONE,  # an uncalibrated ROS CameraInfo
}
# Counts cv2 accepts for each model; 12 and 14 add OpenCV's thin-prism and tilt terms.
_COEFFICIENT_COUNTS: Mapping[DistortionModel, tuple[int, ...]] = {
    DistortionModel.PLUMB_BOB: (4, 5),
    DistortionModel.RATIONAL_POLYNOMIAL: (8, 12, 14),
    DistortionModel.EQUIDISTANT: (4,),
}
_PINHOLE_MODELS = (DistortionModel.PLUMB_BOB, DistortionModel.RATIONAL_POLYNOMIAL)
# 4 coefficients are plumb_bob unless the file says fisheye.
_MODEL_FROM_COUNT = {0: DistortionModel.NONE} | {n: m for m in _PINHOLE_MODELS for n in _COEFFICIENT_COUNTS[m]}


def calibration_from_ros_dict(data: Mapping[str, object], source: str) -> CameraCalibration:
    """Build a calibration from a parsed ROS camera_info YAML (``camera_calibration_parsers``).

    Args:
        data: the YAML document's top-level mapping.
        source: the file name, for messages.

    Returns:
        The calibration; ``K`` (3, 3) px, ``D`` (N,) in the file's model, ``frame_id`` from
        ``camera_name``.

    Raises:
        CalibrationError: a key is unknown, missing or of the wrong type, a matrix's
            ``rows * cols`` disagrees with its data, or the distortion model or count is wrong.
    """
    reject_unknown(data, ROS_KEYS, source)
    for key in _ROS_REQUIRED:
        if key not in data:
            msg = f"{source}: missing key '{key}'; a ROS camera_info YAML needs {', '.join(_ROS_REQUIRED)}"
            raise CalibrationError(msg)
    width = int_value(data["image_width"], "image_width", source)
    height = int_value(data["image_height"], "image_height", source)
    K = _ros_matrix(data, "camera_matrix", source, (3, 3))
    coefficients = _ros_matrix(data, "distortion_coefficients", source, None).ravel()
    for key, shape in (("rectification_matrix", (3, 3)), ("projection_matrix", (3, 4))):
        if key in data:
            _ros_matrix(data, key, source, shape)
    model_name = str_value(data.get("distortion_model", "plumb_bob"), "distortion_model", source)
    model = _model_from_name(model_name, source)
    frame_id = str_value(data.get("camera_name", "camera_optical"), "camera_name", source)
    D = _checked_coefficients(coefficients, model, source)
    _check_camera_matrix(K, "camera_matrix", source)
    return with_source(source, lambda: CameraCalibration(width, height, K, D, model, frame_id))


def calibration_from_opencv(
    K: ArrayLike, D: ArrayLike, width: int, height: int, source: str, model: DistortionModel | None = None
) -> CameraCalibration:
    """Build a calibration from OpenCV's camera matrix and distortion vector.

    Args:
        K: (3, 3) camera matrix, px.
        D: distortion coefficients, any of (N,), (1, N), (N, 1); N in 0, 4, 5, 8, 12, 14.
        width, height: image size in px the intrinsics belong to.
        source: the file name, for messages.
        model: the lens model; ``None`` infers it from N (4 or 5 plumb_bob, 8/12/14
            rational_polynomial, 0 none). A fisheye (``cv2.fisheye``) calibration must say
            ``DistortionModel.EQUIDISTANT``, since 4 coefficients are ambiguous.

    Returns:
        The calibration, ``frame_id`` ``camera_optical``.

    Raises:
        CalibrationError: K is not a 3x3 camera matrix, or N does not fit the model.
    """
    K_arr = np.asarray(K, dtype=np.float64)
    if K_arr.shape != (3, 3):
        msg = f"{source}: camera matrix must be 3x3, got shape {K_arr.shape}; check the camera_matrix entry"
        raise CalibrationError(msg)
    coefficients = np.asarray(D, dtype=np.float64).ravel()
    if model is None:
        if coefficients.size not in _MODEL_FROM_COUNT:
            msg = f"{source}: {coefficients.size} distortion coefficients fit no OpenCV model (4, 5, 8, 12, 14)"
            raise CalibrationError(msg)
        model = _MODEL_FROM_COUNT[coefficients.size]
    _check_camera_matrix(K_arr, "camera matrix", source)
    D_arr = _checked_coefficients(coefficients, model, source)
    w = int_value(width, "image_width", source)
    h = int_value(height, "image_height", source)
    return with_source(source, lambda: CameraCalibration(w, h, K_arr, D_arr, model))


def calibration_from_opencv_dict(data: Mapping[str, object], source: str) -> CameraCalibration:
    """Build a calibration from the top-level nodes of an OpenCV FileStorage file.

    Args:
        data: node name -> value (matrices as numpy arrays, numbers, strings); names as in
            :data:`OPENCV_KEY_ALIASES`, others ignored.
        source: the file name, for messages.

    Returns:
        The calibration; ``frame_id`` from ``camera_name`` if present.

    Raises:
        CalibrationError: a field is missing, given under two names, or wrong.
    """
    fields: dict[str, object] = {}
    for field, aliases in OPENCV_KEY_ALIASES.items():
        present = [name for name in aliases if name in data]
        if len(present) != 1:
            problem = f"{' and '.join(present)} both give the {field}" if present else f"no {field} found"
            msg = f"{source}: {problem}; expected exactly one of {', '.join(aliases)}"
            raise CalibrationError(msg)
        fields[field] = data[present[0]]
    K, D = fields["camera_matrix"], fields["distortion_coefficients"]
    for field, value in (("camera_matrix", K), ("distortion_coefficients", D)):
        if not isinstance(value, np.ndarray):
            msg = f"{source}: '{field}' must be an !!opencv-matrix, got {describe(value)}"
            raise CalibrationError(msg)
    model: DistortionModel | None = None
    if "distortion_model" in data:
        model = _model_from_name(str_value(data["distortion_model"], "distortion_model", source), source)
    elif data.get("fisheye_model") not in (None, 0):
        model = DistortionModel.EQUIDISTANT
    width = int_value(fields["image_width"], "image_width", source)
    height = int_value(fields["image_height"], "image_height", source)
    calib = calibration_from_opencv(np.asarray(K), np.asarray(D), width, height, source, model)
    if "camera_name" in data:
        return dataclasses.replace(calib, frame_id=str_value(data["camera_name"], "camera_name", source))
    return calib


def ros_dict_from_calibration(calib: CameraCalibration) -> dict[str, object]:
    """The ROS camera_info YAML mapping of a calibration (inverse of :func:`calibration_from_ros_dict`).

    ROS has no ``none`` model (image_geometry treats unknown models as "cannot rectify"), so a
    ``NONE`` calibration is written as ``plumb_bob`` with five zeros. Rectification is the
    identity and the projection matrix is ``[K | 0]``, as for an unrectified monocular camera.

    Args:
        calib: the calibration.

    Returns:
        A mapping of plain ints, floats, strings and lists, in the parsers' key order.
    """
    model, D = calib.distortion_model, calib.D
    if model is DistortionModel.NONE:
        model, D = DistortionModel.PLUMB_BOB, np.zeros(5)
    P = np.hstack([calib.K, np.zeros((3, 1))])
    return {
        "image_width": int(calib.width_px),
        "image_height": int(calib.height_px),
        "camera_name": calib.frame_id,
        "camera_matrix": _ros_matrix_dict(calib.K),
        "distortion_model": str(model),
        "distortion_coefficients": _ros_matrix_dict(np.reshape(D, (1, -1))),
        "rectification_matrix": _ros_matrix_dict(np.eye(3)),
        "projection_matrix": _ros_matrix_dict(P),
    }


def _ros_matrix(
    data: Mapping[str, object], key: str, source: str, shape: tuple[int, int] | None
) -> NDArray[np.float64]:
    node = data[key]
    if not isinstance(node, Mapping):
        msg = f"{source}: '{key}' must be a mapping with rows, cols and data, got {describe(node)}"
        raise CalibrationError(msg)
    reject_unknown(node, _MATRIX_KEYS, source, prefix=f"{key}.")
    for part in _MATRIX_KEYS:
        if part not in node:
            msg = f"{source}: '{key}' lacks '{part}'; a ROS matrix has rows, cols and data"
            raise CalibrationError(msg)
    rows = int_value(node["rows"], f"{key}.rows", source)
    cols = int_value(node["cols"], f"{key}.cols", source)
    values = node["data"]
    if not isinstance(values, list | tuple):
        msg = f"{source}: '{key}.data' must be a flat list of numbers, got {describe(values)}"
        raise CalibrationError(msg)
    if rows < 0 or cols < 0 or rows * cols != len(values):
        got = f"rows*cols = {rows}*{cols} = {rows * cols} but {len(values)} data values"
        msg = f"{source}: '{key}' has {got}; fix rows/cols or the data"
        raise CalibrationError(msg)
    if shape is not None and (rows, cols) != shape:
        msg = f"{source}: '{key}' must be {shape[0]}x{shape[1]}, got {rows}x{cols}"
        raise CalibrationError(msg)
    floats = [float_value(v, f"{key}.data[{i}]", source) for i, v in enumerate(values)]
    return np.array(floats, dtype=np.float64).reshape(rows, cols)


def _ros_matrix_dict(matrix: NDArray[np.float64]) -> dict[str, object]:
    rows, cols = matrix.shape
    return {"rows": int(rows), "cols": int(cols), "data": [float(v) for v in matrix.ravel()]}


def _model_from_name(name: str, source: str) -> DistortionModel:
    model = _MODEL_NAMES.get(name.strip().lower())
    if model is None:
        known = ", ".join(n for n in _MODEL_NAMES if n)
        msg = f"{source}: unknown distortion_model '{name}'; expected one of {known}"
        raise CalibrationError(msg)
    return model


def _checked_coefficients(coeffs: NDArray[np.float64], model: DistortionModel, source: str) -> NDArray[np.float64]:
    if not np.all(np.isfinite(coeffs)):
        msg = f"{source}: distortion coefficients must be finite, got {coeffs.tolist()}"
        raise CalibrationError(msg)
    if model is DistortionModel.NONE:
        if np.any(coeffs != 0.0):
            msg = f"{source}: distortion model 'none' with non-zero coefficients; name the lens model"
            raise CalibrationError(msg)
        return np.zeros(0)
    if coeffs.size not in _COEFFICIENT_COUNTS[model]:
        expected = " or ".join(str(c) for c in _COEFFICIENT_COUNTS[model])
        msg = f"{source}: {model} takes {expected} distortion coefficients, got {coeffs.size}"
        raise CalibrationError(msg)
    return coeffs.copy()


def _check_camera_matrix(K: NDArray[np.float64], key: str, source: str) -> None:
    if not np.allclose(K[2], (0.0, 0.0, 1.0)):
        msg = f"{source}: {key} must end in the row 0 0 1, got {K[2].tolist()}; is it transposed?"
        raise CalibrationError(msg)
