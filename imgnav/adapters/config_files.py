"""Camera calibration and robot profile files; the only module that imports yaml, tomllib and cv2.FileStorage.

Formats (the schemas live in :mod:`imgnav.session.calibration_schema`):

* ``.xml``: an OpenCV FileStorage calibration, read with ``cv2.FileStorage``.
* other names: a YAML file. It is OpenCV FileStorage YAML when it starts with ``%YAML:1.0`` or
  holds ``!!opencv-matrix`` (a missing ``%YAML:1.0`` header is added, since cv2 needs it);
  otherwise a ROS camera_info YAML, read with ``yaml.safe_load``.
* :func:`save_calibration` writes ROS camera_info YAML as ``camera_calibration_parsers`` does.
* Robot profiles are TOML, read with ``tomllib``.

Messages name the file as the caller gave it (``str(path)``). Every failure is a
:class:`CalibrationError` of one line; library errors are chained with ``from``.
"""

from __future__ import annotations

import tomllib
from pathlib import Path

import cv2
import numpy as np
import yaml

from imgnav.errors import CalibrationError
from imgnav.robot import RobotModel
from imgnav.robot.profile import model_from_dict
from imgnav.session.calibration import CameraCalibration
from imgnav.session.calibration_schema import (
    calibration_from_opencv_dict,
    calibration_from_ros_dict,
    ros_dict_from_calibration,
)

_CALIB_HINT = "pass --calib with a ROS camera_info YAML or an OpenCV calibration file"
_PROFILE_HINT = "pass --robot with a robot profile TOML"
_OPENCV_HEADER = "%YAML:1.0"


def load_calibration(path: Path) -> CameraCalibration:
    """Read a camera calibration from a ROS camera_info YAML or an OpenCV FileStorage file.

    Args:
        path: a ``.yaml``/``.yml`` (ROS or OpenCV) or ``.xml`` (OpenCV) file.

    Returns:
        The calibration; see :mod:`imgnav.session.calibration_schema` for the keys read.

    Raises:
        CalibrationError: the file is missing, unreadable, not valid YAML/XML, or its content
            is not a valid calibration.
    """
    source = str(path)
    if path.suffix.lower() == ".ini":
        msg = f"{source}: INI calibrations are not supported; convert it to a ROS camera_info YAML"
        raise CalibrationError(msg)
    text = _read_text(path, _CALIB_HINT)
    if path.suffix.lower() == ".xml":
        return calibration_from_opencv_dict(_opencv_nodes(text, source), source)
    if text.lstrip().startswith(_OPENCV_HEADER) or "!!opencv-matrix" in text:
        if not text.lstrip().startswith("%YAML"):
            text = f"{_OPENCV_HEADER}\n{text}"
        return calibration_from_opencv_dict(_opencv_nodes(text, source), source)
    data = _parse_yaml(text, source)
    return calibration_from_ros_dict(data, source)


def save_calibration(calib: CameraCalibration, path: Path) -> None:
    """Write a calibration as a ROS camera_info YAML, laid out as ``camera_calibration_parsers`` does.

    Args:
        calib: the calibration; a ``NONE`` model is written as ``plumb_bob`` with zeros.
        path: a ``.yaml`` or ``.yml`` file; replaced if it exists.

    Raises:
        CalibrationError: the name is not ``.yaml``/``.yml``, or the file cannot be written.
    """
    source = str(path)
    if path.suffix.lower() not in (".yaml", ".yml"):
        msg = f"{source}: calibrations are saved as ROS camera_info YAML; give the file a .yaml name"
        raise CalibrationError(msg)
    text = yaml.dump(
        ros_dict_from_calibration(calib),
        Dumper=_RosDumper,
        sort_keys=False,
        default_flow_style=False,
        width=1000,
    )
    try:
        path.write_text(text, encoding="utf-8")
    except OSError as err:
        msg = f"{source}: cannot be written ({err.strerror}); check that its folder exists and is writable"
        raise CalibrationError(msg) from err


