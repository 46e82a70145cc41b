"""Conversions between imgnav records and ROS 2 / Foxglove messages.

Decoded messages arrive in three shapes: mcap-ros2 objects (CDR), protobuf messages and plain
dicts (JSON encoding). ``_field`` reads all three alike.
"""

from __future__ import annotations

import base64
from typing import Any

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.mcap import topics
from imgnav.errors import SessionError
from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D

Msg = Any  # a decoded message: an mcap-ros2 object, a protobuf message or a dict


def _field(msg: Msg, name: str) -> Any:
    if isinstance(msg, dict):
        return msg.get(name)
    return getattr(msg, name, None)


def _bytes(value: Any) -> bytes:
    if isinstance(value, str):  # JSON encodes bytes as base64
        return base64.b64decode(value)
    if isinstance(value, bytes | bytearray | memoryview):
        return bytes(value)
    return bytes(np.asarray(value, dtype=np.uint8))


def _ros_time(stamp_ns: int) -> dict[str, int]:
    return {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000}


def _header(stamp_ns: int, frame_id: str) -> dict[str, Any]:
    return {"stamp": _ros_time(stamp_ns), "frame_id": frame_id}


def stamp_ns_of(msg: Msg, fallback_ns: int) -> int:
    """The message's own stamp (ROS header or Foxglove timestamp), else ``fallback_ns``."""
    header = _field(msg, "header")
    stamp = _field(header, "stamp") if header is not None else _field(msg, "timestamp")
    if stamp is None:
        return fallback_ns
    sec = _field(stamp, "sec")
    if sec is None:
        sec = _field(stamp, "seconds")
    nsec = _field(stamp, "nanosec")
    if nsec is None:
        nsec = _field(stamp, "nsec")
    if nsec is None:
        nsec = _field(stamp, "nanos")
    total = int(sec or 0) * 1_000_000_000 + int(nsec or 0)
    return total if total > 0 else fallback_ns


# --- writing -------------------------------------------------------------------------------


def compressed_image_msg(stamp_ns: int, fmt: str, data: bytes, frame_id: str) -> dict[str, Any]:
    return {"header": _header(stamp_ns, frame_id), "format": fmt, "data": data}


