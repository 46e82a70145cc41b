"""Pictures of a segmentation, like [S08] Fig. 6: the floor tinted, its boundary drawn."""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError

_TINT_BGR = np.array([60, 200, 60], dtype=np.float32)


def overlay_floor(image: NDArray[np.uint8], mask: NDArray[np.bool_], blocked: bool = False,
                  label: str = "") -> NDArray[np.uint8]:  # fmt: skip
    """The image with the floor tinted green and the floor boundary (the horizon) in red.

    Args:
        image: (H, W, 3) uint8 BGR.
        mask: (H, W) bool floor mask.
        blocked: mark the frame "blocked ahead" (the seed region was not floor).
        label: text for the top-left corner (e.g. the frame id).
    """
    if image.shape[:2] != mask.shape:
        msg = f"overlay: image {image.shape[:2]} and mask {mask.shape} differ in size"
        raise ShapeError(msg)
    out = image.astype(np.float32)
    out[mask] = 0.55 * out[mask] + 0.45 * _TINT_BGR
    result = np.clip(out, 0, 255).astype(np.uint8)
    contours, _ = cv2.findContours(mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
    cv2.drawContours(result, contours, -1, (0, 0, 255), max(1, image.shape[1] // 320), cv2.LINE_AA)
    scale = max(0.4, image.shape[1] / 800)
    if label:
        cv2.putText(
            result, label, (6, int(18 * scale)), cv2.FONT_HERSHEY_SIMPLEX, scale, (255, 255, 255), 1, cv2.LINE_AA
        )
    if blocked:
        cv2.putText(result, "blocked ahead / low confidence", (6, int(40 * scale)), cv2.FONT_HERSHEY_SIMPLEX, scale,
                    (0, 0, 255), 2, cv2.LINE_AA)  # fmt: skip
    return result
