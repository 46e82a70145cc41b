"""The geometry of [S08] II-D look-and-move: triangulate two stored views, P3P the current one.

[S08] II-D: "the features matched between the current view and the stored views of the next
node ... the two stored views, whose relative pose is known, triangulate the matched points; the
current camera pose then follows from 3-D to 2-D correspondences (P3P)". Here:

* the waypoint node ``w`` and a neighbour ``n`` (edge ``T_w_n``, odometry scale, [S08] II-C);
* :func:`points_from_views`: ``cv2.triangulatePoints`` of ``w``'s view and ``n``'s view looking
  the same way, giving 3-D points in ``w``'s robot frame (origin at the camera centre's height);
* :func:`pose_from_points`: ``cv2.solvePnPRansac`` (AP3P inside RANSAC, then Levenberg-Marquardt
  on the inliers) of the current image against those points, carried to the robot's planar pose
  in ``w``'s frame with ``C(pan)`` (:func:`imgnav.graph.relpose.camera_to_robot`).

Frames: robot x forward, y left, z up; camera x right, y down, z forward.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.features import descriptor_matrix, ratio_matches
from imgnav.graph.model import Features, MapGraph, PoseSource, RelativePose
from imgnav.graph.relpose import camera_to_robot
from imgnav.params import FeatureParams, ServoParams
from imgnav.session.calibration import CameraCalibration, normalised_from_pixels
from imgnav.session.model import Pose2D

MIN_PARALLAX_RAD = math.radians(1.0)  # rays closer than this in angle triangulate depth poorly
MAX_DEPTH_M = 20.0  # farther "points" are near-parallel rays, not structure


@dataclass(frozen=True, slots=True, eq=False)
class MapPoints:
    """3-D points of one waypoint view, triangulated with a neighbour's view.

    Attributes:
        node, view: the waypoint node and its view the points belong to.
        points_m: (P, 3) float64, the waypoint's robot frame, metres, origin at camera height.
        descriptors: (P, 128) float32 of the waypoint view's keypoints (matching form).
    """

    node: int
    view: int
    points_m: NDArray[np.float64]
    descriptors: NDArray[np.float32]

    def __len__(self) -> int:
        return int(self.points_m.shape[0])


def compose(a: Pose2D, b: Pose2D) -> Pose2D:
    """``a * b``: pose ``b`` (given in frame a) expressed in a's parent frame."""
    c, s = math.cos(a.yaw_rad), math.sin(a.yaw_rad)
    return Pose2D(a.x_m + c * b.x_m - s * b.y_m, a.y_m + s * b.x_m + c * b.y_m, wrap(a.yaw_rad + b.yaw_rad))


def pose_from_relative(rel: RelativePose) -> Pose2D:
    """An edge's ``T_a_b`` as a planar pose of b in a."""
    tx, ty = rel.translation
    return Pose2D(tx, ty, rel.yaw_rad)


def wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def _projection(pose: Pose2D, pan_rad: float) -> NDArray[np.float64]:
    """(3, 4) normalised projection ``[R_cw | -R_cw c]`` of a camera at ``pose`` (frame w), pan ``pan_rad``."""
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    r_wc = np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]) @ camera_to_robot(pan_rad)
    centre = np.array([pose.x_m, pose.y_m, 0.0])
    return np.hstack([r_wc.T, (-r_wc.T @ centre)[:, None]])


def points_from_views(graph: MapGraph, node: int, view: int, calib: CameraCalibration, features: FeatureParams,
                      params: ServoParams) -> MapPoints:  # fmt: skip
    """Triangulate ``node``'s view with the matching views of its neighbours (all edges with a pose).

    Each neighbour contributes the view whose pan looks most nearly where ``view`` looks; a point
    is kept when it lies in front of both cameras, reprojects within ``params.reprojection_px``
    in both and its rays meet at a useful angle. A waypoint keypoint is used once (first neighbour).

    Returns:
        The points (possibly none).
    """
    wv = graph.nodes[node].views[view]
    query = descriptor_matrix(wv.features, features.root_sift)
    xw = normalised_from_pixels(wv.features.points, calib)
    p_w = _projection(Pose2D(0.0, 0.0, 0.0), wv.pan_rad)
    taken = np.zeros(len(wv.features), dtype=bool)
    pts, rows = [], []
    for nb in graph.neighbours(node):
        edge = graph.edges[(min(node, nb), max(node, nb))]
        rel = edge.pose_from(node)
        if edge.source is not PoseSource.ESSENTIAL or rel.distance_m <= 0.0:
            continue
        others = graph.nodes[nb].views
        j = int(np.argmin([abs(wrap(v.pan_rad - (wv.pan_rad - rel.yaw_rad))) for v in others]))
        nf = others[j].features
        m = ratio_matches(query, descriptor_matrix(nf, features.root_sift), features.ratio)
        m = m[~taken[m[:, 0]]] if len(m) else m
        if len(m) < params.min_points:
            continue
        xa, xb = xw[m[:, 0]], normalised_from_pixels(nf.points[m[:, 1]], calib)
        p_n = _projection(pose_from_relative(rel), others[j].pan_rad)
        keep, xyz = _checked_triangulation(p_w, p_n, xa, xb, params.reprojection_px / calib.fx)
        pts.append(xyz[keep])
        rows.append(m[keep, 0])
        taken[m[keep, 0]] = True
    if not pts:
        return MapPoints(node, view, np.zeros((0, 3)), np.zeros((0, query.shape[1]), np.float32))
    idx = np.concatenate(rows)
    return MapPoints(node, view, np.concatenate(pts), query[idx])