def camera_info_msg(stamp_ns: int, calib: CameraCalibration) -> dict[str, Any]:
    K = calib.K
    P = np.zeros((3, 4))
    P[:, :3] = K
    model = "" if calib.distortion_model == DistortionModel.NONE else str(calib.distortion_model)
    return {
        "header": _header(stamp_ns, calib.frame_id),
        "height": calib.height_px,
        "width": calib.width_px,
        "distortion_model": model,
        "d": [float(v) for v in calib.D],
        "k": [float(v) for v in K.ravel()],
        "r": [1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        "p": [float(v) for v in P.ravel()],
        "binning_x": 0,
        "binning_y": 0,
        "roi": {"x_offset": 0, "y_offset": 0, "height": 0, "width": 0, "do_rectify": False},
    }


def joint_state_msg(stamp_ns: int, head: HeadAngles) -> dict[str, Any]:
    return {
        "header": _header(stamp_ns, ""),
        "name": [topics.PAN_JOINT, topics.TILT_JOINT],
        "position": [head.pan_rad, head.tilt_rad],
        "velocity": [],
        "effort": [],
    }


def _pose(pose: Pose2D) -> dict[str, Any]:
    qx, qy, qz, qw = pose.quaternion()
    return {
        "position": {"x": pose.x_m, "y": pose.y_m, "z": 0.0},
        "orientation": {"x": qx, "y": qy, "z": qz, "w": qw},
    }


def odometry_msg(stamp_ns: int, pose: Pose2D) -> dict[str, Any]:
    zero3 = {"x": 0.0, "y": 0.0, "z": 0.0}
    return {
        "header": _header(stamp_ns, topics.ODOM_FRAME),
        "child_frame_id": topics.BASE_FRAME,
        "pose": {"pose": _pose(pose), "covariance": [0.0] * 36},
        "twist": {"twist": {"linear": zero3, "angular": zero3}, "covariance": [0.0] * 36},
    }


def tf_msg(stamp_ns: int, pose: Pose2D) -> dict[str, Any]:
    p = _pose(pose)
    transform = {"translation": p["position"], "rotation": p["orientation"]}
    return {
        "transforms": [
            {
                "header": _header(stamp_ns, topics.ODOM_FRAME),
                "child_frame_id": topics.BASE_FRAME,
                "transform": transform,
            }
        ]
    }


def pose_stamped_msg(stamp_ns: int, pose: Pose2D, frame_id: str = "world") -> dict[str, Any]:
    return {"header": _header(stamp_ns, frame_id), "pose": _pose(pose)}


# --- reading -------------------------------------------------------------------------------


def _raw_to_bgr(msg: Msg) -> tuple[NDArray[np.uint8], str]:
    width, height = int(_field(msg, "width")), int(_field(msg, "height"))
    encoding = str(_field(msg, "encoding")).lower()
    step = int(_field(msg, "step") or 0)
    channels = {"mono8": 1, "8uc1": 1, "bgr8": 3, "rgb8": 3, "8uc3": 3, "bgra8": 4, "rgba8": 4}.get(encoding)
    if channels is None:
        msg_text = f"raw image encoding '{encoding}' is not supported; use bgr8, rgb8, mono8 or compressed images"
        raise SessionError(msg_text)
    buf = np.frombuffer(_bytes(_field(msg, "data")), dtype=np.uint8)
    step = step or width * channels
    if buf.size < step * height:
        msg_text = f"raw image holds {buf.size} bytes, expected {step * height} for {width}x{height} {encoding}"
        raise SessionError(msg_text)
    rows = buf[: step * height].reshape(height, step)[:, : width * channels].reshape(height, width, channels)
    conversions = {1: cv2.COLOR_GRAY2BGR, 4: cv2.COLOR_BGRA2BGR if encoding == "bgra8" else cv2.COLOR_RGBA2BGR}
    if channels in conversions:
        return np.ascontiguousarray(cv2.cvtColor(rows, conversions[channels])), encoding
    if encoding == "rgb8":
        return np.ascontiguousarray(rows[:, :, ::-1]), encoding
    return np.ascontiguousarray(rows), encoding


def image_from_msg(schema_name: str, msg: Msg) -> tuple[NDArray[np.uint8], str]:
    """Decode an image message to (H, W, 3) uint8 BGR and name its encoding."""
    if schema_name in topics.RAW_IMAGE_TYPES:
        return _raw_to_bgr(msg)
    data = np.frombuffer(_bytes(_field(msg, "data")), dtype=np.uint8)
    fmt = str(_field(msg, "format") or "").lower()
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None
    if image is None:
        msg_text = f"a compressed image (format '{fmt}', {data.size} bytes) cannot be decoded"
        raise SessionError(msg_text)
    return image.astype(np.uint8, copy=False), fmt.split(";")[0].strip() or "compressed"


def image_size_from_msg(schema_name: str, msg: Msg) -> tuple[int, int, str]:
    """(width, height, encoding) of an image message."""
    if schema_name in topics.RAW_IMAGE_TYPES:
        return int(_field(msg, "width")), int(_field(msg, "height")), str(_field(msg, "encoding"))
    image, fmt = image_from_msg(schema_name, msg)
    return image.shape[1], image.shape[0], fmt


def calibration_from_msg(msg: Msg) -> CameraCalibration | None:
    """Intrinsics from a CameraInfo / CameraCalibration message; None when K is all zero."""
    K = np.asarray(_field(msg, "k") if _field(msg, "k") is not None else _field(msg, "K"), dtype=np.float64)
    D = np.asarray(_field(msg, "d") if _field(msg, "d") is not None else _field(msg, "D"), dtype=np.float64)
    if K.size != 9 or not np.any(K):
        return None
    name = str(_field(msg, "distortion_model") or "").lower()
    model = {"fisheye": "equidistant", "": "none" if not np.any(D) else "plumb_bob"}.get(name, name)
    try:
        distortion = DistortionModel(model)
    except ValueError:
        distortion = DistortionModel.PLUMB_BOB
    header = _field(msg, "header")
    frame_id = str(_field(header, "frame_id") if header is not None else _field(msg, "frame_id") or "camera")
    return CameraCalibration(
        int(_field(msg, "width")), int(_field(msg, "height")), K.reshape(3, 3), D.ravel(), distortion, frame_id
    )


def head_from_joint_state(msg: Msg, pan_joint: str, tilt_joint: str) -> HeadAngles | None:
    """Pan/tilt from a JointState, or None when it does not name both joints."""
    names = [str(n) for n in (_field(msg, "name") or [])]
    positions = list(_field(msg, "position") or [])
    lookup = dict(zip(names, positions, strict=False))
    pan = lookup.get(pan_joint)
    tilt = lookup.get(tilt_joint)
    if pan is None or tilt is None:
        pans = [n for n in names if "pan" in n.lower()]
        tilts = [n for n in names if "tilt" in n.lower()]
        if len(pans) != 1 or len(tilts) != 1:
            return None
        pan, tilt = lookup[pans[0]], lookup[tilts[0]]
    return HeadAngles(float(pan), float(tilt))


def _pose2d(position: Msg, orientation: Msg) -> Pose2D:
    return Pose2D.from_quaternion(
        float(_field(position, "x")),
        float(_field(position, "y")),
        qz=float(_field(orientation, "z")),
        qw=float(_field(orientation, "w")),
        qx=float(_field(orientation, "x")),
        qy=float(_field(orientation, "y")),
    )


def pose_from_odometry(msg: Msg) -> Pose2D:
    pose = _field(_field(msg, "pose"), "pose")
    return _pose2d(_field(pose, "position"), _field(pose, "orientation"))


def pose_from_pose_stamped(msg: Msg) -> Pose2D:
    pose = _field(msg, "pose")
    return _pose2d(_field(pose, "position"), _field(pose, "orientation"))


def base_poses_from_tf(msg: Msg, base_frames: frozenset[str]) -> list[tuple[int, Pose2D]]:
    """(stamp_ns, pose) of every odom -> base transform in a TFMessage."""
    found: list[tuple[int, Pose2D]] = []
    for tr in _field(msg, "transforms") or []:
        child = str(_field(tr, "child_frame_id")).lstrip("/")
        if child in base_frames:
            t = _field(tr, "transform")
            found.append((stamp_ns_of(tr, 0), _pose2d(_field(t, "translation"), _field(t, "rotation"))))
    return found


def string_from_msg(msg: Msg) -> str:
    return str(_field(msg, "data"))
