"""Relative pose of two nodes from the five-point essential matrix, scale from odometry ([S08] II-C).

For a pair of zero-tilt views (node a at pan alpha_a, node b at pan alpha_b) the essential matrix
is fitted with OpenCV's USAC_MAGSAC (about 10x faster and more accurate than plain RANSAC on our
runs), decomposed with ``cv2.recoverPose`` into ``x_b = R x_a + t`` (camera frames), and carried
into the robot frames: with ``C(alpha)`` the camera-to-robot rotation at pan alpha (the camera
centre sits on the pan axis above the robot origin, as in the simulator and [S08] Fig. 2),

    R_ab = C(alpha_a) R^T C(alpha_b)^T,        p_ab ~ -C(alpha_a) R^T t   (up to scale).

The planar yaw of ``R_ab`` and the bearing of ``p_ab`` are what an edge keeps; ``||T||`` comes
from odometry. Several view pairs of a node pair (the ones odometry says look the same way) each
give an estimate; the edge takes the inlier-weighted circular mean of those that agree with the
best one.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.features import descriptor_matrix, ratio_matches
from imgnav.graph.model import Node, PoseSource, RelativePose
from imgnav.params import FeatureParams, RelposeParams
from imgnav.session.calibration import CameraCalibration, normalised_from_pixels

AGREE_YAW_RAD = math.radians(3.0)  # view-pair estimates agree when their yaws are this close
AGREE_DIRECTION_RAD = math.radians(15.0)  # ... and their translation directions this close


def camera_to_robot(pan_rad: float) -> NDArray[np.float64]:
    """``C(alpha)``: camera axes (x right, y down, z forward) in the robot frame (x fwd, y left, z up)."""
    c, s = math.cos(pan_rad), math.sin(pan_rad)
    return np.array([[s, 0.0, c], [-c, 0.0, s], [0.0, -1.0, 0.0]], dtype=np.float64)


@dataclass(frozen=True, slots=True)
class PairPose:
    """The relative robot pose one view pair gives (translation up to scale)."""

    view_a: int
    view_b: int
    yaw_rad: float
    direction_rad: float
    inliers: int
    matches: int


@dataclass(frozen=True, slots=True)
class NodePose:
    """The fused relative pose of two nodes and what it rests on."""

    pose: RelativePose
    source: PoseSource
    inliers: int
    view_a: int
    view_b: int
    pairs: tuple[PairPose, ...]


def essential_pose(xa: NDArray[np.float64], xb: NDArray[np.float64], focal_px: float, params: RelposeParams
                   ) -> tuple[NDArray[np.float64], NDArray[np.float64], int] | None:  # fmt: skip
    """Camera motion ``x_b = R x_a + t`` (|t| = 1) from matched normalised points, or None.

    The five-point essential matrix with USAC_MAGSAC ([S08] II-C, ref. [14]), decomposed by
    ``cv2.recoverPose`` (the cheirality check picks the one of four solutions with points in front).

    Returns:
        (R (3, 3), t (3,), inliers) when at least ``params.min_inliers`` points support it.
    """
    if len(xa) < max(params.min_inliers, 5):
        return None
    try:
        e, mask = cv2.findEssentialMat(xa, xb, np.eye(3), method=cv2.USAC_MAGSAC, prob=params.ransac_confidence,
                                       threshold=params.ransac_threshold_px / focal_px)  # fmt: skip
    except cv2.error:  # USAC asserts on degenerate point sets: no pose from this pair
        return None
    if e is None or e.shape != (3, 3) or mask is None:
        return None
    inliers, r, t, _mask = cv2.recoverPose(e, xa, xb, np.eye(3), mask=mask.copy())
    if inliers < params.min_inliers:
        return None
    return np.asarray(r, np.float64), np.asarray(t, np.float64).reshape(3), int(inliers)


def pair_pose(xa: NDArray[np.float64], xb: NDArray[np.float64], pan_a: float, pan_b: float, focal_px: float,
              params: RelposeParams) -> tuple[float, float, int] | None:  # fmt: skip
    """(yaw, direction, inliers) of robot b in robot a from matched normalised points, or None."""
    found = essential_pose(xa, xb, focal_px, params)
    if found is None:
        return None
    r, t, inliers = found
    ca, cb = camera_to_robot(pan_a), camera_to_robot(pan_b)
    r_ab = ca @ r.T @ cb.T
    p_ab = -(ca @ r.T @ t)
    yaw = math.atan2(r_ab[1, 0], r_ab[0, 0])
    return yaw, math.atan2(p_ab[1], p_ab[0]), inliers


def view_pairs(a: Node, b: Node, yaw_prior_rad: float | None) -> list[tuple[int, int]]:
    """View pairs likely to look at the same scene: b's view nearest to each of a's rotated by the prior.

    Without a prior (no odometry) every pair is tried.
    """
    if yaw_prior_rad is None:
        return [(i, j) for i in range(len(a.views)) for j in range(len(b.views))]
    pairs = []
    for i, va in enumerate(a.views):
        want = va.pan_rad - yaw_prior_rad  # b's pan that looks where a's view looks
        diffs = [abs(_wrap(vb.pan_rad - want)) for vb in b.views]
        if diffs:
            pairs.append((i, int(np.argmin(diffs))))
    return pairs


def node_pose(a: Node, b: Node, calib: CameraCalibration, features: FeatureParams, params: RelposeParams,
              prior: RelativePose | None) -> NodePose:  # fmt: skip
    """The relative pose ``T_a_b`` of two nodes ([S08] II-C); odometry alone when the geometry fails.

    Args:
        a, b: the nodes (their views and features).
        calib: the camera's intrinsics (shared by both nodes).
        features: matching params (ratio, RootSIFT).
        params: essential-matrix params.
        prior: odometry's relative pose: picks the view pairs and gives the scale; None when
            there is no odometry (every view pair is tried and the scale is unknown, 0).
    """
    estimates: list[PairPose] = []
    for i, j in view_pairs(a, b, prior.yaw_rad if prior is not None else None):
        fa, fb = a.views[i].features, b.views[j].features
        m = ratio_matches(descriptor_matrix(fa, features.root_sift), descriptor_matrix(fb, features.root_sift),
                          features.ratio)  # fmt: skip
        if len(m) < params.min_inliers:
            continue
        xa = normalised_from_pixels(fa.points[m[:, 0]], calib)
        xb = normalised_from_pixels(fb.points[m[:, 1]], calib)
        est = pair_pose(xa, xb, a.views[i].pan_rad, b.views[j].pan_rad, calib.fx, params)
        if est is not None:
            estimates.append(PairPose(i, j, est[0], est[1], est[2], len(m)))
    return fuse(estimates, prior, params)


def fuse(estimates: list[PairPose], prior: RelativePose | None, params: RelposeParams) -> NodePose:
    """One relative pose from the view pairs' estimates.

    Estimates whose yaw is farther than ``params.max_prior_yaw_rad`` from odometry's are dropped
    (a wrong essential matrix, e.g. from a repeated texture); of the rest, the one with the largest
    inlier support (the inliers of all estimates agreeing with it) wins, and the agreeing ones are
    averaged, inlier-weighted. The scale is odometry's distance. With no estimate, or a baseline
    too short for a translation direction, odometry gives what the geometry cannot.
    """
    distance = prior.distance_m if prior is not None else 0.0
    if prior is not None:
        estimates = [p for p in estimates if abs(_wrap(p.yaw_rad - prior.yaw_rad)) <= params.max_prior_yaw_rad]
    if not estimates:
        fallback = prior or RelativePose(0.0, 0.0, 0.0)
        return NodePose(fallback, PoseSource.ODOMETRY, 0, -1, -1, ())

    def agreeing(ref: PairPose) -> list[PairPose]:
        return [p for p in estimates if abs(_wrap(p.yaw_rad - ref.yaw_rad)) < AGREE_YAW_RAD
                and abs(_wrap(p.direction_rad - ref.direction_rad)) < AGREE_DIRECTION_RAD]  # fmt: skip

    best = max(estimates, key=lambda ref: (sum(p.inliers for p in agreeing(ref)), ref.inliers))
    group = agreeing(best)
    w = np.array([p.inliers for p in group], dtype=np.float64)
    yaw = _circular_mean([p.yaw_rad for p in group], w)
    if prior is not None and prior.distance_m < params.min_baseline_m:
        # rotation is still defined at a short baseline; the direction is not
        return NodePose(RelativePose(yaw, prior.direction_rad, distance), PoseSource.ESSENTIAL, int(w.sum()),
                        best.view_a, best.view_b, tuple(estimates))  # fmt: skip
    direction = _circular_mean([p.direction_rad for p in group], w)
    return NodePose(RelativePose(yaw, direction, distance), PoseSource.ESSENTIAL, int(w.sum()), best.view_a,
                    best.view_b, tuple(estimates))  # fmt: skip


def _circular_mean(angles: list[float], weights: NDArray[np.float64]) -> float:
    a = np.asarray(angles)
    return float(math.atan2(float((weights * np.sin(a)).sum()), float((weights * np.cos(a)).sum())))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


__all__ = ["NodePose", "PairPose", "camera_to_robot", "essential_pose", "fuse", "node_pose", "pair_pose", "view_pairs"]
