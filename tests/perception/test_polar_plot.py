"""The polar plot picture, [S08] Fig. 1(f): size, where the boundary, rays and frontiers land."""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from imgnav.errors import ShapeError
from imgnav.params import FrontierParams
from imgnav.perception.frontier import Frontier, detect_frontiers
from imgnav.perception.polar_plot import BACKGROUND, BOUNDARY, FREE_RAY, FRONTIER, TRUTH, draw_polar
from imgnav.session import PolarRange


def _plot() -> PolarRange:
    """Bearings -60 .. 60 deg: 1 m ahead-right, free as far as seen left of 20 deg, unknown at 50 deg."""
    angles = np.radians(np.arange(-60.0, 60.5, 0.5))
    ranges = np.where(angles < math.radians(20.0), 1.0, np.inf).astype(np.float32)
    ranges[np.isclose(angles, math.radians(50.0))] = np.nan
    return PolarRange(float(angles[0]), math.radians(0.5), ranges, 10.0)


def _is(pixel: np.ndarray, color: tuple[int, int, int]) -> bool:
    return bool(np.abs(pixel.astype(int) - color).max() <= 40)


def test_size_and_type() -> None:
    image = draw_polar(_plot(), [], size_px=300)
    assert image.shape == (300, 300, 3) and image.dtype == np.uint8


def test_boundary_heading_up_is_blue_above_the_robot() -> None:
    image = draw_polar(_plot(), [], size_px=480, range_m=2.0)
    radius_px = 240 - 24  # the canvas margin is size / 20 = 24 px
    assert _is(image[240 - radius_px // 2, 240], BOUNDARY)  # bearing 0 at 1 m of 2: halfway up
    assert _is(image[240, 240], (0, 0, 0))  # the robot
    left = (round(240 - 0.8 * radius_px * math.sin(math.radians(40.0))), round(240 - 0.8 * radius_px * 0.766))
    assert _is(image[left[1], left[0]], FREE_RAY)  # bearing 40 deg (left) is free as far as seen
    assert _is(image[5, 5], BACKGROUND)


def test_frontiers_and_truth_are_drawn() -> None:
    polar = _plot()
    frontiers = detect_frontiers(polar, FrontierParams())
    truth = PolarRange(polar.angle_min_rad, polar.angle_increment_rad, np.full_like(polar.ranges_m, 1.5), 10.0)
    image = draw_polar(polar, frontiers, size_px=480, range_m=2.0, truth=truth)
    plain = draw_polar(polar, [], size_px=480, range_m=2.0)
    assert np.any(np.all(np.abs(image.astype(int) - FRONTIER) <= 10, axis=2))
    assert np.any(np.all(np.abs(image.astype(int) - TRUTH) <= 10, axis=2) & ~np.all(plain == image, axis=2))


def test_far_frontier_sits_on_the_outer_ring() -> None:
    far = Frontier(bearing_rad=math.pi / 2, distance_m=math.inf, start_rad=1.2, end_rad=1.9, width_rad=0.7)
    empty = PolarRange(0.0, 0.01, np.full(3, np.nan, np.float32), 10.0)
    image = draw_polar(empty, [far], size_px=480, range_m=3.0)
    assert _is(image[240, 240 - 216], FRONTIER)  # left (bearing +90 deg) on the 3 m ring


def test_bad_arguments() -> None:
    with pytest.raises(ShapeError, match="size_px"):
        draw_polar(_plot(), [], size_px=10)
    with pytest.raises(ShapeError, match="range_m"):
        draw_polar(_plot(), [], range_m=0.0)


def test_example_picture_round_trips_a_png(tmp_path: Path) -> None:
    image = draw_polar(_plot(), detect_frontiers(_plot(), FrontierParams()))
    path = tmp_path / "polar.png"
    assert cv2.imwrite(str(path), image)
    back = cv2.imread(str(path), cv2.IMREAD_COLOR)
    assert back is not None and np.array_equal(back, image)
