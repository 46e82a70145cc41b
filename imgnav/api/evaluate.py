"""``imgnav eval``: score segmentation and horizons against ground truth (simulator or labelled photos)."""

from __future__ import annotations

import dataclasses
import math
from collections import deque
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.batch_files import expand_inputs, input_bytes
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import list_images, read_image, write_image
from imgnav.adapters.map_store import load_map
from imgnav.adapters.mcap import open_session
from imgnav.adapters.pose_table import read_pose_lines
from imgnav.api.batch import Executor, Job, JobOutput, JobStatus
from imgnav.api.batch_runner import JobRow, Progress, run_batch
from imgnav.api.perception import HorizonOptions, OnFrame, SegmentOptions, session_stops
from imgnav.errors import ExitCode, ImgnavError, InputError
from imgnav.evaluation.masks import MaskScore, MaskSummary, score_mask, summarise_masks
from imgnav.evaluation.ranges import match_frontiers, range_errors, restricted_to, visible_truth
from imgnav.evaluation.relpose import (
    EdgeError,
    RelposeSummary,
    camera_rotation_error_deg,
    edge_error,
    quaternion_matrix,
    summarise,
)
from imgnav.graph.features import SiftExtractor, descriptor_matrix, ratio_matches
from imgnav.graph.relpose import essential_pose
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.floor_adapt import KeptView, keep_view, learn_from_drive
from imgnav.perception.frontier import detect_frontiers
from imgnav.perception.horizon import merge_polar, polar_from_mask
from imgnav.perception.overlay import overlay_floor
from imgnav.session import Frame, PolarRange, Pose2D
from imgnav.session.calibration import CameraCalibration, normalised_from_pixels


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


@dataclass(frozen=True, slots=True)
class HorizonEval:
    """``eval horizons``: range errors and frontier precision/recall over a session's stops."""

    stops: int
    median_abs_error_m: float
    median_rel_error_near: float
    near_m: float
    frontier_precision: float
    frontier_recall: float
    frontiers_predicted: int
    frontiers_expected: int


def _visible_max(frame: Frame, options: HorizonOptions) -> PolarRange:
    """The farthest floor each column of this view can see: its top row projected on the floor."""
    assert frame.calibration is not None and frame.head is not None
    w = frame.calibration.width_px
    mask = np.zeros((frame.calibration.height_px, w), dtype=bool)
    mask[1:, :] = True  # floor up to (not including) the top row: the boundary is the top row
    return polar_from_mask(mask, frame.calibration, frame.head, options.robot.camera_height_m,
                           options.segment.params.horizon)  # fmt: skip


def eval_horizons_session(session: Path, options: HorizonOptions, near_m: float = 3.0,
                          on_frame: OnFrame | None = None) -> HorizonEval:  # fmt: skip
    """Predicted polar plots and frontiers per stop against those of the true ranges."""
    failures: list[InputFailure] = []
    params = options.segment.params
    abs_err: list[np.ndarray] = []
    rel_err: list[np.ndarray] = []
    tp = n_pred = n_true = stops = 0
    for stop in session_stops([session], options, failures, on_frame):
        obs = stop.observation
        truths = [f.truth.ranges for f in obs.floor_views if f.truth is not None and f.truth.ranges is not None]
        if len(truths) != len(obs.floor_views):
            continue
        visible = merge_polar([_visible_max(f, options) for f in obs.floor_views], params.horizon)
        truth = visible_truth(merge_polar(truths, params.horizon), visible)
        predicted = restricted_to(obs.polar, truth)
        errors = range_errors(predicted, truth, near_m)
        abs_err.append(errors.absolute_m)
        rel_err.append(errors.relative_near)
        match = match_frontiers(detect_frontiers(predicted, params.frontier), detect_frontiers(truth, params.frontier))
        tp, n_pred, n_true, stops = (
            tp + match.true_positives,
            n_pred + match.predicted,
            n_true + match.expected,
            stops + 1,
        )
    if failures:
        raise InputError(failures[0].message)
    if stops == 0:
        msg = f"{session}: no stop with true ranges (/ground_truth/range); record one with 'imgnav sim record'"
        raise InputError(msg)
    a, r = np.concatenate(abs_err), np.concatenate(rel_err)
    return HorizonEval(stops, float(np.median(a)) if a.size else float("nan"),
                       float(np.median(r)) if r.size else float("nan"), near_m,
                       tp / n_pred if n_pred else 1.0, tp / n_true if n_true else 1.0, n_pred, n_true)  # fmt: skip




