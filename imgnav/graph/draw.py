"""Pictures and summaries of a topological map, drawn to arrays ([S08] Fig. 4, [M07] Fig. 7).

The map picture puts nodes at their odometry poses (x right, y up, equal aspect): grey dots with
heading ticks and grey route edges as in [S08] Fig. 4, loop edges orange, recognised edges dashed
blue, station nodes ([M07] III-C) a red disc with a red ring, a planned route thick green and a
trajectory light blue, over a metre grid with a scale bar. Nodes without odometry are hollow, placed
through edge poses from nodes with odometry, else by a seeded spring layout (:func:`layout_nodes`).
Everything returns BGR uint8 images; nothing here reads or writes files.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from typing import Any

import cv2
import networkx as nx
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import MappingError, ShapeError
from imgnav.graph.model import Edge, EdgeKind, MapGraph, NodeFlag, PoseSource, View
from imgnav.session.model import Pose2D

BGR = tuple[int, int, int]
BACKGROUND: BGR = (255, 255, 255)
GRID: BGR = (232, 232, 232)
TEXT: BGR = (60, 60, 60)
NODE: BGR = (110, 110, 110)  # [S08] Fig. 4: grey dots and lines
EDGE_COLOURS: dict[EdgeKind, BGR] = {
    EdgeKind.ROUTE: (150, 150, 150),
    EdgeKind.LOOP: (0, 140, 255),
    EdgeKind.RECOGNISED: (200, 110, 0),
}
STATION: BGR = (0, 0, 255)
ROUTE_HIGHLIGHT: BGR = (0, 170, 0)
TRAJECTORY: BGR = (230, 200, 150)
VERTEX_CURVE: BGR = (200, 90, 0)
EDGE_CURVE: BGR = (0, 120, 230)
LAYOUT_SEED = 0  # spring layout of nodes without odometry: fixed, so pictures are reproducible
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_LABEL_MAX_NODES = 60  # node ids are drawn only for graphs this small
_MIN_SIZE_PX = 64
_SPRING_MAX_NODES = 500  # networkx's spring layout needs scipy (not a dependency) from 500 nodes


def _nice_step(span: float, max_ticks: int) -> float:
    """The smallest 1-2-5 x 10^k step that cuts ``span`` into at most ``max_ticks`` parts."""
    span = max(span, 1e-9)
    base = 10.0 ** math.floor(math.log10(span / max_ticks))
    return next(m * base for m in (1.0, 2.0, 5.0, 10.0) if span / (m * base) <= max_ticks)


def _put(image: NDArray[np.uint8], text: str, xy: tuple[int, int], scale: float = 0.4, colour: BGR = TEXT) -> None:
    cv2.putText(image, text, xy, _FONT, scale, colour, 1, cv2.LINE_AA)


def _chain_poses(graph: MapGraph, poses: dict[int, Pose2D]) -> None:
    """Place nodes reachable from placed ones by composing edge poses ``T_a_b`` (breadth first)."""
    adjacent: dict[int, list[Edge]] = {}
    for edge in graph.edges.values():  # MapGraph.neighbours scans every edge: too slow per node here
        adjacent.setdefault(edge.a, []).append(edge)
        adjacent.setdefault(edge.b, []).append(edge)
    frontier = deque(sorted(poses))
    while frontier:
        parent = frontier.popleft()
        for edge in sorted(adjacent.get(parent, []), key=lambda e: e.key):
            child = edge.b if edge.a == parent else edge.a
            if child in poses:
                continue
            p, t = poses[parent], edge.pose_from(parent)
            heading = p.yaw_rad + t.direction_rad
            poses[child] = Pose2D(p.x_m + t.distance_m * math.cos(heading), p.y_m + t.distance_m * math.sin(heading),
                                  p.yaw_rad + t.yaw_rad)  # fmt: skip
            frontier.append(child)


def layout_nodes(graph: MapGraph) -> NDArray[np.float64]:
    """Node positions for drawing: odometry where known, edge poses or a seeded spring layout elsewhere.

    A node without odometry but connected to one with it is placed by composing the edges' poses
    ``T_a_b`` from there; the rest (components without any odometry) go to the right of those,
    by a seeded networkx spring layout (a grid from 500 such nodes: networkx needs scipy there).

    Returns:
        (N, 2) float64 metres in the odometry frame, row i for node i.
    """
    n = len(graph.nodes)
    poses = {node.node_id: node.odom for node in graph.nodes if node.odom is not None}
    _chain_poses(graph, poses)
    pos = np.zeros((n, 2), dtype=np.float64)
    for i, pose in poses.items():
        pos[i] = (pose.x_m, pose.y_m)
    rest = [i for i in range(n) if i not in poses]
    if not rest:
        return pos
    side_m = max(1.0, math.sqrt(len(rest)))
    left_m = float(pos[list(poses)].max(axis=0)[0]) + 1.0 if poses else 0.0
    if len(rest) < _SPRING_MAX_NODES:
        g = nx.Graph()
        g.add_nodes_from(rest)
        g.add_edges_from(k for k in graph.edges if k[0] in g and k[1] in g)
        spring = nx.spring_layout(g, seed=LAYOUT_SEED, method="force", weight=None, scale=side_m / 2.0,
                                  center=(left_m + side_m / 2.0, 0.0))  # fmt: skip
        pos[rest] = [spring[i] for i in rest]
    else:
        columns = math.ceil(side_m)
        pos[rest] = [(left_m + k % columns, -(k // columns)) for k in range(len(rest))]
    return pos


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
        self.step_m = _nice_step(size_px / self.px_per_m, 8)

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
    _put(canvas.image, f"{canvas.step_m:g} m", (x0 + length_px + 6, y0 + 4))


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
            _put(canvas.image, str(node.node_id), (centre[0] + offset, centre[1] - offset), 0.35)


def _draw_route(canvas: _MapCanvas, route: Sequence[int], pos: NDArray[np.float64]) -> None:
    points = np.array([canvas.px(*pos[i]) for i in route], dtype=np.int32)
    cv2.polylines(canvas.image, [points.reshape(-1, 1, 2)], False, ROUTE_HIGHLIGHT, 5, cv2.LINE_AA)
    marker = max(10, canvas.size_px // 50)
    for i, kind in ((0, cv2.MARKER_SQUARE), (-1, cv2.MARKER_DIAMOND)):
        cv2.drawMarker(canvas.image, tuple(int(c) for c in points[i]), ROUTE_HIGHLIGHT, kind, marker, 2)


def _draw_legend(canvas: _MapCanvas, entries: list[tuple[str, BGR, str]]) -> None:
    line_px, x0, y0 = 18, 8, 8
    width = 28 + max((cv2.getTextSize(t, _FONT, 0.4, 1)[0][0] for t, _c, _s in entries), default=0)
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
        _put(canvas.image, text, (x0 + 30, y + 4))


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
        _put(canvas.image, "empty map", (size_px // 2 - 40, size_px // 2), 0.6)
    return canvas.image


def _thumb(view: View, height_px: int) -> NDArray[np.uint8]:
    """A view's image scaled to ``height_px`` (a grey placeholder when its JPEG does not decode)."""
    data = np.frombuffer(view.jpeg, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None  # imdecode asserts on empty input
    if image is None:
        placeholder = np.full((height_px, height_px * 4 // 3, 3), GRID, dtype=np.uint8)
        _put(placeholder, "no image", (4, height_px // 2))
        return placeholder
    width_px = max(1, round(image.shape[1] * height_px / image.shape[0]))
    return cv2.resize(image, (width_px, height_px), interpolation=cv2.INTER_AREA).astype(np.uint8)


def _strip(views: Sequence[View], height_px: int, framed: int | None, colour: BGR) -> NDArray[np.uint8]:
    """The views side by side, highest pan (leftmost) first, each labelled with its pan angle."""
    order = sorted(range(len(views)), key=lambda i: -views[i].pan_rad)
    tiles = []
    for i in order:
        tile = _thumb(views[i], height_px).copy()
        label = f"#{i} {math.degrees(views[i].pan_rad):+.0f} deg"
        cv2.rectangle(tile, (0, 0), (min(tile.shape[1], 8 + 7 * len(label)), 16), BACKGROUND, -1)
        _put(tile, label, (3, 12), 0.38)
        if i == framed:
            cv2.rectangle(tile, (1, 1), (tile.shape[1] - 2, tile.shape[0] - 2), colour, 3)
        tiles.append(tile)
        tiles.append(np.full((height_px, 4, 3), BACKGROUND, dtype=np.uint8))
    if not tiles:
        empty = np.full((height_px, 120, 3), BACKGROUND, dtype=np.uint8)
        _put(empty, "no views", (4, height_px // 2))
        return empty
    return np.hstack(tiles[:-1])


def _band(text: str, width_px: int, colour: BGR = TEXT) -> NDArray[np.uint8]:
    text_px = cv2.getTextSize(text, _FONT, 0.45, 1)[0][0]
    band = np.full((24, max(width_px, text_px + 8), 3), BACKGROUND, dtype=np.uint8)
    _put(band, text, (4, 17), 0.45, colour)
    return band


def _stack(rows: list[NDArray[np.uint8]]) -> NDArray[np.uint8]:
    width = max(r.shape[1] for r in rows)
    padded = [np.pad(r, ((0, 0), (0, width - r.shape[1]), (0, 0)), constant_values=255) for r in rows]
    return np.vstack(padded).astype(np.uint8)


def draw_node(graph: MapGraph, node_id: int, thumb_px: int = 160) -> NDArray[np.uint8]:
    """Draw a node's panorama and, beneath it, a smaller strip per neighbour with the edge's data.

    Args:
        graph: the map.
        node_id: the node to draw.
        thumb_px: height of the node's view thumbnails, pixels (neighbours get half, at least 16).

    Returns:
        (H, W, 3) uint8 BGR picture: a title line, the panorama (views by pan, left first), then
        per neighbour a line "kind, inliers, yaw, distance, pose source" and its panorama with
        the best-matching view framed in the edge's colour.

    Raises:
        MappingError: the map has no node ``node_id``.
        ShapeError: ``thumb_px`` below 32.
    """
    if not 0 <= node_id < len(graph.nodes):
        msg = f"draw_node: no node {node_id}; the map has nodes 0..{len(graph.nodes) - 1}"
        raise MappingError(msg)
    if thumb_px < 32:
        msg = f"draw_node: thumb_px must be at least 32, got {thumb_px}"
        raise ShapeError(msg)
    node = graph.nodes[node_id]
    strip = _strip(node.views, thumb_px, None, NODE)
    odom = "no odometry" if node.odom is None else (
        f"odom ({node.odom.x_m:.2f}, {node.odom.y_m:.2f}) m, {math.degrees(node.odom.yaw_rad):+.0f} deg")  # fmt: skip
    flags = "".join(f", {f}" for f in sorted(node.flags))
    title = f"node {node_id}: {len(node.views)} views, {node.keypoint_count} keypoints, {odom}{flags}"
    rows = [_band(title, strip.shape[1], STATION if NodeFlag.STATION in node.flags else TEXT), strip]
    for other in graph.neighbours(node_id):
        edge = graph.edges[(min(node_id, other), max(node_id, other))]
        pose = edge.pose_from(node_id)
        text = (f"-> node {other}: {edge.kind}, {edge.inliers} inliers, yaw {math.degrees(pose.yaw_rad):+.1f} deg, "
                f"{pose.distance_m:.2f} m, {edge.source}")  # fmt: skip
        view_other = edge.view_b if edge.a == node_id else edge.view_a
        colour = EDGE_COLOURS[edge.kind]
        neighbour_strip = _strip(graph.nodes[other].views, max(16, thumb_px // 2), view_other, colour)
        rows += [_band(text, neighbour_strip.shape[1], colour), neighbour_strip]
    return _stack(rows)


def growth_curve(graph: MapGraph) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Vertex and edge counts of the map over time, [M07] Fig. 7 (from the nodes' and edges' stamps).

    Returns:
        ``(times_s, vertices, edges)``, each (E,) for E = nodes + edges events, in time order (a
        node before an edge of the same stamp): seconds since the first node, and the counts
        just after each event. Empty arrays for an empty map.
    """
    events = sorted([(n.stamp_ns, 0) for n in graph.nodes] + [(e.stamp_ns, 1) for e in graph.edges.values()])
    if not graph.nodes:
        return np.zeros(0, np.float64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    t0 = min(n.stamp_ns for n in graph.nodes)
    is_edge = np.array([k for _t, k in events], dtype=np.int64)
    times_s = np.array([(t - t0) * 1e-9 for t, _k in events], dtype=np.float64)
    return times_s, np.cumsum(1 - is_edge).astype(np.int64), np.cumsum(is_edge).astype(np.int64)


def _axis_range(value_max: float, max_ticks: int, min_step: float) -> tuple[float, float]:
    """(axis end, tick step): ``value_max`` rounded up to a whole 1-2-5 step."""
    step = max(min_step, _nice_step(value_max, max_ticks))
    return math.ceil(value_max / step - 1e-9) * step, step


def _plot_axes(image: NDArray[np.uint8], box: tuple[int, int, int, int], t_axis: tuple[float, float],
               y_axis: tuple[float, float]) -> None:  # fmt: skip
    """Axes with ticks: ``box`` (left, top, right, bottom) px, ``(end, step)`` of x (s) and y."""
    left, top, right, bottom = box
    (t_max, t_step), (y_max, y_step) = t_axis, y_axis
    for k in range(math.floor(t_max / t_step + 1e-9) + 1):
        u = round(left + k * t_step / t_max * (right - left))
        cv2.line(image, (u, top), (u, bottom), GRID, 1)
        _put(image, f"{k * t_step:g}", (u - 8, bottom + 16), 0.38)
    for k in range(math.floor(y_max / y_step + 1e-9) + 1):
        v = round(bottom - k * y_step / y_max * (bottom - top))
        cv2.line(image, (left, v), (right, v), GRID, 1)
        label = f"{k * y_step:g}"
        _put(image, label, (left - 8 - cv2.getTextSize(label, _FONT, 0.38, 1)[0][0], v + 4), 0.38)
    cv2.rectangle(image, (left, top), (right, bottom), TEXT, 1)
    _put(image, "time (s)", ((left + right) // 2 - 28, bottom + 34), 0.45)
    _put(image, "count", (left - 40, top - 10), 0.45)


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
        _put(image, label, (box[0] + 40, y))
    return image


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def graph_stats(graph: MapGraph) -> dict[str, Any]:
    """A JSON-ready summary of the map (``inspect --json``).

    Returns:
        Counts (``nodes``, ``views``, ``edges``, ``edges_by_kind``), ``degree`` (min, mean,
        median, max), ``components`` (count, sizes largest first), ``isolated_nodes`` and
        ``station_nodes`` (ids), ``edge_pose`` (median and max |yaw| deg, median distance m,
        median inliers, share of essential-matrix poses) and ``keypoints_per_view_median``.
        Statistics of nothing are None.
    """
    deg = graph.degrees()
    g = nx.Graph()
    g.add_nodes_from(range(len(graph.nodes)))
    g.add_edges_from(graph.edges)
    sizes = sorted((len(c) for c in nx.connected_components(g)), reverse=True)
    edges = list(graph.edges.values())
    abs_yaw_deg = [abs(math.degrees(e.pose.yaw_rad)) for e in edges]
    return {
        "nodes": len(graph.nodes),
        "views": graph.view_count,
        "edges": len(edges),
        "edges_by_kind": {str(k): sum(e.kind == k for e in edges) for k in EdgeKind},
        "degree": {
            "min": int(deg.min()) if deg.size else None,
            "mean": float(deg.mean()) if deg.size else None,
            "median": _median(deg.tolist()),
            "max": int(deg.max()) if deg.size else None,
        },
        "components": {"count": len(sizes), "sizes": sizes},
        "isolated_nodes": [int(i) for i in np.flatnonzero(deg == 0)],
        "station_nodes": [n.node_id for n in graph.nodes if NodeFlag.STATION in n.flags],
        "edge_pose": {
            "median_abs_yaw_deg": _median(abs_yaw_deg),
            "max_abs_yaw_deg": max(abs_yaw_deg, default=None),
            "median_distance_m": _median([e.pose.distance_m for e in edges]),
            "median_inliers": _median([e.inliers for e in edges]),
            "essential_share": sum(e.source == PoseSource.ESSENTIAL for e in edges) / len(edges) if edges else None,
        },
        "keypoints_per_view_median": _median([len(v.features) for n in graph.nodes for v in n.views]),
    }


def to_networkx(graph: MapGraph) -> nx.Graph:
    """The map as an undirected networkx graph with GraphML-safe attributes (str, int, float, bool).

    Nodes are the node ids with ``views``, ``keypoints``, ``stamp_ns``, ``source``, ``flags``
    (comma-joined), ``frame_ids`` (semicolon-joined) and, with odometry, ``x_m``, ``y_m``,
    ``yaw_rad``. Edges carry every :class:`Edge` field flattened: ``a``, ``b`` (the pose is
    ``T_a_b``), ``yaw_rad``, ``direction_rad``, ``distance_m``, ``source``, ``inliers``,
    ``view_a``, ``view_b``, ``kind``, ``stamp_ns``, ``weight_s08``, ``weight_m07``. Graph
    attributes: ``builder``, ``sources`` (semicolon-joined), ``params_json``.
    """
    g = nx.Graph(builder=graph.builder, sources=";".join(graph.sources), params_json=graph.params_json)
    for node in graph.nodes:
        attrs: dict[str, Any] = {
            "views": len(node.views), "keypoints": node.keypoint_count, "stamp_ns": int(node.stamp_ns),
            "source": int(node.source), "flags": ",".join(sorted(node.flags)),
            "frame_ids": ";".join(v.frame_id for v in node.views),
        }  # fmt: skip
        if node.odom is not None:
            attrs |= {"x_m": float(node.odom.x_m), "y_m": float(node.odom.y_m), "yaw_rad": float(node.odom.yaw_rad)}
        g.add_node(node.node_id, **attrs)
    for e in graph.edges.values():
        g.add_edge(e.a, e.b, a=e.a, b=e.b, yaw_rad=float(e.pose.yaw_rad), direction_rad=float(e.pose.direction_rad),
                   distance_m=float(e.pose.distance_m), source=str(e.source), inliers=int(e.inliers),
                   view_a=int(e.view_a), view_b=int(e.view_b), kind=str(e.kind), stamp_ns=int(e.stamp_ns),
                   weight_s08=float(e.weight_s08), weight_m07=float(e.weight_m07))  # fmt: skip
    return g


__all__ = ["draw_growth", "draw_map", "draw_node", "graph_stats", "growth_curve", "layout_nodes", "to_networkx"]
