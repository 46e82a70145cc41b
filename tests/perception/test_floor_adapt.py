"""Adaptation from driving: the floor the robot drove over labels its earlier views (floor_adapt.py)."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from imgnav.params import FloorMethod, FloorParams
from imgnav.perception.floor import segment_floor
from imgnav.perception.floor_adapt import (
    GRID_WH,
    KeptView,
    colour_log_odds,
    keep_view,
    learn_driven,
    learn_from_drive,
    swept_pixels,
)
from imgnav.perception.floor_model import DrivenColours, FloorModel
from imgnav.perception.histogram import hsv_bins_from_image
from imgnav.session import CameraCalibration, HeadAngles, Pose2D

CALIB = CameraCalibration.from_fov(320, 240, math.radians(60.0))
PARAMS = FloorParams(method=FloorMethod.LEARNED)


def _two_colours(left: tuple[int, int, int], right: tuple[int, int, int]) -> np.ndarray:
    image = np.zeros((240, 320, 3), np.uint8)
    image[:, :160], image[:, 160:] = left, right
    return image


def _view(odom: Pose2D, pan_deg: float = 0.0) -> KeptView:
    image = _two_colours((40, 120, 180), (200, 60, 60))
    return keep_view(image, np.full((240, 320), 0.5, np.float32), CALIB, HeadAngles(math.radians(pan_deg),
                     math.radians(30.0)), 0.4, odom)  # fmt: skip


def test_driving_ahead_sweeps_the_bottom_middle_of_the_view_ahead_only() -> None:
    start, ahead = Pose2D(0.0, 0.0, 0.0), Pose2D(0.6, 0.0, 0.0)
    view = _view(start)
    swept = swept_pixels(view, start, ahead, half_width_m=0.2)
    w, h = GRID_WH
    assert swept.shape == (h, w) and swept.any()
    cols = np.flatnonzero(swept.any(axis=0))
    assert abs((cols.min() + cols.max()) / 2 - (w - 1) / 2) <= 1  # centred on the heading
    # 0.4 m high, tilted 30 deg: the bottom row sees 0.30 m ahead, a third down from the top 1.0 m
    assert swept[-1].any() and not swept[: h // 3].any()  # beyond the 0.6 m driven and the 0.2 m half width
    side = _view(start, pan_deg=90.0)  # looking left: driving ahead sweeps none of it
    assert not swept_pixels(side, start, ahead, half_width_m=0.2).any()
    turned = Pose2D(0.0, 0.0, 1.0)  # a turn on the spot teaches nothing
    assert learn_from_drive(None, [view], start, turned, 0.2, PARAMS) is None


def test_driven_colours_favour_the_driven_floor_over_the_sure_background() -> None:
    image = _two_colours((40, 120, 180), (200, 60, 60))
    view = keep_view(image, np.where(np.arange(320) < 160, 0.6, 0.02).astype(np.float32)[None].repeat(240, 0),
                     CALIB, HeadAngles(0.0, math.radians(30.0)), 0.4, Pose2D(0.0, 0.0, 0.0))  # fmt: skip
    driven = np.zeros(view.probability.shape, bool)
    driven[-10:, 30:40] = True  # driven over: left colour only
    colours = learn_driven(None, view, driven, PARAMS)
    assert colours is not None and colours.pixels == 100
    llr = colour_log_odds(colours, image, PARAMS)
    assert llr[:, :160].min() > 2.0 and llr[:, 160:].max() < -2.0  # clipped at +-3
    assert learn_driven(colours, view, np.zeros_like(driven), PARAMS) is colours  # nothing driven: unchanged


def test_adapt_weight_moves_the_network_towards_the_driven_colour_and_zero_switches_it_off() -> None:
    rng = np.random.default_rng(0)
    image = np.clip(rng.normal(110, 30, (240, 320, 3)), 0, 255).astype(np.uint8)  # no floor the network knows
    size = int(hsv_bins_from_image(image, PARAMS).max()) + 1
    bins = hsv_bins_from_image(image, PARAMS)
    favoured = np.bincount(bins[120:].ravel(), minlength=size).astype(float)  # the bottom half's colours
    floor_hist = favoured / favoured.sum()
    full = np.full(floor_hist.size, 1.0 / floor_hist.size)
    background = np.clip(full - floor_hist, 1e-9, None)
    carried = replace(FloorModel.empty(PARAMS), driven=DrivenColours(floor_hist, background / background.sum(), 500))
    plain = segment_floor(image, None, PARAMS)
    probs = {w: segment_floor(image, carried, replace(PARAMS, adapt_weight=w)).probability for w in (0.0, 0.5, 1.0)}
    assert plain.probability is not None and probs[0.0] is not None
    assert np.array_equal(probs[0.0], plain.probability)  # weight 0: the network alone
    means = [float(probs[w][120:].mean()) for w in (0.0, 0.5, 1.0)]  # type: ignore[index]
    assert means[0] < means[1] < means[2]  # the driven colours pull towards floor, the more the weight