def _checked_triangulation(pa: NDArray[np.float64], pb: NDArray[np.float64], xa: NDArray[np.float64],
                           xb: NDArray[np.float64], max_err: float
                           ) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:  # fmt: skip
    """(keep mask (M,), points (M, 3)) of ``cv2.triangulatePoints`` with cheirality, reprojection, parallax."""
    hom = cv2.triangulatePoints(pa, pb, xa.T.astype(np.float64), xb.T.astype(np.float64))
    w = hom[3]
    safe = np.where(np.abs(w) > 1e-12, w, 1e-12)
    xyz = (hom[:3] / safe).T
    keep = np.abs(w) > 1e-12
    centres = []
    for p, x in ((pa, xa), (pb, xb)):
        cam = (p[:, :3] @ xyz.T + p[:, 3:4]).T  # (M, 3) camera coordinates
        z = cam[:, 2]
        zs = np.where(z > 1e-9, z, 1e-9)
        err = np.hypot(cam[:, 0] / zs - x[:, 0], cam[:, 1] / zs - x[:, 1])
        keep &= (z > 1e-3) & (z < MAX_DEPTH_M) & (err < max_err)
        centres.append(-p[:, :3].T @ p[:, 3])
    ra, rb = xyz - centres[0], xyz - centres[1]
    cos = (ra * rb).sum(1) / np.maximum(np.linalg.norm(ra, axis=1) * np.linalg.norm(rb, axis=1), 1e-12)
    keep &= cos < math.cos(MIN_PARALLAX_RAD)
    return keep, xyz


def pose_from_points(query: Features, points: MapPoints, calib: CameraCalibration, pan_rad: float,
                     features: FeatureParams, params: ServoParams) -> tuple[Pose2D, int] | None:  # fmt: skip
    """The robot's planar pose in the waypoint's frame from one image taken at ``pan_rad``, or None.

    Args:
        query: the current image's SIFT features.
        points: the waypoint view's triangulated points.
        calib: intrinsics of the current camera.
        pan_rad: the head pan of the current image (zero tilt).
        features: matching params.
        params: minimum support and the RANSAC threshold.

    Returns:
        (pose of the robot in the waypoint's robot frame, PnP inliers), or None with too little support.
    """
    if len(points) < params.min_points or len(query) < params.min_points:
        return None
    m = ratio_matches(descriptor_matrix(query, features.root_sift), points.descriptors, features.ratio)
    if len(m) < params.min_points:
        return None
    obj = points.points_m[m[:, 1]].astype(np.float64)
    img = normalised_from_pixels(query.points[m[:, 0]], calib).astype(np.float64)
    try:
        ok, rvec, tvec, inl = cv2.solvePnPRansac(obj, img, np.eye(3), None, iterationsCount=300,
                                                 reprojectionError=params.reprojection_px / calib.fx,
                                                 confidence=0.999, flags=cv2.SOLVEPNP_AP3P)  # fmt: skip
    except cv2.error:
        return None
    if not ok or inl is None or len(inl) < params.min_inliers:
        return None
    keep = np.asarray(inl, dtype=np.intp).ravel()
    rvec, tvec = cv2.solvePnPRefineLM(obj[keep], img[keep], np.eye(3), None, rvec, tvec)
    rot, _ = cv2.Rodrigues(rvec)
    r_wc = np.asarray(rot, np.float64).T
    centre = -r_wc @ np.asarray(tvec, np.float64).reshape(3)
    r_wr = r_wc @ camera_to_robot(pan_rad).T  # the robot's axes in the waypoint frame
    return Pose2D(float(centre[0]), float(centre[1]), math.atan2(r_wr[1, 0], r_wr[0, 0])), len(keep)


__all__ = ["MapPoints", "compose", "points_from_views", "pose_from_points", "pose_from_relative", "wrap"]
