"""Result and ground-truth messages: floor masks (Image), polar plots (LaserScan), frontiers (SceneUpdate)."""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.mcap.messages import Msg, _bytes, _field, _header, _ros_time
from imgnav.session import PolarRange


def mask_image_msg(stamp_ns: int, mask: NDArray[np.bool_], frame_id: str) -> dict[str, Any]:
    """A boolean mask as a mono8 sensor_msgs/Image (255 = True)."""
    h, w = mask.shape
    data = (np.asarray(mask, dtype=bool).astype(np.uint8) * 255).tobytes()
    return {"header": _header(stamp_ns, frame_id), "height": h, "width": w, "encoding": "mono8",
            "is_bigendian": 0, "step": w, "data": data}  # fmt: skip


def laser_scan_msg(stamp_ns: int, polar: PolarRange, frame_id: str) -> dict[str, Any]:
    """A polar range plot as a sensor_msgs/LaserScan (angles CCW in ``frame_id``)."""
    return {
        "header": _header(stamp_ns, frame_id),
        "angle_min": polar.angle_min_rad,
        "angle_max": polar.angle_max_rad,
        "angle_increment": polar.angle_increment_rad,
        "time_increment": 0.0,
        "scan_time": 0.0,
        "range_min": 0.0,
        "range_max": polar.range_max_m,
        "ranges": [float(r) for r in polar.ranges_m],
        "intensities": [],
    }


def polar_from_laser_scan(msg: Msg) -> PolarRange:
    ranges = np.asarray(list(_field(msg, "ranges") or []), dtype=np.float32)
    return PolarRange(float(_field(msg, "angle_min")), float(_field(msg, "angle_increment")), ranges,
                      float(_field(msg, "range_max")))  # fmt: skip


def mask_from_msg(msg: Msg) -> NDArray[np.bool_]:
    """A mono8 Image back to an (H, W) bool mask."""
    h, w, step = int(_field(msg, "height")), int(_field(msg, "width")), int(_field(msg, "step") or 0)
    buf = np.frombuffer(_bytes(_field(msg, "data")), dtype=np.uint8)
    step = step or w
    mask: NDArray[np.bool_] = buf[: step * h].reshape(h, step)[:, :w] > 127
    return mask


def frontier_scene_msg(stamp_ns: int, frontiers: list[tuple[float, float]], frame_id: str) -> dict[str, Any]:
    """Frontiers as a foxglove SceneUpdate: an arrow and a label per (bearing_rad, distance_m)."""
    stamp = _ros_time(stamp_ns)
    arrows, texts = [], []
    for i, (bearing, distance) in enumerate(frontiers):
        length = float(min(distance, 3.0)) if np.isfinite(distance) else 3.0
        q = {"x": 0.0, "y": 0.0, "z": float(np.sin(bearing / 2.0)), "w": float(np.cos(bearing / 2.0))}
        pose = {"position": {"x": 0.0, "y": 0.0, "z": 0.05}, "orientation": q}
        colour = {"r": 0.1, "g": 0.3, "b": 1.0, "a": 1.0}
        arrows.append({"pose": pose, "shaft_length": length * 0.85, "shaft_diameter": 0.03,
                       "head_length": length * 0.15, "head_diameter": 0.08, "color": colour})  # fmt: skip
        tip = {"x": length * float(np.cos(bearing)), "y": length * float(np.sin(bearing)), "z": 0.2}
        texts.append({"pose": {"position": tip, "orientation": {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}},
                      "billboard": True, "font_size": 14.0, "scale_invariant": True, "color": colour,
                      "text": f"frontier {i}"})  # fmt: skip
    entity = {
        "timestamp": stamp, "frame_id": frame_id, "id": "frontiers", "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": True, "metadata": [], "arrows": arrows, "cubes": [], "spheres": [], "cylinders": [],
        "lines": [], "triangles": [], "texts": texts, "models": [],
    }  # fmt: skip
    return {"deletions": [{"timestamp": stamp, "type": 1, "id": ""}], "entities": [entity]}
