"""Colours, text and tick steps shared by the map's pictures (one look across them)."""

from __future__ import annotations

import math

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import EdgeKind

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
FONT = cv2.FONT_HERSHEY_SIMPLEX


def nice_step(span: float, max_ticks: int) -> float:
    """The smallest 1-2-5 x 10^k step that cuts ``span`` into at most ``max_ticks`` parts."""
    span = max(span, 1e-9)
    base = 10.0 ** math.floor(math.log10(span / max_ticks))
    return next(m * base for m in (1.0, 2.0, 5.0, 10.0) if span / (m * base) <= max_ticks)


def put_text(image: NDArray[np.uint8], text: str, xy: tuple[int, int], scale: float = 0.4, colour: BGR = TEXT) -> None:
    cv2.putText(image, text, xy, FONT, scale, colour, 1, cv2.LINE_AA)


__all__ = ["BACKGROUND", "BGR", "EDGE_COLOURS", "EDGE_CURVE", "FONT", "GRID", "NODE", "ROUTE_HIGHLIGHT", "STATION",
           "TEXT", "TRAJECTORY", "VERTEX_CURVE", "nice_step", "put_text"]  # fmt: skip
