"""Real RGB-D frames with poses (../shared/data/pose-pairs): the five-point relative rotation of
the consecutive pairs lies within 2 deg of the given poses (the issue asks it of 1-2, 3-4, 4-5;
2-3 meets it too). The map's default feature and essential-matrix params are used. Skips when
the shared data is absent.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np
import pytest

from imgnav.graph.features import SiftExtractor, descriptor_matrix, ratio_matches
from imgnav.graph.relpose import essential_pose
from imgnav.params import FeatureParams, RelposeParams
from imgnav.session.calibration import CameraCalibration, DistortionModel, normalised_from_pixels

DATA = Path(__file__).resolve().parents[3] / "shared" / "data" / "pose-pairs" / "ch5_rgbd"
K = np.array([[518.0, 0.0, 325.5], [0.0, 519.0, 253.5], [0.0, 0.0, 1.0]])
CALIB = CameraCalibration(640, 480, K, np.zeros(0), DistortionModel.NONE)

pytestmark = pytest.mark.skipif(not DATA.is_dir(), reason="../shared/data/pose-pairs is absent")


def _quat_to_matrix(qx: float, qy: float, qz: float, qw: float) -> np.ndarray:
    return np.array([
        [1 - 2 * (qy * qy + qz * qz), 2 * (qx * qy - qz * qw), 2 * (qx * qz + qy * qw)],
        [2 * (qx * qy + qz * qw), 1 - 2 * (qx * qx + qz * qz), 2 * (qy * qz - qx * qw)],
        [2 * (qx * qz - qy * qw), 2 * (qy * qz + qx * qw), 1 - 2 * (qx * qx + qy * qy)],
    ])  # fmt: skip


def _rotation_deg(r: np.ndarray) -> float:
    return math.degrees(math.acos(float(np.clip((np.trace(r) - 1.0) / 2.0, -1.0, 1.0))))


def _frames() -> tuple[list[np.ndarray], list[np.ndarray]]:
    rows = [list(map(float, line.split())) for line in (DATA / "pose.txt").read_text().splitlines() if line.strip()]
    rotations = [_quat_to_matrix(*row[3:7]) for row in rows]  # camera-to-world
    images = [cv2.imread(str(DATA / "color" / f"{i}.png")) for i in range(1, len(rows) + 1)]
    return images, rotations


@pytest.mark.parametrize("first", [1, 2, 3, 4])
def test_relative_rotation_within_2_deg(first: int) -> None:
    images, rotations = _frames()
    features = FeatureParams()
    extract = SiftExtractor(features)
    fa, fb = extract(images[first - 1]), extract(images[first])
    pairs = ratio_matches(descriptor_matrix(fa, features.root_sift), descriptor_matrix(fb, features.root_sift),
                          features.ratio)
    xa = normalised_from_pixels(fa.points[pairs[:, 0]], CALIB)
    xb = normalised_from_pixels(fb.points[pairs[:, 1]], CALIB)
    found = essential_pose(xa, xb, CALIB.fx, RelposeParams())
    assert found is not None
    r_est, _t, inliers = found
    r_true = rotations[first].T @ rotations[first - 1]  # x_b = R x_a: camera a to camera b
    error = _rotation_deg(r_est.T @ r_true)
    true_angle = _rotation_deg(r_true)
    assert inliers >= 30
    assert true_angle > 2.0  # the pair really rotates: the check is not trivially met by the identity
    assert error <= 2.0, f"pair {first}-{first + 1}: rotation error {error:.2f} deg (true {true_angle:.1f} deg)"
