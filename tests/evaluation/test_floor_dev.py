"""Real photos (../shared/data/floor-dev): per-clip scores; learned beats classical, classical beats the paper's.

floor-dev is for reporting only (never trained on, never used to pick a checkpoint or threshold):
these are regression checks on the ordering the README reports, not targets tuned on it.
"""

from __future__ import annotations

from synthetic import shared

from imgnav.api.evaluate import eval_segment_images
from imgnav.api.perception import SegmentOptions
from imgnav.perception.floor import FloorMethod


def test_floor_dev_per_clip_and_learned_beats_classical_beats_s08() -> None:
    root = shared("floor-dev")
    results = {m: eval_segment_images(root / "images", root / "masks", SegmentOptions(m)) for m in FloorMethod}
    learned = results[FloorMethod.LEARNED].summary
    classical, s08 = results[FloorMethod.CLASSICAL].summary, results[FloorMethod.S08].summary
    assert learned.frames == classical.frames == s08.frames == 109
    assert len(classical.per_clip_iou) == 7  # 52 Hypersim renders and 6 stock clips
    assert classical.per_clip_frames["hs_hand_hypersim"] == 52
    assert classical.mean_iou > s08.mean_iou + 0.05
    assert learned.mean_iou > classical.mean_iou + 0.05
