"""Write -> read round trips, and interop with rosbags and Foxglove-schema files."""

from __future__ import annotations

import base64
import json
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore
from synthetic import make_frames, write_session

from imgnav.adapters.mcap import ImageFormat, SessionWriter, open_session
from imgnav.adapters.mcap.reader import TopicSelection
from imgnav.errors import SessionError


def test_session_reads_back_identically(tmp_path: Path) -> None:
    frames = make_frames(15)
    path = write_session(tmp_path / "run.mcap", frames)
    session = open_session(path)
    back = list(session.frames())
    assert len(back) == len(frames) == len(session)
    for a, b in zip(frames, back, strict=True):
        assert b.frame_id == a.frame_id
        assert b.stamp_ns == a.stamp_ns
        np.testing.assert_array_equal(b.image, a.image)
        assert b.calibration is not None and a.calibration is not None
        assert b.calibration.same_as(a.calibration)
        assert b.head == a.head
        assert b.odom is not None and a.odom is not None
        assert (b.odom.x_m, b.odom.y_m) == (a.odom.x_m, a.odom.y_m)
        assert b.odom.yaw_rad == pytest.approx(a.odom.yaw_rad, abs=1e-12)
        assert b.truth is not None and b.truth.pose is not None and a.truth is not None and a.truth.pose is not None
        assert b.truth.pose.x_m == a.truth.pose.x_m


def test_jpeg_bytes_are_kept_verbatim(tmp_path: Path) -> None:
    frames = make_frames(3)
    path = tmp_path / "jpeg.mcap"
    import cv2

    encoded = [("jpeg", cv2.imencode(".jpg", f.image)[1].tobytes()) for f in frames]
    with SessionWriter(path, image_format=ImageFormat.JPEG) as writer:
        for frame, enc in zip(frames, encoded, strict=True):
            writer.write_frame(frame, encoded=enc)
    back = list(open_session(path).frames())
    for (_, data), frame in zip(encoded, back, strict=True):
        np.testing.assert_array_equal(frame.image, cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR))


def test_writer_replaces_output_only_when_complete(tmp_path: Path) -> None:
    path = write_session(tmp_path / "run.mcap", make_frames(2))
    before = path.read_bytes()
    with pytest.raises(RuntimeError), SessionWriter(path) as writer:
        writer.write_frame(make_frames(1, seed=5)[0])
        raise RuntimeError("crash mid-recording")
    assert path.read_bytes() == before, "the old file must survive a failed write"
    partial = path.with_name("run.mcap.partial")
    assert [f.frame_id for f in open_session(partial).frames()] == ["img_0000"]


def test_rosbags_any_reader_reads_our_file(tmp_path: Path) -> None:
    frames = make_frames(5)
    path = write_session(tmp_path / "run.mcap", frames)
    typestore = get_typestore(Stores.ROS2_HUMBLE)
    with AnyReader([path], default_typestore=typestore) as reader:
        counts = {c.topic: c.msgcount for c in reader.connections}
        assert counts["/camera/image/compressed"] == 5
        assert counts["/odom"] == 5
        odom = [reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages() if c.topic == "/odom"]
        infos = [reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages() if c.topic.endswith("info")]
    assert odom[3].pose.pose.position.x == pytest.approx(frames[3].odom.x_m)  # type: ignore[union-attr]
    assert infos[0].k[0] == 60.0 and infos[0].distortion_model == "plumb_bob"


def test_reads_rosbag2_mcap_written_by_rosbags(tmp_path: Path) -> None:
    from rosbags.rosbag2 import StoragePlugin, Writer
    from rosbags.typesys.stores.ros2_humble import (
        builtin_interfaces__msg__Time as Time,
    )
    from rosbags.typesys.stores.ros2_humble import (
        sensor_msgs__msg__Image as Image,
    )
    from rosbags.typesys.stores.ros2_humble import (
        std_msgs__msg__Header as Header,
    )

    typestore = get_typestore(Stores.ROS2_HUMBLE)
    rng = np.random.default_rng(1)
    images = [rng.integers(0, 256, (8, 10, 3), dtype=np.uint8) for _ in range(4)]
    bag = tmp_path / "bag"
    with Writer(bag, version=8, storage_plugin=StoragePlugin.MCAP) as writer:
        conn = writer.add_connection("/cam/image_raw", Image.__msgtype__, typestore=typestore)
        for i, img in enumerate(images):
            stamp = 1_000 + i
            msg = Image(
                header=Header(stamp=Time(sec=stamp, nanosec=0), frame_id="cam"),
                height=8,
                width=10,
                encoding="rgb8",
                is_bigendian=0,
                step=30,
                data=img.reshape(-1),
            )
            writer.write(conn, stamp * 1_000_000_000, typestore.serialize_cdr(msg, Image.__msgtype__))
    files = sorted(bag.glob("*.mcap"))
    session = open_session(files[0])
    back = list(session.frames())
    assert [f.stamp_ns for f in back] == [(1_000 + i) * 1_000_000_000 for i in range(4)]
    for img, frame in zip(images, back, strict=True):
        np.testing.assert_array_equal(frame.image, img[:, :, ::-1])  # rgb8 -> BGR
    assert session.info().profile == "ros2"


