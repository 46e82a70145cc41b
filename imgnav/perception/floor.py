"""Floor segmentation: one entry point, three methods (learned, classical, and [S08] Sect. II-A as published).

``segment_floor(image, model)`` labels every pixel floor / not floor and returns the adapted
floor model to pass to the next frame of the same session::

    model = None
    for frame in session.frames():
        result = segment_floor(frame.image, model)
        model = result.model
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.params import FloorMethod, FloorParams
from imgnav.perception.floor_default import segment_floor_default
from imgnav.perception.floor_learned import segment_floor_learned
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.floor_s08 import segment_floor_s08

__all__ = ["MIN_IMAGE_PX", "FloorMethod", "FloorModel", "FloorResult", "segment_floor"]

# below this many pixels a side an image holds no floor to find: SLIC's 8 px superpixels at the
# working width leave nothing to label (and cv2.ximgproc crashes on images of a few pixels), and
# the network's stride-32 features see less than one cell
MIN_IMAGE_PX = 32


def segment_floor(
    image_bgr: NDArray[np.uint8],
    model: FloorModel | None = None,
    params: FloorParams = FloorParams(),  # noqa: B008  # frozen, so a shared default is safe
    method: FloorMethod | None = None,
) -> FloorResult:
    """Segment the floor in one image, adapting the session's floor model, [S08] Sect. II-A.

    Args:
        image_bgr: (H, W, 3) uint8 BGR image, typically a floor view (camera tilted down).
        model: the model returned for the previous frame of the same session; None for the
            first frame (the floor colours are then learned from the seed trapezoid).
        params: floor segmentation parameters.
        method: ``FloorMethod.LEARNED`` (the network), ``CLASSICAL`` (colour and edges) or ``S08``
            (the paper's method); None runs ``params.method``.

    Returns:
        The (H, W) bool floor mask, a confidence in 0..1, whether the way ahead is blocked (the
        seed region is not floor; the model is then returned unchanged) and the model to carry.

    Raises:
        ShapeError: ``image_bgr`` is not an (H, W, 3) uint8 array of at least MIN_IMAGE_PX a side.
        InputError: the learned method's model file is missing or corrupt.
    """
    _check_image(image_bgr)
    carried = FloorModel.empty(params) if model is None else model
    method = params.method if method is None else method
    if method is FloorMethod.S08:
        return segment_floor_s08(image_bgr, carried, params)
    if method is FloorMethod.CLASSICAL:
        return segment_floor_default(image_bgr, carried, params)
    return segment_floor_learned(image_bgr, carried, params)


def _check_image(image_bgr: NDArray[np.uint8]) -> None:
    shape = getattr(image_bgr, "shape", None)
    dtype = getattr(image_bgr, "dtype", None)
    if shape is None or len(shape) != 3 or shape[2] != 3 or dtype != np.uint8:
        msg = f"image_bgr must be an (H, W, 3) uint8 BGR image; got shape {shape} dtype {dtype}"
        raise ShapeError(msg)
    if shape[0] < MIN_IMAGE_PX or shape[1] < MIN_IMAGE_PX:
        least = f"{MIN_IMAGE_PX}x{MIN_IMAGE_PX}"
        msg = f"the image is {shape[1]}x{shape[0]} px; floor segmentation needs at least {least} px: pass full frames"
        raise ShapeError(msg)
