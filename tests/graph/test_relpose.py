"""Relative poses from the five-point essential matrix: synthetic scenes with known motion, real OpenCV geometry."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imgnav.graph.model import PoseSource, RelativePose
from imgnav.graph.relpose import PairPose, camera_to_robot, fuse, pair_pose
from imgnav.params import RelposeParams
from imgnav.session.model import Pose2D

F_PX = 277.0


def _project(points_w: np.ndarray, pose: Pose2D, pan: float, height: float = 0.4) -> tuple[np.ndarray, np.ndarray]:
    """Normalised image points of world points seen from a robot pose at a pan, and the visible mask."""
    c = camera_to_robot(pan)
    cy, sy = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    r_wr = np.array([[cy, -sy, 0.0], [sy, cy, 0.0], [0.0, 0.0, 1.0]])
    cam = (points_w - [pose.x_m, pose.y_m, height]) @ (r_wr @ c)  # rows: X_c = C^T R^T (X - o)
    visible = cam[:, 2] > 0.3
    xy = cam[:, :2] / cam[:, 2:3]
    visible &= (np.abs(xy[:, 0]) < 0.6) & (np.abs(xy[:, 1]) < 0.45)
    return xy, visible


def test_camera_to_robot_is_a_rotation_looking_along_the_pan() -> None:
    for pan in (0.0, math.radians(45.0), -math.radians(120.0)):
        c = camera_to_robot(pan)
        assert np.allclose(c @ c.T, np.eye(3)) and math.isclose(np.linalg.det(c), 1.0)
        assert np.allclose(c @ [0.0, 0.0, 1.0], [math.cos(pan), math.sin(pan), 0.0])  # optical axis
        assert np.allclose(c @ [0.0, 1.0, 0.0], [0.0, 0.0, -1.0])  # image y is down


@pytest.mark.parametrize(("pan_a", "pan_b", "b"), [
    (0.0, 0.0, Pose2D(0.5, 0.0, 0.0)),  # straight ahead
    (math.radians(90.0), math.radians(90.0), Pose2D(0.4, 0.2, math.radians(10.0))),  # side view
    (math.radians(45.0), math.radians(0.0), Pose2D(0.3, -0.3, math.radians(45.0))),  # turned by 45 deg
])  # fmt: skip
def test_pair_pose_recovers_the_robot_motion(pan_a: float, pan_b: float, b: Pose2D) -> None:
    rng = np.random.default_rng(3)
    points = np.column_stack([rng.uniform(-6, 6, 4000), rng.uniform(-6, 6, 4000), rng.uniform(0.0, 2.5, 4000)])
    points = points[np.hypot(points[:, 0], points[:, 1]) > 2.0]
    a = Pose2D(0.0, 0.0, 0.0)
    xa, va = _project(points, a, pan_a)
    xb, vb = _project(points, b, pan_b)
    both = va & vb
    assert both.sum() > 50
    noise = rng.normal(0.0, 0.3 / F_PX, (int(both.sum()), 2))
    est = pair_pose(xa[both] + noise, xb[both], pan_a, pan_b, F_PX, RelposeParams())
    assert est is not None
    true = RelativePose.between(a, b)
    yaw, direction, inliers = est
    assert inliers > 0.9 * both.sum()
    assert abs(math.degrees(yaw - true.yaw_rad)) < 0.5
    assert abs(math.degrees(direction - true.direction_rad)) < 3.0


def _pp(yaw_deg: float, dir_deg: float, inliers: int) -> PairPose:
    return PairPose(0, 0, math.radians(yaw_deg), math.radians(dir_deg), inliers, inliers)


def test_fuse_drops_estimates_that_contradict_odometry_and_averages_the_consensus() -> None:
    prior = RelativePose(math.radians(2.0), 0.0, 0.5)
    estimates = [_pp(1.0, 0.0, 100), _pp(2.0, 4.0, 100), _pp(40.0, 90.0, 500)]  # the last is a wrong solution
    fused = fuse(estimates, prior, RelposeParams())
    assert fused.source == PoseSource.ESSENTIAL
    assert math.degrees(fused.pose.yaw_rad) == pytest.approx(1.5, abs=1e-6)
    assert math.degrees(fused.pose.direction_rad) == pytest.approx(2.0, abs=1e-6)
    assert fused.pose.distance_m == 0.5 and fused.inliers == 200


def test_fuse_falls_back_to_odometry_without_estimates_and_keeps_rotation_at_short_baselines() -> None:
    prior = RelativePose(math.radians(30.0), math.radians(10.0), 0.5)
    assert fuse([], prior, RelposeParams()).source == PoseSource.ODOMETRY
    assert fuse([], prior, RelposeParams()).pose == prior
    short = RelativePose(math.radians(30.0), math.radians(10.0), 0.01)
    fused = fuse([_pp(31.0, 80.0, 50)], short, RelposeParams())
    assert math.degrees(fused.pose.yaw_rad) == pytest.approx(31.0)
    assert fused.pose.direction_rad == short.direction_rad  # no direction from a 1 cm baseline


def test_relative_pose_inverse_and_between_agree() -> None:
    a, b = Pose2D(1.0, 2.0, 0.3), Pose2D(1.5, 1.0, -1.2)
    ab, ba = RelativePose.between(a, b), RelativePose.between(b, a)
    inv = ab.inverse()
    assert inv.yaw_rad == pytest.approx(ba.yaw_rad) and inv.direction_rad == pytest.approx(ba.direction_rad)
    assert inv.distance_m == pytest.approx(ba.distance_m)
