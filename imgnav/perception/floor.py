"""Floor segmentation: one entry point, two methods ([S08] Sect. II-A and a stronger default).

``segment_floor(image, model)`` labels every pixel floor / not floor and returns the adapted
floor model to pass to the next frame of the same session::

    model = None
    for frame in session.frames():
        result = segment_floor(frame.image, model)
        model = result.model
"""

from __future__ import annotations

from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.params import FloorParams
from imgnav.perception.floor_default import segment_floor_default
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.floor_s08 import segment_floor_s08

__all__ = ["FloorMethod", "FloorModel", "FloorResult", "segment_floor"]


class FloorMethod(StrEnum):
    """Which floor segmentation method to run."""

    S08 = "s08"  # [S08] Sect. II-A as published
    DEFAULT = "default"  # S08 plus a background model, position prior, connectivity and clean-up


def segment_floor(
    image_bgr: NDArray[np.uint8],
    model: FloorModel | None = None,
    params: FloorParams = FloorParams(),  # noqa: B008  # frozen, so a shared default is safe
    method: FloorMethod = FloorMethod.DEFAULT,
) -> FloorResult:
    """Segment the floor in one image, adapting the session's floor model, [S08] Sect. II-A.

    Args:
        image_bgr: (H, W, 3) uint8 BGR image, typically a floor view (camera tilted down).
        model: the model returned for the previous frame of the same session; None for the
            first frame (the floor colours are then learned from the seed trapezoid).
        params: floor segmentation parameters.
        method: ``FloorMethod.S08`` (the paper's method) or ``FloorMethod.DEFAULT``.

    Returns:
        The (H, W) bool floor mask, a confidence in 0..1, whether the way ahead is blocked (the
        seed region is not floor; the model is then returned unchanged) and the model to carry.

    Raises:
        ShapeError: ``image_bgr`` is not a non-empty (H, W, 3) uint8 array.
    """
    _check_image(image_bgr)
    carried = FloorModel.empty(params) if model is None else model
    if method is FloorMethod.S08:
        return segment_floor_s08(image_bgr, carried, params)
    return segment_floor_default(image_bgr, carried, params)


def _check_image(image_bgr: NDArray[np.uint8]) -> None:
    shape = getattr(image_bgr, "shape", None)
    dtype = getattr(image_bgr, "dtype", None)
    if shape is None or len(shape) != 3 or shape[2] != 3 or dtype != np.uint8:
        msg = f"image_bgr must be an (H, W, 3) uint8 BGR image; got shape {shape} dtype {dtype}"
        raise ShapeError(msg)
    if shape[0] == 0 or shape[1] == 0:
        msg = f"image_bgr is empty (shape {shape}); pass an image with at least one pixel"
        raise ShapeError(msg)
