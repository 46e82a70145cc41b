"""Recordings are reproducible bit for bit from their seed."""

from __future__ import annotations

import hashlib
from pathlib import Path

import pytest

from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.robot import RobotModel
from imgnav.sim.record import RecordParams
from imgnav.sim.robot import RobotParams

SAMPLE_RUNS = Path(__file__).resolve().parents[2] / "sample_runs"


@pytest.mark.slow  # 8 s: the generator changes only with `make sample-runs`; run `pytest -m slow` after editing it
def test_same_seed_same_bytes(tmp_path: Path) -> None:
    params = RecordParams(robot=RobotParams(body=RobotModel(panorama_pans=4)))
    request = RecordRequest("aibo-arena", stops=3, seed=11, params=params)
    a = record_to_file(request, tmp_path / "a.mcap").output.read_bytes()
    b = record_to_file(request, tmp_path / "b.mcap").output.read_bytes()
    c = record_to_file(RecordRequest("aibo-arena", stops=3, seed=12, params=params), tmp_path / "c.mcap")
    assert a == b
    assert c.output.read_bytes() != a


@pytest.mark.slow
def test_committed_sample_run_regenerates_bit_for_bit(tmp_path: Path) -> None:
    import sys

    sys.path.insert(0, str(SAMPLE_RUNS))
    from make_sample_runs import RUNS

    fresh = record_to_file(RUNS["aibo-arena"], tmp_path / "aibo-arena.mcap").output
    digest = hashlib.sha256(fresh.read_bytes()).hexdigest()
    assert digest == hashlib.sha256((SAMPLE_RUNS / "aibo-arena.mcap").read_bytes()).hexdigest()
