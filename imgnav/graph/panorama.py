"""A node's panorama strip with a smaller strip per neighbour and the edge between them (``inspect --node``)."""

from __future__ import annotations

import math
from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import MappingError, ShapeError
from imgnav.graph.model import MapGraph, NodeFlag, View
from imgnav.graph.palette import (
    BACKGROUND,
    BGR,
    EDGE_COLOURS,
    FONT,
    GRID,
    NODE,
    STATION,
    TEXT,
    put_text,
)


def decode_view(view: View) -> NDArray[np.uint8] | None:
    """A stored view's BGR image, or None when its JPEG does not decode."""
    data = np.frombuffer(view.jpeg, dtype=np.uint8)
    image = cv2.imdecode(data, cv2.IMREAD_COLOR) if data.size else None  # imdecode asserts on empty input
    return None if image is None else np.asarray(image, np.uint8)


def _thumb(view: View, height_px: int) -> NDArray[np.uint8]:
    """A view's image scaled to ``height_px`` (a grey placeholder when its JPEG does not decode)."""
    image = decode_view(view)
    if image is None:
        placeholder = np.full((height_px, height_px * 4 // 3, 3), GRID, dtype=np.uint8)
        put_text(placeholder, "no image", (4, height_px // 2))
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
        put_text(tile, label, (3, 12), 0.38)
        if i == framed:
            cv2.rectangle(tile, (1, 1), (tile.shape[1] - 2, tile.shape[0] - 2), colour, 3)
        tiles.append(tile)
        tiles.append(np.full((height_px, 4, 3), BACKGROUND, dtype=np.uint8))
    if not tiles:
        empty = np.full((height_px, 120, 3), BACKGROUND, dtype=np.uint8)
        put_text(empty, "no views", (4, height_px // 2))
        return empty
    return np.hstack(tiles[:-1])


def _band(text: str, width_px: int, colour: BGR = TEXT) -> NDArray[np.uint8]:
    text_px = cv2.getTextSize(text, FONT, 0.45, 1)[0][0]
    band = np.full((24, max(width_px, text_px + 8), 3), BACKGROUND, dtype=np.uint8)
    put_text(band, text, (4, 17), 0.45, colour)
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


__all__ = ["decode_view", "draw_node"]
