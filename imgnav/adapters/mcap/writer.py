"""Write sessions as ROS 2-profile MCAP (CDR, zstd chunks) that Foxglove and ROS 2 tools open."""

from __future__ import annotations

import dataclasses
import os
from enum import StrEnum
from importlib import resources
from pathlib import Path
from types import TracebackType
from typing import Any

import cv2
import mcap.exceptions
import numpy as np
from mcap.records import Schema
from mcap.writer import CompressionType
from mcap_ros2.writer import Writer as Ros2Writer
from numpy.typing import NDArray

from imgnav import __version__
from imgnav.adapters.mcap import messages, result_messages, topics
from imgnav.errors import SessionError
from imgnav.session import CameraCalibration, Frame, PolarRange, Pose2D

_MSGDEFS = resources.files("imgnav.adapters.mcap") / "msgdefs"


class ImageFormat(StrEnum):
    """How frames are stored: PNG is lossless, JPEG is small."""

    PNG = "png"
    JPEG = "jpeg"


def bundled_types() -> list[str]:
    """Message types the writer carries definitions for (``pkg/msg/Name``)."""
    names = (entry.name for entry in _MSGDEFS.iterdir() if entry.name.endswith(".msg"))
    return sorted(n.removesuffix(".msg").replace("__", "/msg/") for n in names)


def _msgdef(datatype: str) -> str:
    entry = _MSGDEFS / (datatype.replace("/msg/", "__") + ".msg")
    if "/msg/" not in datatype or not entry.is_file():
        msg = f"no bundled definition for message type '{datatype}'; available: {', '.join(bundled_types())}"
        raise SessionError(msg)
    return entry.read_text()


