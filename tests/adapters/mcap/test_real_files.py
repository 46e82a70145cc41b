"""Real files written by other tools: the MCAP conformance suite and ROS 2 bags (skipped when absent)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest
from synthetic import SHARED_DATA, shared

from imgnav.adapters.mcap import open_session

CONFORMANCE = SHARED_DATA / "mcap-conformance"
ROS2_BAGS = SHARED_DATA / "ros2-bags"


def _expected_messages(path: Path) -> int:
    records = json.loads(path.with_suffix(".json").read_text())["records"]
    return sum(r["type"] == "Message" for r in records)


def test_every_conformance_file_opens() -> None:
    folder = shared("mcap-conformance")
    files = sorted(folder.rglob("*.mcap"))
    assert len(files) == 416
    wrong = []
    for path in files:
        session = open_session(path)
        info = session.info()
        frames = list(session.frames())
        if info.damage is not None or info.message_count != _expected_messages(path) or frames:
            wrong.append((path.name, info.message_count, _expected_messages(path), info.damage))
    assert wrong == []


@pytest.mark.parametrize(
    "path",
    sorted(ROS2_BAGS.rglob("*.mcap")) if ROS2_BAGS.exists() else [pytest.param(None, marks=pytest.mark.skip)],
    ids=lambda p: p.name if isinstance(p, Path) else "absent",
)
def test_session_info_on_ros2_bags(path: Path) -> None:
    proc = subprocess.run(
        [sys.executable, "-m", "imgnav_cli.main", "session", "info", str(path), "--json"],
        capture_output=True,
        text=True,
        check=False,
    )
    assert proc.returncode == 0, proc.stderr
    info = json.loads(proc.stdout)
    assert info["profile"] == "ros2"
    assert info["message_count"] == sum(t["count"] for t in info["topics"])


def test_nav2_turtlebot_odometry() -> None:
    path = shared("ros2-bags", "evo", "nav2_turtlebot.mcap")
    info = open_session(path).info()
    counts = {t.topic: t.count for t in info.topics}
    assert counts["/odom"] == 2639
    assert info.has_odometry and not info.has_calibration
    assert info.duration_s == pytest.approx(97.36, abs=0.05)
