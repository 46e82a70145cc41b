"""The learned floor: a per-pixel floor probability from a small encoder-decoder network (ONNX).

The network (``training/floor``: EfficientNet-Lite0 encoder pretrained on ImageNet, FPN decoder,
trained on domain-randomised simulator renders; model card ``docs/floor-model.md``) ships as
``imgnav/perception/models/floor.onnx`` and runs through onnxruntime on one thread, so inference
needs no torch. It does not depend on the floor's colour, which is what the colour methods get
wrong (walls the floor's colour, a new floor material).

The carried :class:`FloorModel` keeps its histograms of the floor's and the background's colours,
learned from the network's confident pixels, so the other stages that read them (a new floor's
parallax test, the drive checks' colour bound) keep working whatever the method.
"""

from __future__ import annotations

from functools import lru_cache
from importlib import resources
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import InputError
from imgnav.params import FloorParams
from imgnav.perception.floor_adapt import colour_log_odds
from imgnav.perception.floor_model import FloorModel, FloorResult
from imgnav.perception.floor_seed import seed_mask
from imgnav.perception.histogram import blend_histograms, histogram_from_bins, hsv_bins_from_image, n_bins

REBUILD_HINT = "reinstall imgnav, or rebuild the model with 'make floor-model'"


class FloorNet:
    """A loaded floor network: (1, 3, H, W) float32 BGR 0..255 in, (1, 1, H, W) floor logits out."""

    def __init__(self, source: str, model_bytes: bytes, threads: int = 1) -> None:
        import onnxruntime as ort  # imported here: only the learned method needs it

        options = ort.SessionOptions()
        options.intra_op_num_threads = threads  # one pool per process: 2-core robots, parallel batch jobs
        options.inter_op_num_threads = 1
        options.log_severity_level = 4
        try:
            self._session = ort.InferenceSession(model_bytes, options, providers=["CPUExecutionProvider"])
        except Exception as err:  # onnxruntime raises its own untyped errors for bad files
            msg = f"floor model {source} is not a valid ONNX model ({type(err).__name__}); {REBUILD_HINT}"
            raise InputError(msg) from err
        inputs = self._session.get_inputs()
        shape = inputs[0].shape if len(inputs) == 1 else []
        if len(shape) != 4 or not all(isinstance(s, int) for s in shape[1:]) or shape[1] != 3:
            msg = f"floor model {source} takes input {shape}, not one (1, 3, H, W) image; {REBUILD_HINT}"
            raise InputError(msg)
        self.source = source
        self.input_wh: tuple[int, int] = (int(shape[3]), int(shape[2]))
        self._input_name = inputs[0].name

    def infer(self, image_bgr: NDArray[np.uint8]) -> tuple[NDArray[np.uint8], NDArray[np.float32]]:
        """The image resized to the network's input, (h, w, 3) uint8, and its (h, w) float32 floor probability."""
        h, w = image_bgr.shape[:2]
        iw, ih = self.input_wh
        shrink = w >= iw and h >= ih
        how = cv2.INTER_AREA if shrink else cv2.INTER_LINEAR
        small = np.asarray(cv2.resize(image_bgr, (iw, ih), interpolation=how), dtype=np.uint8)
        blob = np.ascontiguousarray(small.transpose(2, 0, 1)[None], dtype=np.float32)
        logits = np.asarray(self._session.run(None, {self._input_name: blob})[0], dtype=np.float32)[0, 0]
        return small, (1.0 / (1.0 + np.exp(-logits))).astype(np.float32)

    def probability(self, image_bgr: NDArray[np.uint8]) -> NDArray[np.float32]:
        """The (H, W) float32 floor probability of an (H, W, 3) uint8 BGR image, at the image's size."""
        h, w = image_bgr.shape[:2]
        prob = self.infer(image_bgr)[1]
        return np.asarray(cv2.resize(prob, (w, h), interpolation=cv2.INTER_LINEAR), dtype=np.float32)