def _foxglove_protobuf(path: Path, pngs: list[bytes]) -> None:
    from foxglove_schemas_protobuf.CameraCalibration_pb2 import CameraCalibration
    from foxglove_schemas_protobuf.CompressedImage_pb2 import CompressedImage
    from google.protobuf.timestamp_pb2 import Timestamp
    from mcap_protobuf.writer import Writer

    with open(path, "wb") as f, Writer(f) as writer:
        for i, png in enumerate(pngs):
            t = 5_000_000_000 + i * 50_000_000
            ts = Timestamp(seconds=t // 10**9, nanos=t % 10**9)
            cal = CameraCalibration(
                timestamp=ts,
                frame_id="cam",
                width=10,
                height=8,
                distortion_model="plumb_bob",
                D=[0.1, 0, 0, 0, 0],
                K=[7, 0, 5, 0, 7, 4, 0, 0, 1],
            )
            writer.write_message("/cam/calibration", cal, log_time=t, publish_time=t)
            img = CompressedImage(timestamp=ts, frame_id="cam", format="png", data=png)
            writer.write_message("/cam/image", img, log_time=t, publish_time=t)


def _foxglove_json(path: Path, pngs: list[bytes]) -> None:
    from mcap.writer import Writer

    schema = {"type": "object", "properties": {"timestamp": {}, "frame_id": {}, "format": {}, "data": {}}}
    with open(path, "wb") as f:
        writer = Writer(f)
        writer.start(profile="", library="test")
        sid = writer.register_schema("foxglove.CompressedImage", "jsonschema", json.dumps(schema).encode())
        cid = writer.register_channel("/cam/image", "json", sid)
        for i, png in enumerate(pngs):
            t = 5_000_000_000 + i * 50_000_000
            body = {
                "timestamp": {"sec": t // 10**9, "nsec": t % 10**9},
                "frame_id": "cam",
                "format": "png",
                "data": base64.b64encode(png).decode(),
            }
            writer.add_message(cid, t, json.dumps(body).encode(), t)
        writer.finish()


@pytest.mark.parametrize("write", [_foxglove_protobuf, _foxglove_json], ids=["protobuf", "json"])
def test_reads_foxglove_schema_files(tmp_path: Path, write: object) -> None:
    import cv2

    rng = np.random.default_rng(2)
    images = [rng.integers(0, 256, (8, 10, 3), dtype=np.uint8) for _ in range(3)]
    pngs = [cv2.imencode(".png", img)[1].tobytes() for img in images]
    path = tmp_path / "fox.mcap"
    write(path, pngs)  # type: ignore[operator]
    session = open_session(path)
    back = list(session.frames())
    assert len(back) == 3
    for img, frame in zip(images, back, strict=True):
        np.testing.assert_array_equal(frame.image, img)
    assert back[1].stamp_ns == 5_050_000_000
    info = session.info()
    assert info.image_size == (10, 8) and info.image_encoding == "png"
    if write is _foxglove_protobuf:
        assert back[0].calibration is not None and back[0].calibration.fx == 7.0
        assert back[0].calibration.D[0] == pytest.approx(0.1)


def test_missing_topic_names_the_alternatives(tmp_path: Path) -> None:
    path = write_session(tmp_path / "run.mcap", make_frames(2))
    with pytest.raises(SessionError, match=r"topic '/cam/tilted' not in run.mcap; available: .*pass --image-topic"):
        open_session(path, TopicSelection(image="/cam/tilted"))


def test_not_an_mcap_file(tmp_path: Path) -> None:
    path = tmp_path / "notes.mcap"
    path.write_text("hello, this is not a log")
    with pytest.raises(SessionError, match="not an MCAP file"):
        open_session(path)
