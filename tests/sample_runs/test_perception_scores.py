"""Perception on the simulator's sample runs meets the issue's targets (regression guard).

Targets: mean floor IoU >= 0.90 over the runs' floor views (the learned floor, issue 21: >= 0.95);
median relative range error <= 10% within 3 m; frontier recall >= 0.9.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from imgnav.api.evaluate import eval_horizons_session, eval_segment_sessions
from imgnav.api.perception import HorizonOptions, SegmentOptions
from imgnav.params import FloorMethod

RUNS = sorted((Path(__file__).resolve().parents[2] / "sample_runs").glob("*.mcap"))


def test_mean_floor_iou_over_the_sample_runs() -> None:
    options = SegmentOptions(floor_views_only=True)
    result = eval_segment_sessions(RUNS, options)
    assert len(RUNS) == 4 and len(result.summary.per_clip_iou) == 4
    assert result.summary.mean_iou >= 0.95  # the learned floor (the default)
    assert float(np.mean([s.iou for s in result.scores])) == pytest.approx(result.summary.mean_iou)
    assert all(iou >= 0.75 for iou in result.summary.per_clip_iou.values())


# the learned floor leaves part of the arena's pink carpet out of a few views (README, "The learned
# floor"): its frontier recall there is 0.83; strict, so a fix shows up as a pass to record
_ARENA_LEARNED = pytest.mark.xfail(strict=True, reason="learned floor: arena frontier recall 0.83 < 0.90")
CASES = [pytest.param(r, m, id=f"{r.stem}-{m}", marks=[_ARENA_LEARNED] if (r.stem, m) == ("aibo-arena", "learned")
                      else []) for r in RUNS for m in (FloorMethod.LEARNED, FloorMethod.CLASSICAL)]  # fmt: skip


@pytest.mark.parametrize(("run", "method"), CASES)
def test_ranges_and_frontiers(run: Path, method: FloorMethod) -> None:
    result = eval_horizons_session(run, HorizonOptions(segment=SegmentOptions(method, floor_views_only=True)))
    assert result.median_rel_error_near <= 0.10
    assert result.frontier_recall >= 0.90
    assert result.frontier_precision >= 0.80
