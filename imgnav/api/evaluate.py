"""``imgnav eval``: score segmentation against ground truth (simulator or labelled photos).

``eval horizons`` and ``eval relpose`` live in :mod:`imgnav.api.evaluate_geometry` (re-exported here).
"""

from __future__ import annotations

import dataclasses
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.batch_files import expand_inputs, input_bytes
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import list_images, read_image, write_image
from imgnav.adapters.mcap import open_session
from imgnav.api.batch import Executor, Job, JobOutput, JobStatus
from imgnav.api.batch_runner import JobRow, Progress, run_batch
from imgnav.api.evaluate_geometry import (  # re-exported: eval horizons and relpose live there
    HorizonEval,
    PairRotation,
    RelposeEval,
    eval_horizons_session,
    eval_pose_pairs,
    eval_relpose,
)
from imgnav.api.perception import OnFrame, SegmentOptions
from imgnav.errors import ExitCode, ImgnavError, InputError
from imgnav.evaluation.masks import MaskScore, MaskSummary, score_mask, summarise_masks
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.floor_adapt import KeptView, keep_view, learn_from_drive
from imgnav.perception.overlay import overlay_floor
from imgnav.session import Frame, Pose2D


@dataclass(frozen=True, slots=True)
class SegmentEval:
    """``eval segment``: per-frame scores and their summary."""

    method: str
    summary: MaskSummary
    scores: tuple[MaskScore, ...]
    failures: tuple[InputFailure, ...]
    worst: tuple[Path, ...]  # overlays of the worst frames, when asked for
    jobs: tuple[JobRow, ...] = ()  # sessions: one row per session (its job)
    exit_code: ExitCode = ExitCode.OK


# adaptation labels come from the floor views of about the last two stops (5 pans each): odometry
# drifts, so the floor seen longer ago is not where odometry puts it
ADAPT_VIEWS = 10

_Kept = tuple[MaskScore, Frame, np.ndarray, np.ndarray]  # a score, its frame, (H, W) bool mask and truth


@dataclass(frozen=True, slots=True)
class _SessionScores:
    """One session's job: its frames' scores, and the frames a --worst picture may need."""

    scores: tuple[MaskScore, ...]
    kept: tuple[_Kept, ...]


def _worst_overlays(out: Path | None, count: int, scored: list[_Kept]) -> tuple[Path, ...]:
    if out is None or count <= 0:
        return ()
    paths: list[Path] = []
    for score, frame, mask, truth in sorted(scored, key=lambda t: t[0].iou)[:count]:
        picture = overlay_floor(frame.image, mask, label=f"{frame.frame_id} IoU {score.iou:.2f}")
        edges = truth ^ np.roll(truth, 1, axis=0)  # the true boundary, in yellow
        picture[edges] = (0, 255, 255)
        paths.append(write_image(out / f"worst-{len(paths):02d}-{frame.frame_id}.jpg", picture))
    return tuple(paths)


def eval_segment_sessions(sessions: list[Path], options: SegmentOptions, worst_out: Path | None = None,
                          worst: int = 0, executor: Executor | None = None,
                          on_progress: Progress | None = None) -> SegmentEval:  # fmt: skip
    """Score several sessions together, one job each: the summary's clips are the sessions.

    Args:
        sessions: MCAP sessions with ``/ground_truth/floor_mask``; globs are expanded.
        options: the segmentation to score.
        worst_out: folder for overlays of the ``worst`` lowest-IoU frames (None: none).
        worst: how many worst frames to draw.
        executor: where the jobs run (default: in process).
        on_progress: (sessions finished, all sessions) after each.

    Returns:
        The summary over every scored session's frames, in input order (whatever the executor);
        a session that fails (damaged, no true masks) adds a failure and a failed row, no scores.
    """
    keep = worst if worst_out is not None else 0
    jobs = [Job(str(path), _score_session, (path, options, keep), cost=float(input_bytes(path)))
            for path in expand_inputs(sessions)]  # fmt: skip
    batch = run_batch(jobs, executor, on_progress=on_progress)
    scores: list[MaskScore] = []
    kept: list[_Kept] = []
    clip_of_frame: dict[str, str] = {}
    for result in batch.results:
        if result.status is not JobStatus.DONE:
            continue
        clip = Path(result.source).stem
        for score in result.value.scores:
            key = f"{clip}/{score.frame_id}"
            scores.append(MaskScore(key, score.iou, score.precision, score.recall))
            clip_of_frame[key] = clip
        kept.extend(result.value.kept)
    summary = summarise_masks(scores, clip=lambda fid: clip_of_frame[fid])
    failures = tuple(InputFailure(r.source, line) for r in batch.results for line in r.messages)
    method = f"{options.method} adapted" if options.adapt else str(options.method)
    return SegmentEval(method, summary, tuple(scores), failures, _worst_overlays(worst_out, worst, kept),
                       batch.rows(), batch.exit_code)  # fmt: skip


