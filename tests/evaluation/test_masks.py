"""Floor-mask scores."""

from __future__ import annotations

import numpy as np
import pytest

from imgnav.errors import ShapeError
from imgnav.evaluation.masks import clip_of, score_mask, summarise_masks


def test_score_hand_computed() -> None:
    truth = np.zeros((4, 4), dtype=bool)
    truth[2:, :] = True  # 8 floor pixels
    pred = np.zeros((4, 4), dtype=bool)
    pred[1:, :2] = True  # 6 pixels, 4 of them floor
    s = score_mask(pred, truth, "f")
    assert s.iou == pytest.approx(4 / 10)
    assert s.precision == pytest.approx(4 / 6)
    assert s.recall == pytest.approx(4 / 8)


def test_empty_masks_agree() -> None:
    empty = np.zeros((3, 3), dtype=bool)
    s = score_mask(empty, empty, "f")
    assert (s.iou, s.precision, s.recall) == (1.0, 1.0, 1.0)
    assert score_mask(~empty, empty, "f").iou == 0.0


def test_shape_mismatch_names_the_frame() -> None:
    with pytest.raises(ShapeError, match="frame f7"):
        score_mask(np.zeros((2, 2), bool), np.zeros((3, 2), bool), "f7")


@pytest.mark.parametrize(
    ("frame_id", "clip"),
    [("robot_hand_Library_01_f_0003", "robot_hand_Library_01_f"), ("hs_hand_hypersim_0012", "hs_hand_hypersim"),
     ("lobby-7", "lobby"), ("single", "single")],
)  # fmt: skip
def test_clip_is_the_prefix_before_a_trailing_index(frame_id: str, clip: str) -> None:
    assert clip_of(frame_id) == clip


def test_summary_means_overall_and_per_clip() -> None:
    t = np.ones((2, 2), bool)
    half = np.array([[True, False], [True, False]])
    scores = [score_mask(t, t, "a_1"), score_mask(half, t, "a_2"), score_mask(t, t, "b_1")]
    s = summarise_masks(scores)
    assert s.frames == 3
    assert s.mean_iou == pytest.approx((1 + 0.5 + 1) / 3)
    assert s.per_clip_iou == {"a": pytest.approx(0.75), "b": 1.0}
    assert s.per_clip_frames == {"a": 2, "b": 1}
