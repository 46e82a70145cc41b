"""Perception on the simulator's sample runs meets the issue's targets (regression guard).

Targets: mean floor IoU >= 0.90 over the runs' floor views; median relative range error <= 10%
within 3 m; frontier recall >= 0.9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imgnav.api.evaluate import eval_horizons_session, eval_segment_sessions
from imgnav.api.perception import HorizonOptions, SegmentOptions

RUNS = sorted((Path(__file__).resolve().parents[2] / "sample_runs").glob("*.mcap"))


def test_mean_floor_iou_over_the_sample_runs() -> None:
    options = SegmentOptions(floor_views_only=True)
    result = eval_segment_sessions(RUNS, options)
    assert len(RUNS) == 4 and len(result.summary.per_clip_iou) == 4
    assert result.summary.mean_iou >= 0.90
    assert float(np.mean([s.iou for s in result.scores])) == pytest.approx(result.summary.mean_iou)
    assert all(iou >= 0.75 for iou in result.summary.per_clip_iou.values())


@pytest.mark.parametrize("run", RUNS, ids=[r.stem for r in RUNS])
def test_ranges_and_frontiers(run: Path) -> None:
    result = eval_horizons_session(run, HorizonOptions())
    assert result.median_rel_error_near <= 0.10
    assert result.frontier_recall >= 0.90
    assert result.frontier_precision >= 0.80
