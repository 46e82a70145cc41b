"""Edge relative poses against ground truth: rotation, translation direction and scale errors."""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import Edge, PoseSource, RelativePose
from imgnav.session.model import Pose2D


@dataclass(frozen=True, slots=True)
class EdgeError:
    """One edge's errors; the translation direction is undefined (NaN) at a zero true baseline."""

    a: int
    b: int
    kind: str
    source: str
    inliers: int
    rotation_deg: float  # |theta_est - theta_true|
    direction_deg: float  # angle between estimated and true translation directions
    scale_m: float  # |T_est| - |T_true| (odometry scale)
    true_distance_m: float


@dataclass(frozen=True, slots=True)
class RelposeSummary:
    edges: int
    scored_directions: int
    median_rotation_deg: float
    median_direction_deg: float
    p90_rotation_deg: float
    p90_direction_deg: float
    median_abs_scale_m: float
    median_rel_scale: float
    essential_share: float


def _wrap_deg(angle_rad: float) -> float:
    return abs(math.degrees((angle_rad + math.pi) % (2.0 * math.pi) - math.pi))


def edge_error(edge: Edge, truth_a: Pose2D, truth_b: Pose2D, min_baseline_m: float = 0.05) -> EdgeError:
    """Compare an edge's ``T_a_b`` with the one the true poses give."""
    true = RelativePose.between(truth_a, truth_b)
    est = edge.pose
    direction = _wrap_deg(est.direction_rad - true.direction_rad) if true.distance_m >= min_baseline_m else math.nan
    return EdgeError(edge.a, edge.b, str(edge.kind), str(edge.source), edge.inliers,
                     _wrap_deg(est.yaw_rad - true.yaw_rad), direction, est.distance_m - true.distance_m,
                     true.distance_m)  # fmt: skip


def _pct(q: float, values: NDArray[np.float64]) -> float:
    return float(np.percentile(values, q)) if values.size else math.nan


def summarise(errors: list[EdgeError]) -> RelposeSummary:
    """Medians and 90th percentiles over the edges (directions only where the baseline is defined)."""
    if not errors:
        nan = math.nan
        return RelposeSummary(0, 0, nan, nan, nan, nan, nan, nan, nan)
    rot = np.array([e.rotation_deg for e in errors])
    dirs = np.array([e.direction_deg for e in errors if not math.isnan(e.direction_deg)])
    scale = np.array([e.scale_m for e in errors])
    rel = np.array([e.scale_m / e.true_distance_m for e in errors if e.true_distance_m >= 0.05])
    essential = sum(e.source == str(PoseSource.ESSENTIAL) for e in errors) / len(errors)
    return RelposeSummary(len(errors), int(dirs.size), _pct(50, rot), _pct(50, dirs), _pct(90, rot), _pct(90, dirs),
                          _pct(50, np.abs(scale)), _pct(50, np.abs(rel)), essential)  # fmt: skip




def quaternion_matrix(qx: float, qy: float, qz: float, qw: float) -> NDArray[np.float64]:
    """The rotation matrix of a unit quaternion (x, y, z, w)."""
    n = math.sqrt(qx * qx + qy * qy + qz * qz + qw * qw)
    x, y, z, w = qx / n, qy / n, qz / n, qw / n
    return np.array([
        [1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
        [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
        [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)],
    ])  # fmt: skip


def rotation_angle_deg(r: NDArray[np.float64]) -> float:
    """The angle of a rotation matrix, degrees."""
    return math.degrees(math.acos(float(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))


def camera_rotation_error_deg(r_est: NDArray[np.float64], r_wa: NDArray[np.float64], r_wb: NDArray[np.float64]
                              ) -> tuple[float, float]:  # fmt: skip
    """(error, true angle) of an estimated ``x_b = R x_a`` against camera-to-world rotations of a and b."""
    r_true = r_wb.T @ r_wa
    return rotation_angle_deg(r_est.T @ r_true), rotation_angle_deg(r_true)


__all__ = ["EdgeError", "RelposeSummary", "camera_rotation_error_deg", "edge_error", "quaternion_matrix",
           "rotation_angle_deg", "summarise"]  # fmt: skip
