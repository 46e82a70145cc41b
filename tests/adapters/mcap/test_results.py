"""Result messages (LaserScan polar plots, Foxglove SceneUpdate drawings) open in other tools."""

from __future__ import annotations

import math
from pathlib import Path

import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from imgnav.adapters.mcap import SessionWriter
from imgnav.adapters.mcap.writer import bundled_types
from imgnav.errors import SessionError

STAMP = {"sec": 12, "nanosec": 5}
POSE = {"position": {"x": 1.0, "y": 2.0, "z": 0.0}, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}}
RED = {"r": 1.0, "g": 0.0, "b": 0.0, "a": 1.0}


def _scan() -> dict[str, object]:
    return {
        "header": {"stamp": STAMP, "frame_id": "base_link"},
        "angle_min": -math.pi / 4, "angle_max": math.pi / 4, "angle_increment": math.pi / 8,
        "time_increment": 0.0, "scan_time": 0.0, "range_min": 0.1, "range_max": 8.0,
        "ranges": [1.0, 2.0, math.inf, 3.0, 4.0], "intensities": [],
    }  # fmt: skip


def _scene() -> dict[str, object]:
    line = {
        "type": 0, "pose": POSE, "thickness": 0.05, "scale_invariant": False,
        "points": [{"x": 0.0, "y": 0.0, "z": 0.0}, {"x": 1.0, "y": 1.0, "z": 0.0}],
        "color": RED, "colors": [], "indices": [],
    }  # fmt: skip
    text = {"pose": POSE, "billboard": True, "font_size": 12.0, "scale_invariant": True, "color": RED, "text": "n0"}
    entity = {
        "timestamp": STAMP, "frame_id": "odom", "id": "graph", "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False, "metadata": [{"key": "nodes", "value": "2"}], "arrows": [], "cubes": [],
        "spheres": [], "cylinders": [], "lines": [line], "triangles": [], "texts": [text], "models": [],
    }  # fmt: skip
    return {"deletions": [], "entities": [entity]}


def test_results_are_read_by_rosbags(tmp_path: Path) -> None:
    path = tmp_path / "results.mcap"
    with SessionWriter(path) as writer:
        writer.write_message("/imgnav/horizon", "sensor_msgs/msg/LaserScan", _scan(), 12_000_000_005)
        writer.write_message("/imgnav/graph", "foxglove_msgs/msg/SceneUpdate", _scene(), 12_000_000_005)
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        decoded = {c.topic: reader.deserialize(raw, c.msgtype) for c, _t, raw in reader.messages()}
    scan = decoded["/imgnav/horizon"]
    assert list(scan.ranges[:2]) == [1.0, 2.0] and math.isinf(scan.ranges[2])
    assert scan.angle_increment == pytest.approx(math.pi / 8)
    entity = decoded["/imgnav/graph"].entities[0]
    assert entity.id == "graph" and entity.texts[0].text == "n0"
    assert [p.x for p in entity.lines[0].points] == [0.0, 1.0]
    assert entity.metadata[0].value == "2"


def test_unknown_result_type_lists_the_bundled_ones(tmp_path: Path) -> None:
    assert "sensor_msgs/msg/LaserScan" in bundled_types()
    with SessionWriter(tmp_path / "x.mcap") as writer, pytest.raises(SessionError, match="LaserScan"):
        writer.write_message("/x", "visualization_msgs/msg/MarkerArray", {}, 0)
