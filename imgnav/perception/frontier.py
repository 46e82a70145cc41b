"""Frontiers: free intervals of the polar range plot the robot can drive into, [S08] Sect. II-B.

A plot sample is free when its range is at least ``min_range_m`` (inf is free; NaN, unknown, is
not). Each sample stands for a bin one ``angle_increment_rad`` wide, so a run of m free samples
spans m increments. A plot covering the full circle is scanned circularly, so a free interval
across +-pi is one interval.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.params import FrontierParams
from imgnav.session.polar import PolarRange

_WIDTH_TOLERANCE_RAD = 1e-9  # float slack when comparing a run's width with c


@dataclass(frozen=True, slots=True)
class Frontier:
    """A free interval of the polar plot, [S08] Sect. II-B.

    Attributes:
        bearing_rad: heading of the frontier, the median angle theta' of the interval, CCW in the
            robot frame, wrapped to [-pi, pi).
        distance_m: d(theta'), metres; inf when free as far as seen. When theta' falls between two
            samples it is the smaller of their ranges.
        start_rad: the interval's right (clockwise) edge, wrapped to [-pi, pi).
        end_rad: its left edge, wrapped to [-pi, pi); below ``start_rad`` when it crosses +-pi.
        width_rad: end minus start, unwrapped (the authoritative extent).
    """

    bearing_rad: float
    distance_m: float
    start_rad: float
    end_rad: float
    width_rad: float


def wrap_angle(angle_rad: float) -> float:
    """An angle shifted by whole turns into [-pi, pi)."""
    return (angle_rad + math.pi) % (2.0 * math.pi) - math.pi


def _free_runs(free: NDArray[np.bool_], circular: bool) -> list[tuple[int, int]]:
    """(first index, length) of every run of True; on a circle a run may wrap past the end."""
    n = free.size
    if circular and free.all():
        return [(0, n)]
    edges = np.diff(np.concatenate([[0], free.astype(np.int8), [0]]))
    starts, stops = np.nonzero(edges == 1)[0], np.nonzero(edges == -1)[0]
    runs = [(int(a), int(b - a)) for a, b in zip(starts, stops, strict=True)]
    if circular and len(runs) > 1 and free[0] and free[-1]:
        first_len, (last, last_len) = runs[0][1], runs[-1]
        runs = [(last, last_len + first_len), *runs[1:-1]]
    return runs


def _range_at(ranges_m: NDArray[np.float32], index: float) -> float:
    """Range at a fractional sample index (wrapping): the sample there, or the nearer two's minimum."""
    n = ranges_m.size
    lo = math.floor(index + 1e-9)
    if abs(index - round(index)) < 1e-9:
        return float(ranges_m[round(index) % n])
    return float(min(ranges_m[lo % n], ranges_m[(lo + 1) % n]))


def _frontier(polar: PolarRange, first_edge: float, width_bins: float) -> Frontier:
    """The frontier over ``width_bins`` bins whose right edge is at fractional index ``first_edge``."""
    step = polar.angle_increment_rad
    centre = first_edge + width_bins / 2.0
    start = polar.angle_min_rad + first_edge * step
    return Frontier(
        bearing_rad=wrap_angle(polar.angle_min_rad + centre * step),
        distance_m=_range_at(polar.ranges_m, centre),
        start_rad=wrap_angle(start),
        end_rad=wrap_angle(start + width_bins * step),
        width_rad=width_bins * step,
    )


def _open_views(polar: PolarRange, first: int, length: int, params: FrontierParams,
                halves: list[Frontier]) -> list[Frontier]:  # fmt: skip
    """Inside a split interval, runs of "free as far as seen" samples at least c wide that neither half's
    median falls in: each a frontier along its median (the halves' finite ranges would hide them)."""
    n, step = polar.ranges_m.size, polar.angle_increment_rad
    index = (first + np.arange(length)) % n
    far = np.isinf(polar.ranges_m[index])
    out = []
    for start, run in _free_runs(far, False):
        if run * step < params.min_width_rad - _WIDTH_TOLERANCE_RAD:
            continue
        lo = polar.angle_min_rad + (first + start - 0.5) * step
        covered = any(0.0 <= wrap_angle(h.bearing_rad - lo) <= run * step for h in halves)
        if not covered:
            out.append(_frontier(polar, first + start - 0.5, float(run)))
    return out


def detect_frontiers(polar: PolarRange, params: FrontierParams, heading_rad: float = 0.0,
                     open_views: bool = False) -> list[Frontier]:  # fmt: skip
    """Free intervals of ``polar`` at least ``min_width_rad`` wide, nearest the heading first.

    [S08] Sect. II-B: scan the plot for continuous free intervals spanning at least c at a
    distance of at least D; a frontier heads along the interval's median angle theta' at distance
    d(theta'); an interval wider than ``split_width_rad`` is split into two equal halves, each a
    frontier; frontiers closer to the robot's heading come first. With
    ``open_views`` (not in [S08]) a split interval also yields a frontier along each
    run of "free as far as seen" samples at least c wide that neither half's median falls in: a
    corridor going on straight ahead of a wide-open view, which the halves (at +-c either side, at
    their finite ranges) would hide. A stop's observation (:func:`imgnav.perception.stop.observe`, which
    exploration drives by) asks for them; the frontier evaluation against ground truth keeps [S08]'s.

    Args:
        polar: the plot, ascending bearings (``angle_increment_rad`` > 0), robot frame.
        params: c (``min_width_rad``), D (``min_range_m``) and the split width.
        heading_rad: the direction to prefer, robot frame (0: straight ahead).

    Returns:
        Frontiers sorted by the wrapped angle between their bearing and ``heading_rad``.

    Raises:
        ShapeError: the plot's increment is not positive.
    """
    step = polar.angle_increment_rad
    if not (math.isfinite(step) and step > 0.0):
        msg = f"detect_frontiers: the plot's angle_increment_rad must be positive, got {step}"
        raise ShapeError(msg)
    ranges = polar.ranges_m
    if ranges.size == 0:
        return []
    circular = ranges.size * step >= 2.0 * math.pi - step / 2.0
    with np.errstate(invalid="ignore"):
        free = np.asarray(ranges >= params.min_range_m, dtype=bool)  # NaN compares False: not free
    frontiers: list[Frontier] = []
    for first, length in _free_runs(free, circular):
        if length * step < params.min_width_rad - _WIDTH_TOLERANCE_RAD:
            continue
        edge = first - 0.5
        if length * step > params.split_width_rad + _WIDTH_TOLERANCE_RAD:
            half = length / 2.0
            frontiers += [_frontier(polar, edge, half), _frontier(polar, edge + half, half)]
            if open_views:
                frontiers += _open_views(polar, first, length, params, frontiers[-2:])
        else:
            frontiers.append(_frontier(polar, edge, float(length)))
    return sorted(frontiers, key=lambda f: (abs(wrap_angle(f.bearing_rad - heading_rad)), f.bearing_rad))


__all__ = ["Frontier", "detect_frontiers", "wrap_angle"]
