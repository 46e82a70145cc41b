"""Real photos (../shared/data/floor-dev): per-clip scores, and the default beats the paper's method."""

from __future__ import annotations

from synthetic import shared

from imgnav.api.evaluate import eval_segment_images
from imgnav.api.perception import SegmentOptions
from imgnav.perception.floor import FloorMethod


def test_floor_dev_per_clip_and_default_beats_s08() -> None:
    root = shared("floor-dev")
    results = {m: eval_segment_images(root / "images", root / "masks", SegmentOptions(m)) for m in FloorMethod}
    default, s08 = results[FloorMethod.DEFAULT].summary, results[FloorMethod.S08].summary
    assert default.frames == s08.frames == 109
    assert len(default.per_clip_iou) == 7  # 52 Hypersim renders and 6 stock clips
    assert default.per_clip_frames["hs_hand_hypersim"] == 52
    assert default.mean_iou > s08.mean_iou + 0.05
