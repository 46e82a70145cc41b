"""Floor-mask scores: IoU, precision and recall per frame, means overall and per clip."""

from __future__ import annotations

import re
from collections import defaultdict
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError

_TRAILING_INDEX = re.compile(r"[_-]?\d+$")


@dataclass(frozen=True, slots=True)
class MaskScore:
    """One frame's segmentation against its true mask (floor is the positive class)."""

    frame_id: str
    iou: float
    precision: float
    recall: float


@dataclass(frozen=True, slots=True)
class MaskSummary:
    """Means over frames, and per clip (frames whose ids share a prefix before a trailing index)."""

    frames: int
    mean_iou: float
    mean_precision: float
    mean_recall: float
    per_clip_iou: dict[str, float]
    per_clip_frames: dict[str, int]


def score_mask(predicted: NDArray[np.bool_], truth: NDArray[np.bool_], frame_id: str) -> MaskScore:
    """IoU, precision and recall of a predicted floor mask; an empty union scores 1 (both agree).

    Raises:
        ShapeError: the masks differ in shape.
    """
    if predicted.shape != truth.shape:
        msg = f"frame {frame_id}: predicted mask {predicted.shape} and true mask {truth.shape} differ in size"
        raise ShapeError(msg)
    p, t = predicted.astype(bool), truth.astype(bool)
    inter = float(np.count_nonzero(p & t))
    union = float(np.count_nonzero(p | t))
    n_p, n_t = float(np.count_nonzero(p)), float(np.count_nonzero(t))
    return MaskScore(
        frame_id,
        inter / union if union else 1.0,
        inter / n_p if n_p else float(n_t == 0),
        inter / n_t if n_t else float(n_p == 0),
    )


def clip_of(frame_id: str) -> str:
    """The clip a frame belongs to: its id without a trailing index (``library_0003`` -> ``library``)."""
    return _TRAILING_INDEX.sub("", frame_id) or frame_id


def summarise_masks(scores: Sequence[MaskScore], clip: Callable[[str], str] = clip_of) -> MaskSummary:
    """Means of the scores overall and per clip (``clip`` maps a frame id to its clip)."""
    if not scores:
        return MaskSummary(0, float("nan"), float("nan"), float("nan"), {}, {})
    clips: dict[str, list[float]] = defaultdict(list)
    for s in scores:
        clips[clip(s.frame_id)].append(s.iou)
    return MaskSummary(
        frames=len(scores),
        mean_iou=float(np.mean([s.iou for s in scores])),
        mean_precision=float(np.mean([s.precision for s in scores])),
        mean_recall=float(np.mean([s.recall for s in scores])),
        per_clip_iou={c: float(np.mean(v)) for c, v in sorted(clips.items())},
        per_clip_frames={c: len(v) for c, v in sorted(clips.items())},
    )
