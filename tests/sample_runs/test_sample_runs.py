"""The committed sample runs: complete, readable by other tools, and textured enough for SIFT."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import cv2
import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from imgnav.adapters.mcap import open_session

SAMPLE_RUNS = Path(__file__).resolve().parents[2] / "sample_runs"
NAMES = ("lab-teach", "lab-query", "corridor-t", "aibo-arena")
TOPICS = {
    "/camera/image/compressed", "/camera/camera_info", "/head/joint_states", "/odom", "/tf", "/imgnav/frame_id",
    "/ground_truth/pose", "/ground_truth/floor_mask", "/ground_truth/range",
}  # fmt: skip


@pytest.mark.parametrize("name", NAMES)
def test_sample_run_is_committed_small_and_complete(name: str) -> None:
    path = SAMPLE_RUNS / f"{name}.mcap"
    assert path.exists(), f"run 'make sample-runs' to regenerate {path.name}"
    assert path.stat().st_size < 10 * 1024 * 1024
    proc = subprocess.run([sys.executable, "-m", "imgnav_cli.main", "session", "info", str(path), "--json"],
                          capture_output=True, text=True, check=False)  # fmt: skip
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    counts = {t["topic"]: t["count"] for t in info["topics"]}
    assert set(counts) >= TOPICS, f"missing {TOPICS - set(counts)}"
    images = counts["/camera/image/compressed"]
    assert images >= 100 and images % 11 == 0  # 3 floor views + an 8-pan panorama per stop
    assert counts["/ground_truth/floor_mask"] == images
    assert info["has_calibration"] and info["has_odometry"] and info["has_head_angles"] and info["has_ground_truth"]


@pytest.mark.parametrize("name", NAMES)
def test_sample_run_opens_in_rosbags(name: str) -> None:
    path = SAMPLE_RUNS / f"{name}.mcap"
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        topics = {c.topic for c in reader.connections}
        assert topics >= TOPICS
        connection = next(c for c in reader.connections if c.topic == "/ground_truth/range")
        _c, _t, raw = next(reader.messages(connections=[connection]))
        scan = reader.deserialize(raw, connection.msgtype)
    assert len(scan.ranges) == 320 and scan.range_max > 0


@pytest.mark.slow  # 22 s for the three runs: the committed sample runs change only with `make sample-runs`
@pytest.mark.parametrize("name", NAMES)
def test_sift_finds_100_keypoints_on_90_percent_of_zero_tilt_frames(name: str) -> None:
    sift = cv2.SIFT_create()
    counts = []
    for frame in open_session(SAMPLE_RUNS / f"{name}.mcap").frames():
        assert frame.head is not None
        if frame.head.tilt_rad == 0.0:
            assert frame.image.shape == (240, 320, 3)
            counts.append(len(sift.detect(cv2.cvtColor(frame.image, cv2.COLOR_BGR2GRAY))))
    share = float(np.mean(np.array(counts) >= 100))
    assert len(counts) >= 80
    assert share >= 0.90, f"{name}: only {share:.0%} of {len(counts)} zero-tilt frames have >= 100 keypoints"
