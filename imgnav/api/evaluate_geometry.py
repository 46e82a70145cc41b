"""``eval horizons`` and ``eval relpose``: the geometry stages against ground truth (range errors and
frontier precision/recall per stop; relative poses of a map's edges and of posed RGB-D pairs)."""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import read_image
from imgnav.adapters.map_store import load_map
from imgnav.adapters.mcap import open_session
from imgnav.adapters.pose_table import read_pose_lines
from imgnav.api.perception import HorizonOptions, OnFrame, session_stops
from imgnav.errors import InputError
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
from imgnav.perception.frontier import detect_frontiers
from imgnav.perception.horizon import merge_polar, polar_from_mask
from imgnav.session import Frame, PolarRange
from imgnav.session.calibration import CameraCalibration, normalised_from_pixels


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


__all__ = ["HorizonEval", "PairRotation", "RelposeEval", "eval_horizons_session", "eval_pose_pairs", "eval_relpose"]
