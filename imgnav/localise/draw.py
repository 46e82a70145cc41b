"""Query and matched stored image side by side with the verified matches drawn ([S08] Fig. 8)."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import Features, View
from imgnav.graph.panorama import decode_view

U8 = NDArray[np.uint8]
MATCH = (60, 220, 60)
TEXT = (255, 255, 255)


def stored_image(view: View) -> U8:
    """A stored view's image (grey placeholder when its JPEG does not decode)."""
    image = decode_view(view)
    return image if image is not None else np.full((120, 160, 3), 128, np.uint8)


def draw_match(query: U8, stored: U8, qf: Features, sf: Features, pairs: NDArray[np.int64], label: str,
               height_px: int = 240) -> U8:  # fmt: skip
    """Both images scaled to one height, side by side, a line per match, and a caption band."""
    sq, ss = height_px / query.shape[0], height_px / stored.shape[0]
    a = cv2.resize(query, (round(query.shape[1] * sq), height_px))
    b = cv2.resize(stored, (round(stored.shape[1] * ss), height_px))
    band = np.zeros((22, a.shape[1] + b.shape[1], 3), np.uint8)
    cv2.putText(band, label[:110], (4, 15), cv2.FONT_HERSHEY_SIMPLEX, 0.42, TEXT, 1, cv2.LINE_AA)
    canvas = np.vstack([band, np.hstack([a, b])])
    for qi, si in pairs:
        x0, y0 = qf.points[qi] * sq
        x1, y1 = sf.points[si] * ss
        p = (round(float(x0)), round(float(y0)) + 22)
        q = (round(float(x1)) + a.shape[1], round(float(y1)) + 22)
        cv2.line(canvas, p, q, MATCH, 1, cv2.LINE_AA)
        cv2.circle(canvas, p, 2, MATCH, -1)
        cv2.circle(canvas, q, 2, MATCH, -1)
    return canvas


__all__ = ["draw_match", "stored_image"]