def load_robot_profile(path: Path) -> RobotModel:
    """Read a robot profile TOML into the robot model.

    Args:
        path: a TOML file whose top-level keys are :class:`RobotModel` fields (angles as ``_deg``
            keys, in degrees) and an optional ``name``; see :mod:`imgnav.robot.profile`.

    Returns:
        The model, angles in radians; missing keys take the :class:`RobotModel` defaults.

    Raises:
        CalibrationError: the file is missing, unreadable, not valid TOML, or a key is unknown
            or has the wrong type or value.
    """
    source = str(path)
    text = _read_text(path, _PROFILE_HINT)
    try:
        data = tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        msg = f"{source}: TOML syntax error: {err}; fix the file"
        raise CalibrationError(msg) from err
    return model_from_dict(data, source)


class _RosDumper(yaml.SafeDumper):
    """Block mappings with flow-style lists (``data: [1.0, 0.0, ...]``), as the ROS parsers write."""


def _represent_list(dumper: yaml.SafeDumper, data: list[object]) -> yaml.SequenceNode:
    return dumper.represent_sequence("tag:yaml.org,2002:seq", data, flow_style=True)


_RosDumper.add_representer(list, _represent_list)


def _read_text(path: Path, hint: str) -> str:
    source = str(path)
    try:
        return path.read_text(encoding="utf-8")
    except FileNotFoundError as err:
        msg = f"{source}: not found; {hint}"
        raise CalibrationError(msg) from err
    except IsADirectoryError as err:
        msg = f"{source}: is a folder, not a file; {hint}"
        raise CalibrationError(msg) from err
    except PermissionError as err:
        msg = f"{source}: cannot be read (permission denied); check the file's permissions"
        raise CalibrationError(msg) from err
    except UnicodeDecodeError as err:
        msg = f"{source}: not a text file (not UTF-8); {hint}"
        raise CalibrationError(msg) from err
    except OSError as err:
        msg = f"{source}: cannot be read ({err.strerror}); {hint}"
        raise CalibrationError(msg) from err


def _parse_yaml(text: str, source: str) -> dict[str, object]:
    try:
        data = yaml.safe_load(text)
    except yaml.YAMLError as err:
        mark = getattr(err, "problem_mark", None)
        where = f" at line {mark.line + 1}, column {mark.column + 1}" if mark is not None else ""
        problem = getattr(err, "problem", None) or str(err).splitlines()[0]
        msg = f"{source}: YAML syntax error{where}: {problem}; fix the file or regenerate it"
        raise CalibrationError(msg) from err
    if not isinstance(data, dict):
        got = "nothing" if data is None else f"a {type(data).__name__}"
        msg = f"{source}: holds {got}, not a mapping of keys; expected a ROS camera_info YAML"
        raise CalibrationError(msg)
    return data


def _opencv_nodes(text: str, source: str) -> dict[str, object]:
    """The top-level nodes of an OpenCV FileStorage text: matrices, numbers and strings."""
    try:
        storage = cv2.FileStorage(text, cv2.FILE_STORAGE_READ | cv2.FILE_STORAGE_MEMORY)
    except (cv2.error, SystemError) as err:
        # cv2 reports parse errors as a SystemError whose cause is the cv2.error.
        cause = err.__cause__ if isinstance(err.__cause__, cv2.error) else err
        msg = f"{source}: not a readable OpenCV FileStorage file ({_cv_reason(cause)}); fix or regenerate it"
        raise CalibrationError(msg) from err
    try:
        root = storage.root()
        names = root.keys()  # a FileNode, not a dict: it has no __iter__ over keys
        return {name: _node_value(root.getNode(name), name, source) for name in names}
    finally:
        storage.release()


def _node_value(node: cv2.FileNode, name: str, source: str) -> object:
    if node.isInt():
        return int(node.real())
    if node.isReal():
        return node.real()
    if node.isString():
        return node.string()
    if node.isMap() and not node.getNode("dt").empty():
        try:
            return np.asarray(node.mat(), dtype=np.float64)
        except cv2.error as err:
            msg = f"{source}: matrix '{name}' is malformed ({_cv_reason(err)}); check its rows, cols and data"
            raise CalibrationError(msg) from err
    return None  # sequences and plain maps: calibration byproducts nobody here reads


def _cv_reason(err: BaseException) -> str:
    """cv2.error's own words; for parse errors OpenCV puts them, as "(line): text", in ``func``."""
    reason = str(getattr(err, "err", "") or err)
    func = str(getattr(err, "func", ""))
    if getattr(err, "code", None) == cv2.Error.StsParseError and func.startswith("("):
        line, _, text = func[1:].partition("): ")
        reason = f"line {line}: {text}" if line.isdigit() else func
    return " ".join(reason.split())
