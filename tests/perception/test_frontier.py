"""Frontiers on hand-made polar plots, [S08] Sect. II-B: width c, range D, the 60 deg split, order."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imgnav.errors import ShapeError
from imgnav.params import FrontierParams
from imgnav.perception.frontier import Frontier, detect_frontiers, wrap_angle
from imgnav.session import PolarRange

PARAMS = FrontierParams()
BLOCKED_M = 0.1  # nearer than D = 0.25 m: not free


def _half_plot(*intervals: tuple[float, float, float]) -> PolarRange:
    """180 samples of 1 deg, bins [-90, 90] deg; ``(from_deg, to_deg, range_m)`` bins set free."""
    centres = np.arange(-89.5, 90.0, 1.0)
    ranges = np.full(centres.size, BLOCKED_M, dtype=np.float32)
    for lo, hi, r in intervals:
        ranges[(centres > lo) & (centres < hi)] = r
    return PolarRange(math.radians(-89.5), math.radians(1.0), ranges, 10.0)


def _deg(f: Frontier) -> tuple[float, float, float, float]:
    return (math.degrees(f.bearing_rad), math.degrees(f.start_rad), math.degrees(f.end_rad), math.degrees(f.width_rad))


def test_one_40_deg_interval_gives_one_frontier_at_its_median() -> None:
    (frontier,) = detect_frontiers(_half_plot((10.0, 50.0, 2.0)), PARAMS)
    assert _deg(frontier) == pytest.approx((30.0, 10.0, 50.0, 40.0))
    assert frontier.distance_m == pytest.approx(2.0)


def test_distance_is_d_at_the_median_angle() -> None:
    plot = _half_plot((10.0, 50.0, 2.0))
    ranges = plot.ranges_m.copy()
    ranges[(plot.angles_rad > math.radians(29.0)) & (plot.angles_rad < math.radians(31.0))] = [1.5, 1.2]
    (frontier,) = detect_frontiers(PolarRange(plot.angle_min_rad, plot.angle_increment_rad, ranges, 10.0), PARAMS)
    assert frontier.distance_m == pytest.approx(1.2)  # theta' = 30 deg lies between 29.5 and 30.5: the nearer


def test_free_as_far_as_seen_has_infinite_distance() -> None:
    (frontier,) = detect_frontiers(_half_plot((-20.0, 20.0, math.inf)), PARAMS)
    assert math.isinf(frontier.distance_m) and frontier.bearing_rad == pytest.approx(0.0)


def test_100_deg_interval_splits_into_two_of_50() -> None:
    frontiers = detect_frontiers(_half_plot((-50.0, 50.0, 3.0)), PARAMS)
    assert sorted(_deg(f) for f in frontiers) == [
        pytest.approx((-25.0, -50.0, 0.0, 50.0)),
        pytest.approx((25.0, 0.0, 50.0, 50.0)),
    ]


def test_a_split_interval_keeps_the_open_view_between_its_halves() -> None:
    # a corridor going on straight ahead (free as far as seen, -20..20 deg) inside a 150 deg free view
    plot = _half_plot((-75.0, 75.0, 1.2), (-20.0, 20.0, math.inf))
    frontiers = detect_frontiers(plot, PARAMS, open_views=True)
    assert [round(math.degrees(f.bearing_rad), 6) for f in frontiers] == [0.0, -37.5, 37.5]
    assert math.isinf(frontiers[0].distance_m) and frontiers[0].width_rad == pytest.approx(math.radians(40.0))
    # [S08] as published (the default): the halves only, at 1.2 m
    assert sorted(round(math.degrees(f.bearing_rad), 6) for f in detect_frontiers(plot, PARAMS)) == [-37.5, 37.5]
    narrow = _half_plot((-75.0, 75.0, 1.2), (-10.0, 10.0, math.inf))  # 20 deg < c: no frontier of its own
    assert len(detect_frontiers(narrow, PARAMS, open_views=True)) == 2
    inside = _half_plot((-75.0, 75.0, 1.2), (20.0, 60.0, math.inf))  # a half's median (37.5) points into it
    assert len(detect_frontiers(inside, PARAMS, open_views=True)) == 2


def test_narrow_near_and_unknown_intervals_are_not_frontiers() -> None:
    assert detect_frontiers(_half_plot((0.0, 20.0, 2.0)), PARAMS) == []  # 20 deg < c = 30 deg
    assert detect_frontiers(_half_plot((0.0, 40.0, 0.2)), PARAMS) == []  # 0.2 m < D = 0.25 m
    assert detect_frontiers(_half_plot((0.0, 40.0, math.nan)), PARAMS) == []  # unknown is not free
    (at_d,) = detect_frontiers(_half_plot((0.0, 40.0, 0.25)), PARAMS)  # exactly D is free
    assert at_d.width_rad == pytest.approx(math.radians(40.0))
    (exactly_c,) = detect_frontiers(_half_plot((0.0, 30.0, 2.0)), PARAMS)
    assert exactly_c.bearing_rad == pytest.approx(math.radians(15.0))


def test_frontiers_nearest_the_heading_come_first() -> None:
    plot = _half_plot((-70.0, -35.0, 2.0), (10.0, 45.0, 2.0))
    ahead = detect_frontiers(plot, PARAMS)
    assert [round(math.degrees(f.bearing_rad), 6) for f in ahead] == [27.5, -52.5]
    right = detect_frontiers(plot, PARAMS, heading_rad=math.radians(-60.0))
    assert [round(math.degrees(f.bearing_rad), 6) for f in right] == [-52.5, 27.5]


def _full_plot(free_from_deg: float, free_to_deg: float) -> PolarRange:
    """720 samples of 0.5 deg from -180 deg; free (2 m) where the bearing is inside the CCW arc."""
    angles = -180.0 + np.arange(720) * 0.5
    inside = (angles - free_from_deg) % 360.0 < (free_to_deg - free_from_deg) % 360.0
    ranges = np.where(inside, 2.0, BLOCKED_M).astype(np.float32)
    return PolarRange(-math.pi, math.radians(0.5), ranges, 10.0)


def test_interval_across_pi_is_one_frontier() -> None:
    (frontier,) = detect_frontiers(_full_plot(159.9, -159.9), PARAMS)  # 81 samples 160 .. 180 .. -160 deg
    assert abs(wrap_angle(frontier.bearing_rad - math.pi)) < 1e-9
    assert -math.pi <= frontier.bearing_rad < math.pi
    assert math.degrees(frontier.start_rad) == pytest.approx(159.75)  # bins are 0.5 deg wide
    assert math.degrees(frontier.end_rad) == pytest.approx(-159.75)
    assert math.degrees(frontier.width_rad) == pytest.approx(40.5)


def test_all_free_circle_splits_in_two_halves() -> None:
    plot = PolarRange(-math.pi, math.radians(0.5), np.full(720, np.inf, np.float32), 10.0)
    frontiers = detect_frontiers(plot, PARAMS)
    # the first bin is centred on -180 deg, so the halves are [-180.25, -0.25] and [-0.25, 179.75]
    assert sorted(round(math.degrees(f.bearing_rad), 6) for f in frontiers) == [-90.25, 89.75]
    assert all(f.width_rad == pytest.approx(math.pi) for f in frontiers)


def test_partial_plot_does_not_wrap() -> None:
    plot = _half_plot((-95.0, -70.0, 2.0), (75.0, 95.0, 2.0))  # 20 + 15 deg at the two ends: not joined
    assert detect_frontiers(plot, PARAMS) == []


def test_empty_plot_and_bad_increment() -> None:
    assert detect_frontiers(PolarRange(0.0, 0.01, np.zeros(0, np.float32), 10.0), PARAMS) == []
    with pytest.raises(ShapeError, match="angle_increment_rad"):
        detect_frontiers(PolarRange(0.0, -0.01, np.ones(5, np.float32), 10.0), PARAMS)


def test_frontier_is_frozen() -> None:
    frontier = Frontier(0.0, 1.0, -0.1, 0.1, 0.2)
    with pytest.raises(AttributeError):
        frontier.bearing_rad = 1.0  # type: ignore[misc]
