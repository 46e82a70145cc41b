"""A log's topics from its summary section alone: how a stop-log lookup skips logs that have none."""

from __future__ import annotations

import shutil
from pathlib import Path

from imgnav.adapters.mcap.scan import summary_topics
from imgnav.adapters.recording_robot import STOP_TOPIC, read_journal

RUNS = Path(__file__).resolve().parents[3] / "sample_runs"


def test_a_sample_run_lists_its_topics_and_has_no_stop_log() -> None:
    topics = summary_topics(RUNS / "lab-teach.mcap")
    assert topics is not None and "/camera/image/compressed" in topics and STOP_TOPIC not in topics
    assert read_journal(RUNS / "lab-teach.mcap") == ([], [])


def test_a_truncated_log_has_no_summary_to_read(tmp_path: Path) -> None:
    cut = tmp_path / "cut.mcap"
    shutil.copy(RUNS / "lab-teach.mcap", cut)
    data = cut.read_bytes()
    cut.write_bytes(data[: len(data) // 2])
    assert summary_topics(cut) is None  # then only a scan can tell
    assert read_journal(cut) == ([], [])  # ...and the scan finds no stop log either
