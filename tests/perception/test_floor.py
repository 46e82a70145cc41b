"""Floor segmentation ([S08] Sect. II-A): Eq. 1, the entropy threshold, shapes, adaptation, blocked ahead."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest
from numpy.typing import NDArray

from imgnav.adapters.mcap import open_session
from imgnav.errors import ShapeError
from imgnav.params import FloorParams
from imgnav.perception.floor import FloorMethod, FloorModel, segment_floor
from imgnav.perception.floor_refine import edge_bounded_growth, edge_log_odds, grabcut_refine
from imgnav.perception.floor_seed import seed_mask
from imgnav.perception.histogram import entropy_threshold, membership_scores

LAB_TEACH = Path(__file__).resolve().parents[2] / "sample_runs" / "lab-teach.mcap"


def _floor_views(count: int) -> list[tuple[NDArray[np.uint8], NDArray[np.bool_]]]:
    views = []
    for frame in open_session(LAB_TEACH).frames():
        if abs(frame.head.tilt_rad - math.radians(30.0)) < 1e-3:
            views.append((frame.image, frame.truth.floor_mask))
            if len(views) == count:
                break
    return views


def _iou(a: NDArray[np.bool_], b: NDArray[np.bool_]) -> float:
    return float((a & b).sum() / (a | b).sum())


def _room(rng: np.random.Generator, floor_bgr: tuple[int, int, int] = (70, 110, 160)) -> NDArray[np.uint8]:
    """A 120x160 view: a noisy floor below row 40, a pale blue wall above."""
    image = np.empty((120, 160, 3), dtype=np.float64)
    image[:40] = (200, 180, 150)
    image[40:] = floor_bgr
    image += rng.normal(0.0, 4.0, image.shape)
    out: NDArray[np.uint8] = np.clip(image, 0, 255).astype(np.uint8)
    return out


def test_s08_eq1_membership_score_hand_computed() -> None:
    # histogram over 4 bins; a 2x2 superpixel whose pixels fall in bins 0, 1, 2, 3
    histogram = np.array([0.3, 0.1, 0.4, 0.2])
    bins = np.array([[0, 1], [2, 3]])
    labels = np.zeros((2, 2), dtype=np.int32)
    # H(p) = 0.3, 0.1, 0.4, 0.2 against T = 0.15: U = 1, 0, 1, 1 -> X = 3/4
    scores = membership_scores(histogram[bins], labels, 1, T=0.15)
    assert scores[0] == pytest.approx(0.75)


def test_entropy_threshold_hand_made_histogram() -> None:
    # uniform over 4 of 8 bins: E = ln 4, exp(-E) = 1/4, T = scale / 4
    histogram = np.array([0.25, 0.25, 0.25, 0.25, 0.0, 0.0, 0.0, 0.0])
    assert entropy_threshold(histogram, scale=0.5) == pytest.approx(0.125)
    # one bin holds everything: E = 0, T = scale
    assert entropy_threshold(np.array([1.0, 0.0]), scale=0.5) == pytest.approx(0.5)


@pytest.mark.parametrize("method", list(FloorMethod))
def test_mask_has_the_input_shape(method: FloorMethod) -> None:
    image = _room(np.random.default_rng(0))[:, :77]
    result = segment_floor(np.ascontiguousarray(image), method=method)
    assert result.mask.shape == (120, 77)
    assert result.mask.dtype == np.bool_
    assert 0.0 <= result.confidence <= 1.0


@pytest.mark.parametrize(
    "bad",
    [np.zeros((20, 30), np.uint8), np.zeros((20, 30, 3), np.float32)],
    ids=["one-channel", "float"],
)
def test_bad_images_raise_shape_error(bad: NDArray[np.uint8]) -> None:
    with pytest.raises(ShapeError, match="image_bgr"):
        segment_floor(bad)


@pytest.mark.parametrize("method", list(FloorMethod))
@pytest.mark.parametrize("size", [(0, 0), (1, 1), (4, 4), (31, 200), (200, 31)])
def test_too_small_images_raise_shape_error_not_a_crash(method: FloorMethod, size: tuple[int, int]) -> None:
    # cv2.ximgproc's SLIC segfaults on a 4x4 image: the guard must come before any OpenCV call
    with pytest.raises(ShapeError, match=f"the image is {size[1]}x{size[0]} px; floor segmentation needs at least 32"):
        segment_floor(np.zeros((*size, 3), np.uint8), method=method)


@pytest.mark.parametrize("method", list(FloorMethod))
def test_the_smallest_allowed_image_is_segmented(method: FloorMethod) -> None:
    assert segment_floor(np.full((32, 32, 3), 120, np.uint8), method=method).mask.shape == (32, 32)


def test_seed_is_a_bottom_trapezoid() -> None:
    seed = seed_mask((100, 200), FloorParams())
    assert seed[99, 100] and not seed[0, 100]
    assert seed[99].sum() > seed[80].sum() > 0  # wider at the bottom
    assert not seed[:79].any()


@pytest.mark.parametrize("method", list(FloorMethod))
def test_model_adapts_over_a_session(method: FloorMethod) -> None:
    (first, _), (second, _) = _floor_views(2)
    one = segment_floor(first, None, method=method)
    two = segment_floor(second, one.model, method=method)
    fresh = segment_floor(second, None, method=method)
    assert one.model.frames == 1
    assert two.model.frames == 2
    assert not np.array_equal(two.model.floor_hist, one.model.floor_hist)
    assert not np.array_equal(two.model.floor_hist, fresh.model.floor_hist)  # the carried model was used


COLOUR_METHODS = [FloorMethod.CLASSICAL, FloorMethod.S08]


@pytest.mark.parametrize("method", COLOUR_METHODS)
def test_blocked_ahead_keeps_the_carried_model(method: FloorMethod) -> None:
    rng = np.random.default_rng(1)
    carried: FloorModel = segment_floor(_room(rng), None, method=method).model
    blocked_view = _room(rng)
    blocked_view[70:, 30:130] = (30, 30, 220)  # a red box right in front, floor around it
    result = segment_floor(blocked_view, carried, method=method)
    assert result.blocked
    assert result.confidence < 0.35
    assert result.model == carried
    assert not segment_floor(_room(rng), carried, method=method).blocked


def test_default_matches_the_simulator_truth() -> None:
    model = None
    scores = []
    for image, truth in _floor_views(6):
        result = segment_floor(image, model)
        model = result.model
        scores.append(_iou(result.mask, truth))
    assert float(np.mean(scores[1:])) >= 0.85  # later frames; the first view is tuned for real photos


def test_edge_cue_penalises_above_the_first_horizontal_edge() -> None:
    image = _room(np.random.default_rng(2))  # floor below row 40, wall above
    penalty = edge_log_odds(image, FloorParams(edge_penalty=2.0))
    assert penalty.shape == (120, 160)
    assert (penalty[:35, 20:140] == -2.0).all()  # above the wall-floor line
    assert (penalty[45:, 20:140] == 0.0).all()  # the floor below it


def test_edge_cue_ignores_short_edge_fragments() -> None:
    image = _room(np.random.default_rng(2))  # floor below row 40, wall above
    image[80:83, 60:62] = 255  # a glint on the floor: its edge fragment spans a few columns only
    params = FloorParams(edge_penalty=2.0)
    assert (edge_log_odds(image, replace(params, edge_min_width_px=1))[70:78, 60:62] == -2.0).all()
    penalty = edge_log_odds(image, replace(params, edge_min_width_px=8))
    assert (penalty[45:, 20:140] == 0.0).all()  # the glint ignored: the wall-floor line still bounds the floor
    assert (penalty[:35, 20:140] == -2.0).all()


def test_grabcut_refine_moves_a_rough_mask_onto_the_boundary() -> None:
    image = _room(np.random.default_rng(3))
    params = FloorParams(grabcut_iterations=2)
    rough = np.zeros((120, 160), dtype=bool)
    rough[55:] = True  # the first pass missed the top of the floor
    rough[30:40, 60:100] = True  # and took a bit of wall
    refined = grabcut_refine(image, rough, seed_mask((120, 160), params), params)
    truth = np.zeros((120, 160), dtype=bool)
    truth[40:] = True
    assert _iou(refined, truth) > _iou(rough, truth)
    assert _iou(refined, truth) > 0.95


def test_default_with_grabcut_matches_the_simulator_truth() -> None:
    params = FloorParams(grabcut_iterations=1)
    model = None
    scores = []
    for image, truth in _floor_views(6):
        result = segment_floor(image, model, params)
        model = result.model
        scores.append(_iou(result.mask, truth))
    assert float(np.median(scores[3:])) >= 0.85  # once the carried model has settled (2 frames)


def test_edge_bounded_growth_stops_at_a_strong_edge() -> None:
    image = np.full((40, 40, 3), 100, dtype=np.uint8)
    image[:, 20:] = 220  # a vertical step edge between the two halves
    labels = np.where(np.arange(40)[None, :] < 20, 0, 1).astype(np.int32).repeat(40, axis=0)
    floor = np.array([True, True])
    seeded = np.array([True, False])
    reached = edge_bounded_growth(image, labels, floor, seeded, FloorParams(grow_edge_max=0.5))
    assert reached.tolist() == [True, False]
    flat = np.full((40, 40, 3), 100, dtype=np.uint8)
    assert edge_bounded_growth(flat, labels, floor, seeded, FloorParams(grow_edge_max=0.5)).tolist() == [True, True]


def test_first_view_params_replace_their_plain_counterparts() -> None:
    params = FloorParams(prior_strength=1.0, first_view_prior_strength=3.0, grabcut_iterations=0)
    first = params.first_view()
    assert first.prior_strength == 3.0
    assert first.grabcut_iterations == params.first_view_grabcut_iterations
    assert first.edge_penalty == params.first_view_edge_penalty
    assert params.prior_strength == 1.0  # frozen: the original is unchanged


def test_first_view_on_a_simulator_frame_uses_the_first_view_params() -> None:
    (image, truth), (second, second_truth) = _floor_views(2)
    first = segment_floor(image, None)
    assert _iou(first.mask, truth) >= 0.35  # the floor-dev-tuned first view, weaker on the sim's grid floor
    sim_first_view = FloorParams(
        first_view_prior_strength=1.0,
        first_view_background_height=0.2,
        first_view_background_weight=0.5,
        first_view_background_above_edge=False,
        first_view_edge_penalty=2.0,
        first_view_grabcut_iterations=0,
    )
    assert _iou(segment_floor(image, None, sim_first_view).mask, truth) >= 0.6
    changed = FloorParams(first_view_prior_strength=0.0, first_view_edge_penalty=0.0, first_view_grow_edge_max=0.0)
    assert not np.array_equal(segment_floor(image, None, changed).mask, first.mask)
    # a later frame of the session ignores the first-view values
    later = segment_floor(second, first.model)
    assert np.array_equal(segment_floor(second, first.model, changed).mask, later.mask)
    assert _iou(later.mask, second_truth) >= 0.8


@pytest.mark.parametrize("method", COLOUR_METHODS)
def test_a_new_floor_is_learned_only_after_new_floor_frames_running(method: FloorMethod) -> None:
    rng = np.random.default_rng(4)
    params = FloorParams(new_floor_frames=2)
    carried = segment_floor(_room(rng), None, params, method).model
    other = _room(rng, floor_bgr=(200, 60, 40))  # a floor of another colour, wall as before
    other[:] = other[::-1]  # nothing of the old floor's colour anywhere near the bottom
    first = segment_floor(other, carried, params, method)
    assert first.blocked and first.model == carried and first.model.unseen_streak == 1
    second = segment_floor(other, first.model, params, method)
    assert not second.blocked and second.model != carried and second.model.unseen_streak == 0
