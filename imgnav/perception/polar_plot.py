"""A picture of a polar range plot and its frontiers, like [S08] Fig. 1(f) (drawn to an array).

The robot is a black disc at the centre heading up; bearings run CCW (left of up is positive).
Range rings are grey with labels; boundary points are blue; bearings free as far as seen are light
blue rays to the edge; frontiers are dark-blue crosses with their index; an optional ground-truth
plot is drawn in grey underneath.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.perception.frontier import Frontier
from imgnav.session.polar import PolarRange

BGR = tuple[int, int, int]
BACKGROUND: BGR = (255, 255, 255)
RING: BGR = (200, 200, 200)
LABEL: BGR = (120, 120, 120)
TRUTH: BGR = (150, 150, 150)
FREE_RAY: BGR = (250, 225, 200)
BOUNDARY: BGR = (255, 0, 0)
FRONTIER: BGR = (140, 0, 0)
ROBOT: BGR = (0, 0, 0)
_NICE_RING_STEPS_M = (0.25, 0.5, 1.0, 2.0, 5.0, 10.0)
_MAX_RINGS = 5
_MIN_SIZE_PX = 64


def _auto_range_m(plots: Sequence[PolarRange]) -> float:
    """Outer ring: the largest finite range of the plots, rounded up to a whole metre (at least 1)."""
    finite = [float(np.max(r)) for p in plots if (r := p.ranges_m[np.isfinite(p.ranges_m)]).size]
    return float(max(1.0, math.ceil(max(finite, default=1.0))))


def _ring_step_m(range_m: float) -> float:
    return next((s for s in _NICE_RING_STEPS_M if range_m / s <= _MAX_RINGS), range_m / _MAX_RINGS)


class _Canvas:
    """Pixel mapping of the plot: centre, metres per pixel, bearing up = heading."""

    def __init__(self, size_px: int, range_m: float) -> None:
        self.image = np.full((size_px, size_px, 3), BACKGROUND, dtype=np.uint8)
        self.centre = size_px / 2.0
        self.radius_px = size_px / 2.0 - max(12.0, size_px / 20.0)
        self.range_m = range_m

    def point(self, bearing_rad: float, range_m: float) -> tuple[int, int]:
        """Pixel (x, y) of a point at ``range_m`` (clipped to the outer ring) along a bearing."""
        r = min(range_m, self.range_m) / self.range_m * self.radius_px
        x = self.centre - r * math.sin(bearing_rad)
        y = self.centre - r * math.cos(bearing_rad)
        return round(x), round(y)


def _draw_rings(canvas: _Canvas) -> None:
    step = _ring_step_m(canvas.range_m)
    centre = (round(canvas.centre), round(canvas.centre))
    font_scale = max(0.3, canvas.radius_px / 600.0)
    for k in range(1, math.floor(canvas.range_m / step + 1e-9) + 1):
        radius = round(k * step / canvas.range_m * canvas.radius_px)
        cv2.circle(canvas.image, centre, radius, RING, 1, cv2.LINE_AA)
        x, y = canvas.point(-math.pi / 4.0, k * step)
        cv2.putText(canvas.image, f"{k * step:g} m", (x + 2, y - 2), cv2.FONT_HERSHEY_SIMPLEX, font_scale, LABEL, 1,
                    cv2.LINE_AA)  # fmt: skip


def _draw_free_rays(canvas: _Canvas, polar: PolarRange) -> None:
    centre = (round(canvas.centre), round(canvas.centre))
    for bearing in polar.angles_rad[np.isposinf(polar.ranges_m)]:
        cv2.line(canvas.image, centre, canvas.point(float(bearing), math.inf), FREE_RAY, 1, cv2.LINE_AA)


def _draw_points(canvas: _Canvas, polar: PolarRange, color: BGR, radius_px: int) -> None:
    finite = np.isfinite(polar.ranges_m)  # NaN (unknown) and inf draw no point
    for bearing, range_m in zip(polar.angles_rad[finite], polar.ranges_m[finite], strict=True):
        cv2.circle(canvas.image, canvas.point(float(bearing), float(range_m)), radius_px, color, -1, cv2.LINE_AA)


def _draw_robot(canvas: _Canvas) -> None:
    size = canvas.image.shape[0]
    centre = (round(canvas.centre), round(canvas.centre))
    radius = max(4, size // 60)
    cv2.circle(canvas.image, centre, radius, ROBOT, -1, cv2.LINE_AA)
    tip = (centre[0], centre[1] - 3 * radius)
    cv2.arrowedLine(canvas.image, centre, tip, ROBOT, 2, cv2.LINE_AA, tipLength=0.4)


def _draw_frontiers(canvas: _Canvas, frontiers: Sequence[Frontier]) -> None:
    marker = max(8, canvas.image.shape[0] // 40)
    font_scale = max(0.35, canvas.radius_px / 450.0)
    for index, frontier in enumerate(frontiers):
        x, y = canvas.point(frontier.bearing_rad, frontier.distance_m)
        cv2.drawMarker(canvas.image, (x, y), FRONTIER, cv2.MARKER_TILTED_CROSS, marker, 2, cv2.LINE_AA)
        cv2.putText(canvas.image, str(index), (x + marker // 2 + 1, y + marker // 2 + 1), cv2.FONT_HERSHEY_SIMPLEX,
                    font_scale, FRONTIER, 1, cv2.LINE_AA)  # fmt: skip


def draw_polar(
    polar: PolarRange,
    frontiers: Sequence[Frontier] = (),
    size_px: int = 480,
    range_m: float | None = None,
    *,
    truth: PolarRange | None = None,
) -> NDArray[np.uint8]:
    """Draw a polar range plot with its frontiers, [S08] Fig. 1(f).

    Args:
        polar: the plot, robot frame (bearings CCW from the heading, drawn up).
        frontiers: frontiers to mark, labelled by their position in the sequence.
        size_px: width and height of the square picture, pixels (at least 64).
        range_m: range of the outer ring, metres; None: the largest finite range rounded up to a
            metre. Farther points are drawn on the outer ring.
        truth: a reference plot (e.g. the simulator's true ranges), drawn in grey underneath.

    Returns:
        (size_px, size_px, 3) uint8 BGR picture.

    Raises:
        ShapeError: ``size_px`` below 64 or ``range_m`` not positive.
    """
    if size_px < _MIN_SIZE_PX:
        msg = f"draw_polar: size_px must be at least {_MIN_SIZE_PX}, got {size_px}"
        raise ShapeError(msg)
    if range_m is not None and not (math.isfinite(range_m) and range_m > 0.0):
        msg = f"draw_polar: range_m must be a positive number of metres, got {range_m}"
        raise ShapeError(msg)
    plots = [polar] if truth is None else [polar, truth]
    canvas = _Canvas(size_px, range_m if range_m is not None else _auto_range_m(plots))
    _draw_free_rays(canvas, polar)  # first: everything else on top
    _draw_rings(canvas)
    if truth is not None:
        _draw_points(canvas, truth, TRUTH, 1)
    _draw_points(canvas, polar, BOUNDARY, max(1, size_px // 240))
    _draw_frontiers(canvas, frontiers)
    _draw_robot(canvas)
    return canvas.image


__all__ = ["draw_polar"]