@dataclass(frozen=True, slots=True)
class RelposeEval:
    """``eval relpose``: every edge's errors against the truth run, and their summary."""

    map_path: Path
    truth: Path
    summary: RelposeSummary
    edges: tuple[EdgeError, ...]
    unmatched_edges: int  # edges whose nodes' frames are not in the truth run


def eval_relpose(map_path: Path, truth_run: Path) -> RelposeEval:
    """Score each edge's relative pose against the ground-truth poses of the run its nodes came from.

    A node's true pose is the truth at its first view's stamp; views are matched to the run by stamp.

    Raises:
        InputError: the truth run has no ground-truth poses.
    """
    graph = load_map(map_path)
    session = open_session(truth_run)
    stamps = [node.views[0].stamp_ns for node in graph.nodes]
    truths = session.truth_at(stamps)
    if graph.nodes and not any(t is not None for t in truths):
        msg = f"{truth_run.name} has no ground-truth poses at the map's stamps; pass the run the map was built from"
        raise InputError(msg)
    errors, unmatched = [], 0
    for edge in graph.edges.values():
        ta, tb = truths[edge.a], truths[edge.b]
        if ta is None or tb is None:
            unmatched += 1
            continue
        errors.append(edge_error(edge, ta, tb))
    return RelposeEval(map_path, truth_run, summarise(errors), tuple(errors), unmatched)




@dataclass(frozen=True, slots=True)
class PairRotation:
    """One consecutive image pair: the five-point rotation against the given poses."""

    first: int  # 1-based index of the pair's first image
    matches: int
    inliers: int
    true_deg: float
    error_deg: float


def eval_pose_pairs(folder: Path, calibration: CameraCalibration, params: Params | None = None) -> list[PairRotation]:
    """Relative rotation of consecutive posed images (a folder with ``color/N.png`` and ``pose.txt``).

    Each pair goes through the map's own path: SIFT, ratio test, five-point essential matrix.

    Raises:
        InputError: the folder lacks ``pose.txt`` or an image.
    """
    p = params or Params()
    poses = read_pose_lines(folder / "pose.txt")
    extract = SiftExtractor(p.features)
    features = [extract(read_image(folder / "color" / f"{i}.png").image) for i in range(1, len(poses) + 1)]
    rotations = [quaternion_matrix(*q) for _t, q in poses]
    results = []
    for i in range(len(poses) - 1):
        fa, fb = features[i], features[i + 1]
        m = ratio_matches(descriptor_matrix(fa, p.features.root_sift), descriptor_matrix(fb, p.features.root_sift),
                          p.features.ratio)  # fmt: skip
        xa = normalised_from_pixels(fa.points[m[:, 0]], calibration)
        xb = normalised_from_pixels(fb.points[m[:, 1]], calibration)
        found = essential_pose(xa, xb, calibration.fx, p.relpose)
        if found is None:
            results.append(PairRotation(i + 1, len(m), 0, math.nan, math.nan))
            continue
        error, true = camera_rotation_error_deg(found[0], rotations[i], rotations[i + 1])
        results.append(PairRotation(i + 1, len(m), found[2], true, error))
    return results


__all__ = ["HorizonEval", "PairRotation", "RelposeEval", "SegmentEval", "eval_horizons_session", "eval_pose_pairs",
           "eval_relpose", "eval_segment_images", "eval_segment_sessions"]  # fmt: skip
