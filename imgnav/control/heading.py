"""The odometry heading's drift since the robot stood at a node, measured from one view.

Wheel odometry's heading drifts with every turn (a corridor run of the simulator drifts ten degrees
and more), and a route driven back on odometry alone then misses its nodes sideways by half a metre
and more: into a wall. The map's nodes keep their panorama's SIFT features ([S08] II-C); near a
node, one zero-tilt view matched against the stored view facing the same way gives the true change
of heading since then: a scene point seen at bearing b_then from the node and b_now from here
(both in the robot frame) satisfies yaw_now + b_now = yaw_then + b_then when it is far compared with
the distance between the two places, so the median of b_then - b_now over the matches is the true
turn. Its difference from the odometry's turn is the drift, which the route follower takes out.
"""

from __future__ import annotations

import math

import numpy as np

from imgnav.control.servo_geometry import wrap
from imgnav.graph.features import SiftExtractor, descriptor_matrix, ratio_matches
from imgnav.graph.model import Features, MapGraph
from imgnav.params import Params
from imgnav.robot import Robot
from imgnav.session import CameraCalibration
from imgnav.session.calibration import normalised_from_pixels

MAX_SPREAD_RAD = math.radians(3.0)  # the matches' bearing differences must agree this well (median absolute
# deviation): a few times the bearing noise of a keypoint (0.2 deg a pixel at 320 px), far below a wrong match's


def heading_drift_rad(robot: Robot, graph: MapGraph, node: int, extract: SiftExtractor, params: Params,
                      pan_limit_rad: float = math.radians(170.0)) -> float | None:  # fmt: skip
    """(true turn - odometry turn) since the robot stood at ``node``, or None when it cannot be measured.

    The head is panned so that it faces where the node's stored view nearest the robot's own heading
    faced; one zero-tilt frame is taken and matched to that view.

    Args:
        robot: the robot, standing near the node.
        graph: the map; the node's views carry their pans and SIFT features, the node its odometry pose.
        node: the node's id.
        extract: SIFT (the map's parameters).
        params: the ratio test and RootSIFT settings (``features``); a view matched by fewer than
            ``localise.min_score`` matches ([M07] Eq. 4's "not localised") gives no measurement.
        pan_limit_rad: the head's pan range (+-).
    """
    stored = graph.nodes[node]
    if stored.odom is None or not stored.views:
        return None
    odom = robot.odometry()
    odom_turn = wrap(odom.yaw_rad - stored.odom.yaw_rad)
    pans = [wrap(view.pan_rad - odom_turn) for view in stored.views]  # the head pan that faces each view's way
    k = int(np.argmin(np.abs(pans)))
    if abs(pans[k]) > pan_limit_rad:
        return None
    frame = robot.capture(pans[k], 0.0)
    calib = frame.calibration or robot.calibration
    now = extract(frame.image)
    then = stored.views[k].features
    features = params.features
    matches = ratio_matches(descriptor_matrix(now, features.root_sift), descriptor_matrix(then, features.root_sift),
                            features.ratio)  # fmt: skip
    if len(matches) < params.localise.min_score:
        return None
    b_now = pans[k] + _bearings(now, matches[:, 0], calib)
    b_then = stored.views[k].pan_rad + _bearings(then, matches[:, 1], calib)
    turn = agreed_turn_rad(b_then - b_now)
    return None if turn is None else wrap(turn - odom_turn)


def agreed_turn_rad(differences_rad: np.ndarray) -> float | None:
    """The turn a view's matches agree on: the median of their bearing differences (then - now), or None when
    they spread more than ``MAX_SPREAD_RAD`` (median absolute deviation): too many wrong matches to trust."""
    turns = np.array([wrap(float(t)) for t in differences_rad])
    turn = float(np.median(turns))
    return None if float(np.median(np.abs(turns - turn))) > MAX_SPREAD_RAD else turn


def _bearings(features: Features, index: np.ndarray, calib: CameraCalibration) -> np.ndarray:
    """Robot-frame bearing offsets (left positive) of keypoints of a zero-tilt view, relative to its pan."""
    xy = normalised_from_pixels(features.keypoints[index, :2].astype(np.float64), calib)
    return np.arctan2(-xy[:, 0], 1.0)


__all__ = ["MAX_SPREAD_RAD", "agreed_turn_rad", "heading_drift_rad"]