class SessionWriter:
    """Stream frames into an MCAP file; the file appears under its name only once complete.

    Frames go to ``NAME.partial`` first; ``close()`` finishes the summary, fsyncs and renames, so
    an existing file is never replaced by a half-written one. A writer killed mid-way leaves a
    ``.partial`` file that ``imgnav session recover`` salvages.

    Example::

        with SessionWriter(path) as out:
            for frame in frames:
                out.write_frame(frame)
    """

    def __init__(
        self,
        path: Path,
        image_format: ImageFormat = ImageFormat.PNG,
        jpeg_quality: int = 95,
        chunk_size_bytes: int = 1024 * 1024,
        metadata: dict[str, str] | None = None,
    ) -> None:
        self.path = Path(path)
        self.partial_path = self.path.with_name(self.path.name + ".partial")
        self._image_format = image_format
        self._jpeg_quality = jpeg_quality
        try:
            self._file = open(self.partial_path, "wb")  # noqa: SIM115 - closed in close()
        except OSError as err:
            msg = f"cannot write {self.partial_path}: {err.strerror}; check the output folder"
            raise SessionError(msg) from err
        self._writer = Ros2Writer(self._file, chunk_size=chunk_size_bytes, compression=CompressionType.ZSTD)
        self._schemas: dict[str, Schema] = {}
        self._sequence: dict[str, int] = {}
        self._last_calibration: CameraCalibration | None = None
        self._closed = False
        self.frames_written = 0
        self._writer.add_metadata("imgnav", {"tool_version": __version__, **(metadata or {})})

    def write_message(self, topic: str, datatype: str, message: dict[str, Any], stamp_ns: int) -> None:
        """Append one message of a bundled ROS 2 type (see ``bundled_types()``), given as a dict.

        Results with no standard message use ``foxglove_msgs/msg/SceneUpdate`` (graphs,
        frontiers); polar range plots are ``sensor_msgs/msg/LaserScan`` on ``/imgnav/...``.
        """
        if self._closed:
            msg = f"{self.path}: writer already closed"
            raise SessionError(msg)
        schema = self._schemas.get(datatype)
        if schema is None:
            schema = self._writer.register_msgdef(datatype, _msgdef(datatype))
            self._schemas[datatype] = schema
        seq = self._sequence.get(topic, 0)
        self._sequence[topic] = seq + 1
        try:
            self._writer.write_message(topic, schema, message, log_time=stamp_ns, publish_time=stamp_ns, sequence=seq)
        except (mcap.exceptions.McapError, TypeError, ValueError) as err:
            msg = f"cannot encode a {datatype} message for {topic}: {err}"
            raise SessionError(msg) from err

    def _encode(self, frame: Frame) -> tuple[str, bytes]:
        if self._image_format == ImageFormat.JPEG:
            ok, buf = cv2.imencode(".jpg", frame.image, [cv2.IMWRITE_JPEG_QUALITY, self._jpeg_quality])
        else:
            ok, buf = cv2.imencode(".png", frame.image)
        if not ok:
            msg = f"cannot encode frame {frame.frame_id} as {self._image_format}"
            raise SessionError(msg)
        return str(self._image_format), buf.tobytes()

    def write_frame_as_read(self, frame: Frame) -> Frame:
        """Append ``frame`` and return it as a reader of the file will decode it (its image through the
        lossy JPEG, where that is the format): a robot that acts on what it records can be replayed exactly."""
        encoded = self._encode(frame)
        decoded = cv2.imdecode(np.frombuffer(encoded[1], dtype=np.uint8), cv2.IMREAD_COLOR)
        if decoded is None:
            msg = f"cannot decode frame {frame.frame_id} after encoding it as {self._image_format}"
            raise SessionError(msg)
        odom = frame.odom
        if odom is not None:  # odometry is stored as a quaternion: the heading comes back through it
            _qx, _qy, qz, qw = odom.quaternion()
            odom = Pose2D.from_quaternion(odom.x_m, odom.y_m, qz, qw)
        stored = dataclasses.replace(frame, image=np.asarray(decoded, dtype=np.uint8), odom=odom)
        self.write_frame(stored, encoded)
        return stored

    def write_frame(self, frame: Frame, encoded: tuple[str, bytes] | None = None) -> None:
        """Append one frame with its calibration, head angles, odometry and ground truth.

        Args:
            frame: the frame; its image is encoded as ``image_format`` unless ``encoded`` is given.
            encoded: ``(format, bytes)`` of an already compressed image (kept byte for byte, as
                ``session import`` does with JPEG and PNG files).
        """
        if self._closed:
            msg = f"{self.path}: writer already closed"
            raise SessionError(msg)
        t = frame.stamp_ns
        calib = frame.calibration
        if calib is not None and (self._last_calibration is None or not calib.same_as(self._last_calibration)):
            self.write_message(
                topics.CAMERA_INFO_TOPIC, "sensor_msgs/msg/CameraInfo", messages.camera_info_msg(t, calib), t
            )
            self._last_calibration = calib
        if frame.head is not None:
            self.write_message(
                topics.HEAD_TOPIC, "sensor_msgs/msg/JointState", messages.joint_state_msg(t, frame.head), t
            )
        if frame.odom is not None:
            self.write_message(topics.ODOM_TOPIC, "nav_msgs/msg/Odometry", messages.odometry_msg(t, frame.odom), t)
            self.write_message(topics.TF_TOPIC, "tf2_msgs/msg/TFMessage", messages.tf_msg(t, frame.odom), t)
        if frame.truth is not None:
            self._write_truth(frame, t)
        self.write_message(topics.FRAME_ID_TOPIC, "std_msgs/msg/String", {"data": frame.frame_id}, t)
        fmt, data = encoded if encoded is not None else self._encode(frame)
        optical = calib.frame_id if calib is not None else "camera_optical"
        image_msg = messages.compressed_image_msg(t, fmt, data, optical)
        self.write_message(topics.IMAGE_TOPIC, "sensor_msgs/msg/CompressedImage", image_msg, t)
        self.frames_written += 1

    def _write_truth(self, frame: Frame, t: int) -> None:
        truth = frame.truth
        if truth is None:
            return
        if truth.pose is not None:
            msg_gt = messages.pose_stamped_msg(t, truth.pose)
            self.write_message(topics.TRUTH_POSE_TOPIC, "geometry_msgs/msg/PoseStamped", msg_gt, t)
        if truth.floor_mask is not None:
            optical = frame.calibration.frame_id if frame.calibration is not None else "camera_optical"
            msg_mask = result_messages.mask_image_msg(t, truth.floor_mask, optical)
            self.write_message(topics.TRUTH_MASK_TOPIC, "sensor_msgs/msg/Image", msg_mask, t)
        if truth.ranges is not None:
            msg_scan = result_messages.laser_scan_msg(t, truth.ranges, topics.BASE_FRAME)
            self.write_message(topics.TRUTH_RANGE_TOPIC, "sensor_msgs/msg/LaserScan", msg_scan, t)

    def write_floor_mask(self, stamp_ns: int, mask: NDArray[np.bool_], topic: str = "/imgnav/floor_mask") -> None:
        """A segmentation result as a mono8 image (255 = floor), stamped like its camera frame."""
        msg = result_messages.mask_image_msg(stamp_ns, mask, "camera_optical")
        self.write_message(topic, "sensor_msgs/msg/Image", msg, stamp_ns)

    def write_polar(self, stamp_ns: int, polar: PolarRange, topic: str = "/imgnav/polar") -> None:
        """A polar range plot as a LaserScan in base_link (unknown bearings become NaN)."""
        msg = result_messages.laser_scan_msg(stamp_ns, polar, topics.BASE_FRAME)
        self.write_message(topic, "sensor_msgs/msg/LaserScan", msg, stamp_ns)

    def write_frontiers(self, stamp_ns: int, frontiers: list[tuple[float, float]],
                        topic: str = "/imgnav/frontiers") -> None:  # fmt: skip
        """Frontiers (bearing_rad, distance_m) as a foxglove SceneUpdate in base_link."""
        msg = result_messages.frontier_scene_msg(stamp_ns, frontiers, topics.BASE_FRAME)
        self.write_message(topic, "foxglove_msgs/msg/SceneUpdate", msg, stamp_ns)

    def close(self) -> Path:
        """Finish the file, fsync it and move it to its final name; returns that name."""
        if self._closed:
            return self.path
        self._closed = True
        self._writer.finish()
        self._file.flush()
        os.fsync(self._file.fileno())
        self._file.close()
        self.partial_path.replace(self.path)
        return self.path

    def abort(self) -> None:
        """Stop after a failure: finish ``NAME.partial`` as a valid file of every frame written so
        far, and leave it beside ``NAME`` (which, if it existed, is untouched)."""
        if self._closed:
            return
        self._closed = True
        try:
            self._writer.finish()
            self._file.flush()
            os.fsync(self._file.fileno())
        finally:
            self._file.close()

    def __enter__(self) -> SessionWriter:
        return self

    def __exit__(
        self, exc_type: type[BaseException] | None, exc: BaseException | None, tb: TracebackType | None
    ) -> None:
        if exc_type is None:
            self.close()
        else:
            self.abort()