def shipped_model() -> Path:
    """The path of the floor model that ships with imgnav."""
    return Path(str(resources.files("imgnav.perception") / "models" / "floor.onnx"))


@lru_cache(maxsize=4)
def load_floor_net(path: str = "") -> FloorNet:
    """The floor network at ``path`` ("" = the shipped one), loaded once per process.

    Raises:
        InputError: the file is missing, unreadable or not a floor model (the message names it
            and how to rebuild it).
    """
    file = Path(path) if path else shipped_model()
    try:
        data = file.read_bytes()
    except OSError as err:
        msg = f"floor model {file} cannot be read ({err.strerror or err}); {REBUILD_HINT}"
        raise InputError(msg) from err
    return FloorNet(str(file), data)


def segment_floor_learned(image_bgr: NDArray[np.uint8], model: FloorModel, params: FloorParams) -> FloorResult:
    """Floor where the network's probability exceeds ``params.learned_threshold``.

    Args:
        image_bgr: (H, W, 3) uint8 BGR image (already validated).
        model: the carried model; its colour histograms are updated from the confident pixels.
        params: ``learned_model``, ``learned_threshold``, the seed trapezoid, ``blocked_agreement``
            and ``adapt_weight`` (how much ``model.driven``, the session's driven-over colours, counts).

    Returns:
        The (H, W) floor mask, the seed's agreement as confidence, whether the seed is not floor
        (blocked ahead: the model is then returned unchanged) and the carried model.
    """
    h, w = image_bgr.shape[:2]
    small, prob_small = load_floor_net(params.learned_model).infer(image_bgr)
    if model.driven is not None and params.adapt_weight > 0.0:
        prob_small = _adapted(prob_small, colour_log_odds(model.driven, small, params), params.adapt_weight)
    prob = np.asarray(cv2.resize(prob_small, (w, h), interpolation=cv2.INTER_LINEAR), dtype=np.float32)
    mask: NDArray[np.bool_] = prob > params.learned_threshold
    seed = seed_mask(mask.shape, params)
    agreement = float(mask[seed].mean())
    if agreement < params.blocked_agreement:
        return FloorResult(mask=mask, confidence=agreement, blocked=True, model=model, probability=prob)
    learned = _learn_colours(model, small, prob_small, params)
    return FloorResult(mask=mask, confidence=agreement, blocked=False, model=learned, probability=prob)


def _adapted(prob: NDArray[np.float32], llr: NDArray[np.float32], weight: float) -> NDArray[np.float32]:
    """The network's probability with ``weight`` times the session's colour log-odds added to its logit."""
    p = np.clip(prob, 1e-6, 1.0 - 1e-6)
    logit = np.log(p / (1.0 - p)) + weight * llr
    out: NDArray[np.float32] = (1.0 / (1.0 + np.exp(-logit))).astype(np.float32)
    return out


def _learn_colours(model: FloorModel, image_bgr: NDArray[np.uint8], prob: NDArray[np.float32],
                   params: FloorParams) -> FloorModel:  # fmt: skip
    """The carried colour histograms blended with this frame's confident floor and confident background.

    Each histogram learns from its own confident pixels: a view that is all floor still teaches the
    floor's colours, and one without confident floor leaves the floor histogram as it was.
    """
    bins = hsv_bins_from_image(image_bgr, params)
    first = model.frames == 0

    def learn(carried: NDArray[np.float64], sure: NDArray[np.bool_], learned_before: bool) -> NDArray[np.float64]:
        if not sure.any():
            return carried
        new = histogram_from_bins(bins[sure], n_bins(params))
        return blend_histograms(carried, new, params.adapt_rate) if learned_before else new

    return FloorModel(
        floor_hist=learn(model.floor_hist, prob > 0.9, not first),
        background_hist=learn(model.background_hist, prob < 0.1, not first),
        frames=model.frames + 1,
        driven=model.driven,
    )


__all__ = ["REBUILD_HINT", "FloorNet", "load_floor_net", "segment_floor_learned", "shipped_model"]
