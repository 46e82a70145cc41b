"""Pictures of a topological map, drawn to arrays ([S08] Fig. 4, [M07] Fig. 7).

The map picture puts nodes at their odometry poses (x right, y up, equal aspect): grey dots with
heading ticks and grey route edges as in [S08] Fig. 4, loop edges orange, recognised edges dashed
blue, station nodes ([M07] III-C) a red disc with a red ring, a planned route thick green and a
trajectory light blue, over a metre grid with a scale bar. Nodes without odometry are hollow, placed
through edge poses from nodes with odometry, else by a seeded spring layout (:func:`layout_nodes`).
Everything returns BGR uint8 images; nothing here reads or writes files. The numbers behind the
pictures are :mod:`imgnav.graph.summary`, node placement :mod:`imgnav.graph.layout`, a node's
panorama :mod:`imgnav.graph.panorama`, [M07] Fig. 7 :mod:`imgnav.graph.chart`.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import MappingError, ShapeError
from imgnav.graph.layout import layout_nodes
from imgnav.graph.model import EdgeKind, MapGraph, NodeFlag
from imgnav.graph.palette import (
    BACKGROUND,
    BGR,
    EDGE_COLOURS,
    FONT,
    GRID,
    NODE,
    ROUTE_HIGHLIGHT,
    STATION,
    TEXT,
    TRAJECTORY,
    nice_step,
    put_text,
)
from imgnav.session.model import Pose2D

_LABEL_MAX_NODES = 60  # node ids are drawn only for graphs this small
_MIN_SIZE_PX = 64


class _MapCanvas:
    """Metres to pixels: x right, y up, one scale for both axes, ``margin_px`` kept free."""

    def __init__(self, size_px: int, points_m: NDArray[np.float64]) -> None:
        self.image = np.full((size_px, size_px, 3), BACKGROUND, dtype=np.uint8)
        self.size_px = size_px
        self.margin_px = max(16, size_px // 14)
        lo, hi = (points_m.min(axis=0), points_m.max(axis=0)) if len(points_m) else (np.zeros(2), np.zeros(2))
        self.centre_m = (lo + hi) / 2.0
        span_m = max(float(np.max(hi - lo)), 1.0)  # a single node still gets a metre of room
        self.px_per_m = (size_px - 2 * self.margin_px) / span_m
        self.step_m = nice_step(size_px / self.px_per_m, 8)

    def px(self, x_m: float, y_m: float) -> tuple[int, int]:
        half = self.size_px / 2.0
        u = half + (x_m - self.centre_m[0]) * self.px_per_m
        v = half - (y_m - self.centre_m[1]) * self.px_per_m
        return round(u), round(v)


def _draw_grid(canvas: _MapCanvas) -> None:
    half_m = canvas.size_px / 2.0 / canvas.px_per_m
    for axis in (0, 1):
        lo = canvas.centre_m[axis] - half_m
        for k in range(math.ceil(lo / canvas.step_m), math.floor((lo + 2 * half_m) / canvas.step_m) + 1):
            value = k * canvas.step_m
            if axis == 0:
                u = canvas.px(value, 0.0)[0]
                cv2.line(canvas.image, (u, 0), (u, canvas.size_px), GRID, 1)
            else:
                v = canvas.px(0.0, value)[1]
                cv2.line(canvas.image, (0, v), (canvas.size_px, v), GRID, 1)


def _draw_scale_bar(canvas: _MapCanvas) -> None:
    length_px = round(canvas.step_m * canvas.px_per_m)
    x0, y0 = canvas.margin_px // 2, canvas.size_px - canvas.margin_px // 2
    cv2.line(canvas.image, (x0, y0), (x0 + length_px, y0), TEXT, 2)
    for x in (x0, x0 + length_px):
        cv2.line(canvas.image, (x, y0 - 4), (x, y0 + 4), TEXT, 2)
    put_text(canvas.image, f"{canvas.step_m:g} m", (x0 + length_px + 6, y0 + 4))


def _dashed_line(image: NDArray[np.uint8], p: tuple[int, int], q: tuple[int, int], colour: BGR, dash_px: int) -> None:
    length = math.hypot(q[0] - p[0], q[1] - p[1])
    for start in np.arange(0.0, length, 2.0 * dash_px):
        a, b = start / max(length, 1e-9), min(start + dash_px, length) / max(length, 1e-9)
        pa = (round(p[0] + a * (q[0] - p[0])), round(p[1] + a * (q[1] - p[1])))
        pb = (round(p[0] + b * (q[0] - p[0])), round(p[1] + b * (q[1] - p[1])))
        cv2.line(image, pa, pb, colour, 2, cv2.LINE_AA)


def _draw_edges(canvas: _MapCanvas, graph: MapGraph, pos: NDArray[np.float64]) -> None:
    for edge in sorted(graph.edges.values(), key=lambda e: list(EdgeKind).index(e.kind)):  # route lowest
        p, q = canvas.px(*pos[edge.a]), canvas.px(*pos[edge.b])
        if edge.kind == EdgeKind.RECOGNISED:
            _dashed_line(canvas.image, p, q, EDGE_COLOURS[edge.kind], max(3, canvas.size_px // 160))
        else:
            cv2.line(canvas.image, p, q, EDGE_COLOURS[edge.kind], 2, cv2.LINE_AA)


def _draw_nodes(canvas: _MapCanvas, graph: MapGraph, pos: NDArray[np.float64]) -> None:
    r = max(2, canvas.size_px // (150 if len(graph.nodes) <= _LABEL_MAX_NODES else 300))
    for node in graph.nodes:
        centre = canvas.px(*pos[node.node_id])
        if NodeFlag.STATION in node.flags:
            cv2.circle(canvas.image, centre, 3 * r, STATION, 2, cv2.LINE_AA)
            cv2.circle(canvas.image, centre, 2 * r, STATION, -1, cv2.LINE_AA)
        if node.odom is not None:
            yaw = node.odom.yaw_rad
            tip = (round(centre[0] + 3 * r * math.cos(yaw)), round(centre[1] - 3 * r * math.sin(yaw)))
            cv2.line(canvas.image, centre, tip, NODE, 2, cv2.LINE_AA)
        cv2.circle(canvas.image, centre, r, NODE, -1 if node.odom is not None else 2, cv2.LINE_AA)
        if len(graph.nodes) <= _LABEL_MAX_NODES:
            offset = (3 if NodeFlag.STATION in node.flags else 1) * r + 2
            put_text(canvas.image, str(node.node_id), (centre[0] + offset, centre[1] - offset), 0.35)


def _draw_route(canvas: _MapCanvas, route: Sequence[int], pos: NDArray[np.float64]) -> None:
    points = np.array([canvas.px(*pos[i]) for i in route], dtype=np.int32)
    cv2.polylines(canvas.image, [points.reshape(-1, 1, 2)], False, ROUTE_HIGHLIGHT, 5, cv2.LINE_AA)
    marker = max(10, canvas.size_px // 50)
    for i, kind in ((0, cv2.MARKER_SQUARE), (-1, cv2.MARKER_DIAMOND)):
        cv2.drawMarker(canvas.image, tuple(int(c) for c in points[i]), ROUTE_HIGHLIGHT, kind, marker, 2)


def _draw_legend(canvas: _MapCanvas, entries: list[tuple[str, BGR, str]]) -> None:
    line_px, x0, y0 = 18, 8, 8
    width = 28 + max((cv2.getTextSize(t, FONT, 0.4, 1)[0][0] for t, _c, _s in entries), default=0)
    cv2.rectangle(canvas.image, (x0, y0), (x0 + width + 8, y0 + 6 + line_px * len(entries)), BACKGROUND, -1)
    cv2.rectangle(canvas.image, (x0, y0), (x0 + width + 8, y0 + 6 + line_px * len(entries)), GRID, 1)
    for k, (text, colour, style) in enumerate(entries):
        y = y0 + 4 + line_px * k + line_px // 2
        if style == "disc":
            cv2.circle(canvas.image, (x0 + 14, y), 5, colour, -1, cv2.LINE_AA)
        elif style == "dashed":
            _dashed_line(canvas.image, (x0 + 6, y), (x0 + 24, y), colour, 4)
        else:
            cv2.line(canvas.image, (x0 + 6, y), (x0 + 24, y), colour, 3 if style == "thick" else 2, cv2.LINE_AA)
        put_text(canvas.image, text, (x0 + 30, y + 4))


def draw_map(
    graph: MapGraph, size_px: int = 800, route: list[int] | None = None, trajectory: list[Pose2D] | None = None
) -> NDArray[np.uint8]:
    """Draw the map as [S08] Fig. 4 does: nodes at their odometry poses, edges between them.

    Args:
        graph: the map; nodes without odometry are placed by :func:`layout_nodes`.
        size_px: width and height of the square picture, pixels (at least 64).
        route: node ids of a planned route, drawn thick green (start square, end diamond).
        trajectory: odometry poses the robot passed, drawn as a light blue line.

    Returns:
        (size_px, size_px, 3) uint8 BGR picture.

    Raises:
        ShapeError: ``size_px`` below 64.
        MappingError: ``route`` names a node the map does not have.
    """
    if size_px < _MIN_SIZE_PX:
        msg = f"draw_map: size_px must be at least {_MIN_SIZE_PX}, got {size_px}"
        raise ShapeError(msg)
    bad = [i for i in route or [] if not 0 <= i < len(graph.nodes)]
    if bad:
        msg = f"draw_map: route names node {bad[0]}, but the map has nodes 0..{len(graph.nodes) - 1}"
        raise MappingError(msg)
    pos = layout_nodes(graph)
    track = np.array([(p.x_m, p.y_m) for p in trajectory or []], dtype=np.float64).reshape(-1, 2)
    canvas = _MapCanvas(size_px, np.vstack([pos, track]))
    _draw_grid(canvas)
    if len(track) > 1:
        points = np.array([canvas.px(x, y) for x, y in track], dtype=np.int32).reshape(-1, 1, 2)
        cv2.polylines(canvas.image, [points], False, TRAJECTORY, 2, cv2.LINE_AA)
    _draw_edges(canvas, graph, pos)
    if route:
        _draw_route(canvas, route, pos)
    _draw_nodes(canvas, graph, pos)
    kinds = {e.kind for e in graph.edges.values()}
    entries = [(f"node ({len(graph.nodes)})", NODE, "disc")]
    entries += [(f"{k} edge", EDGE_COLOURS[k], "dashed" if k == EdgeKind.RECOGNISED else "line")
                for k in EdgeKind if k in kinds]  # fmt: skip
    if any(NodeFlag.STATION in n.flags for n in graph.nodes):
        entries.append(("station", STATION, "disc"))
    if route:
        entries.append(("planned route", ROUTE_HIGHLIGHT, "thick"))
    if len(track) > 1:
        entries.append(("trajectory", TRAJECTORY, "line"))
    _draw_legend(canvas, entries)
    _draw_scale_bar(canvas)
    if not graph.nodes:
        put_text(canvas.image, "empty map", (size_px // 2 - 40, size_px // 2), 0.6)
    return canvas.image


__all__ = ["STATION", "draw_map"]