def _score_session(session: Path, options: SegmentOptions, worst: int) -> JobOutput:
    """One session's job (module-level: it pickles): its scores and its ``worst`` lowest-IoU frames."""
    scores: list[MaskScore] = []
    kept: list[_Kept] = []
    for score, frame, mask, truth in _session_scores(session, options):
        scores.append(score)
        if worst > 0:
            kept.append((score, Frame(frame.frame_id, frame.stamp_ns, frame.image), mask, truth))
    # the batch's worst frames are among each session's worst (a stable sort keeps the ties' order)
    lowest = tuple(sorted(kept, key=lambda t: t[0].iou)[:worst])
    return JobOutput(len(scores), (), _SessionScores(tuple(scores), lowest))


def _session_scores(session: Path, options: SegmentOptions) -> Iterator[_Kept]:
    model: FloorModel | None = None
    found = False
    views: deque[KeptView] = deque(maxlen=ADAPT_VIEWS)
    last_odom: Pose2D | None = None
    half_width = options.robot.radius_m
    for frame in open_session(session, options.selection).frames():
        if options.adapt and frame.odom is not None:  # learn from the drive since the last frame, before this one
            if last_odom is not None and model is not None and views:
                driven = learn_from_drive(model.driven, views, last_odom, frame.odom, half_width, options.params.floor)
                model = dataclasses.replace(model, driven=driven)
            last_odom = frame.odom
        truth = frame.truth.floor_mask if frame.truth is not None else None
        if truth is None or (options.floor_views_only and frame.head is not None and frame.head.tilt_rad <= 0.0175):
            continue
        result = segment_floor(frame.image, None if options.independent else model, options.params.floor,
                               options.method)  # fmt: skip
        model = result.model
        found = True
        if (options.adapt and result.probability is not None and frame.calibration is not None
                and frame.head is not None and frame.odom is not None and frame.head.tilt_rad > 0.0175):  # fmt: skip
            views.append(keep_view(frame.image, result.probability, frame.calibration, frame.head,
                                   options.robot.camera_height_m, frame.odom))  # fmt: skip
        yield score_mask(result.mask, truth, frame.frame_id), frame, result.mask, truth
    if not found:
        msg = f"{session}: no frame has a true floor mask (/ground_truth/floor_mask); record with 'imgnav sim record'"
        raise InputError(msg)


def eval_segment_images(images: Path, masks: Path, options: SegmentOptions, worst_out: Path | None = None,
                        worst: int = 0, on_frame: OnFrame | None = None) -> SegmentEval:  # fmt: skip
    """Score photos against labelled masks (MASKS/NAME.png, 255 = floor), each photo on its own."""
    scores: list[MaskScore] = []
    failures: list[InputFailure] = []
    kept: list[_Kept] = []
    for path in list_images(images):
        try:
            photo = read_image(path)
            label = next((p for p in (masks / f"{path.stem}.png", masks / path.name) if p.exists()), None)
            if label is None:
                msg = f"{path.name}: no mask {path.stem}.png in {masks}"
                raise InputError(msg)
            truth = read_image(label).image[:, :, 0] > 127
            result = segment_floor(photo.image, None, options.params.floor, options.method)
            score = score_mask(result.mask, truth, path.stem)
        except ImgnavError as err:
            failures.append(InputFailure(str(path), str(err)))
            continue
        scores.append(score)
        if worst_out is not None:
            kept.append((score, Frame(path.stem, 0, photo.image), result.mask, truth))
        if on_frame is not None:
            on_frame(path.stem)
    code = ExitCode.PARTIAL if failures else ExitCode.OK
    return SegmentEval(str(options.method), summarise_masks(scores), tuple(scores), tuple(failures),
                       _worst_overlays(worst_out, worst, kept), exit_code=code)  # fmt: skip


__all__ = ["HorizonEval", "PairRotation", "RelposeEval", "SegmentEval", "eval_horizons_session", "eval_pose_pairs",
           "eval_relpose", "eval_segment_images", "eval_segment_sessions"]  # fmt: skip
