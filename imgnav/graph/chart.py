"""[M07] Fig. 7: the number of vertices and of edges of the map against time."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.graph.palette import (
    BACKGROUND,
    EDGE_CURVE,
    FONT,
    GRID,
    TEXT,
    VERTEX_CURVE,
    nice_step,
    put_text,
)


def _axis_range(value_max: float, max_ticks: int, min_step: float) -> tuple[float, float]:
    """(axis end, tick step): ``value_max`` rounded up to a whole 1-2-5 step."""
    step = max(min_step, nice_step(value_max, max_ticks))
    return math.ceil(value_max / step - 1e-9) * step, step


def _plot_axes(image: NDArray[np.uint8], box: tuple[int, int, int, int], t_axis: tuple[float, float],
               y_axis: tuple[float, float]) -> None:  # fmt: skip
    """Axes with ticks: ``box`` (left, top, right, bottom) px, ``(end, step)`` of x (s) and y."""
    left, top, right, bottom = box
    (t_max, t_step), (y_max, y_step) = t_axis, y_axis
    for k in range(math.floor(t_max / t_step + 1e-9) + 1):
        u = round(left + k * t_step / t_max * (right - left))
        cv2.line(image, (u, top), (u, bottom), GRID, 1)
        put_text(image, f"{k * t_step:g}", (u - 8, bottom + 16), 0.38)
    for k in range(math.floor(y_max / y_step + 1e-9) + 1):
        v = round(bottom - k * y_step / y_max * (bottom - top))
        cv2.line(image, (left, v), (right, v), GRID, 1)
        label = f"{k * y_step:g}"
        put_text(image, label, (left - 8 - cv2.getTextSize(label, FONT, 0.38, 1)[0][0], v + 4), 0.38)
    cv2.rectangle(image, (left, top), (right, bottom), TEXT, 1)
    put_text(image, "time (s)", ((left + right) // 2 - 28, bottom + 34), 0.45)
    put_text(image, "count", (left - 40, top - 10), 0.45)


def draw_growth(
    times_s: NDArray[np.float64], vertices: NDArray[np.int64], edges: NDArray[np.int64],
    size: tuple[int, int] = (800, 450),
) -> NDArray[np.uint8]:  # fmt: skip
    """Plot the number of vertices and of edges against time, [M07] Fig. 7.

    Args:
        times_s: (E,) seconds, ascending (e.g. from :func:`growth_curve`).
        vertices: (E,) vertex counts after each event.
        edges: (E,) edge counts after each event.
        size: (width, height) of the picture, pixels (each at least 160).

    Returns:
        (height, width, 3) uint8 BGR picture: two step curves, axes with ticks, a legend.

    Raises:
        ShapeError: the arrays are not 1-D of one length, or ``size`` is too small.
    """
    t, nv, ne = (np.asarray(a, dtype=np.float64) for a in (times_s, vertices, edges))
    if t.ndim != 1 or nv.shape != t.shape or ne.shape != t.shape:
        msg = f"draw_growth: times_s, vertices, edges must be 1-D of one length, got {t.shape}, {nv.shape}, {ne.shape}"
        raise ShapeError(msg)
    width, height = size
    if min(width, height) < 160:
        msg = f"draw_growth: size must be at least (160, 160) px, got {size}"
        raise ShapeError(msg)
    image = np.full((height, width, 3), BACKGROUND, dtype=np.uint8)
    box = (64, 24, width - 20, height - 48)
    t_axis = _axis_range(float(max(t.max(initial=0.0), 1e-3)), 8, 0.0)
    y_axis = _axis_range(float(max(nv.max(initial=0.0), ne.max(initial=0.0), 1.0)), 6, 1.0)  # counts are whole
    _plot_axes(image, box, t_axis, y_axis)
    (t_max, _t_step), (y_max, _y_step) = t_axis, y_axis
    for counts, colour in ((nv, VERTEX_CURVE), (ne, EDGE_CURVE)):
        if t.size == 0:
            continue
        steps_t = np.append(np.repeat(t, 2)[1:], t[-1])  # hold each count until the next event
        steps_y = np.repeat(counts, 2)
        u = box[0] + steps_t / t_max * (box[2] - box[0])
        v = box[3] - steps_y / y_max * (box[3] - box[1])
        points = np.round(np.stack([u, v], axis=1)).astype(np.int32).reshape(-1, 1, 2)
        cv2.polylines(image, [points], False, colour, 2, cv2.LINE_AA)
    for k, (label, colour) in enumerate((("vertices", VERTEX_CURVE), ("edges", EDGE_CURVE))):
        y = box[1] + 18 + 18 * k
        cv2.line(image, (box[0] + 10, y - 4), (box[0] + 34, y - 4), colour, 2, cv2.LINE_AA)
        put_text(image, label, (box[0] + 40, y))
    return image


__all__ = ["draw_growth"]
