"""Real RGB-D frames with poses (../shared/data/pose-pairs): the five-point relative rotation of
the consecutive pairs lies within 2 deg of the given poses (the issue asks it of 1-2, 3-4, 4-5;
2-3 meets it too), with the map's default feature and essential-matrix params. Skips when the
shared data is absent.
"""

from __future__ import annotations

import numpy as np
import pytest
from synthetic import shared

from imgnav.api.evaluate import eval_pose_pairs
from imgnav.evaluation.relpose import camera_rotation_error_deg, quaternion_matrix
from imgnav.session.calibration import CameraCalibration, DistortionModel

# the folder's README: fx=518.0 fy=519.0 cx=325.5 cy=253.5, no distortion
CALIB = CameraCalibration(640, 480, np.array([[518.0, 0.0, 325.5], [0.0, 519.0, 253.5], [0.0, 0.0, 1.0]]),
                          np.zeros(0), DistortionModel.NONE)  # fmt: skip


def test_consecutive_pairs_rotate_within_2_deg_of_the_given_poses() -> None:
    pairs = eval_pose_pairs(shared("pose-pairs", "ch5_rgbd"), CALIB)
    assert [p.first for p in pairs] == [1, 2, 3, 4]
    for p in pairs:
        assert p.inliers >= 30
        assert p.true_deg > 2.0  # the pair really rotates: the identity would not pass
        assert p.error_deg <= 2.0, f"pair {p.first}-{p.first + 1}: {p.error_deg:.2f} deg (true {p.true_deg:.1f})"


def test_rotation_error_is_zero_for_the_truth_and_the_angle_for_the_identity() -> None:
    r_wa = quaternion_matrix(0.0, 0.0, 0.0, 1.0)
    r_wb = quaternion_matrix(0.0, np.sin(np.radians(5.0)), 0.0, np.cos(np.radians(5.0)))  # 10 deg about y
    truth = r_wb.T @ r_wa
    assert camera_rotation_error_deg(truth, r_wa, r_wb) == pytest.approx((0.0, 10.0), abs=1e-6)
    assert camera_rotation_error_deg(np.eye(3), r_wa, r_wb)[0] == pytest.approx(10.0)
