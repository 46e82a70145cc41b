"""Relative rotation of the real posed RGB-D pairs in ../shared/data/pose-pairs (skips when absent).

``python benchmarks/pose_pairs.py`` prints, per consecutive pair, the SIFT ratio-test matches, the
essential-matrix inliers, the true rotation and the error of the five-point estimate (degrees).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from imgnav.api.evaluate import eval_pose_pairs
from imgnav.session.calibration import CameraCalibration, DistortionModel

DATA = Path(__file__).resolve().parents[2] / "shared" / "data" / "pose-pairs" / "ch5_rgbd"
K = np.array([[518.0, 0.0, 325.5], [0.0, 519.0, 253.5], [0.0, 0.0, 1.0]])  # the folder's README


def main() -> None:
    if not DATA.is_dir():
        print(f"skipped: {DATA} is absent")
        return
    print(f"{'pair':<6} {'matches':>8} {'inliers':>8} {'true deg':>9} {'error deg':>10}")
    for p in eval_pose_pairs(DATA, CameraCalibration(640, 480, K, np.zeros(0), DistortionModel.NONE)):
        print(f"{p.first}-{p.first + 1:<4} {p.matches:>8} {p.inliers:>8} {p.true_deg:>9.2f} {p.error_deg:>10.2f}")


if __name__ == "__main__":
    main()
