"""The station's ArUco marker in the robot frame: the final approach of homing ([M07] III-C).

[M07] ends homing at the vertex from which the charging station is seen; the robot then docks by
the station's pattern. Here the pattern is the DICT_4X4_50 marker on the station's front face
(:mod:`imgnav.graph.station`); its metric size follows from how the face is drawn
(``imgnav.sim.station_marker.marker_from_station`` in the simulator, ``--marker`` on a robot),
and ``cv2.solvePnP`` (IPPE, four coplanar corners) gives its pose.

Frames: camera x right, y down, z forward; robot x forward, y left, z up, the camera centre on
the pan-tilt axes above the robot origin (as in the simulator).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.relpose import camera_to_robot
from imgnav.robot import MarkerGeometry
from imgnav.session.calibration import CameraCalibration

_DETECTOR = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                    cv2.aruco.DetectorParameters())  # fmt: skip


@dataclass(frozen=True, slots=True)
class MarkerSighting:
    """The marker seen from the robot: its centre and outward normal in the robot frame.

    Attributes:
        x_m, y_m: the marker centre (on the station's front face), robot frame.
        normal_rad: bearing of the face's outward normal (pointing at the robot side), robot frame.
        range_m: planar distance to the centre.
    """

    x_m: float
    y_m: float
    normal_rad: float

    @property
    def range_m(self) -> float:
        return math.hypot(self.x_m, self.y_m)


def robot_from_camera(pan_rad: float, tilt_rad: float) -> NDArray[np.float64]:
    """(3, 3) rotation: a tilted (down positive) and panned camera's axes in the robot frame."""
    c, s = math.cos(tilt_rad), math.sin(tilt_rad)
    tilt = np.array([[1.0, 0.0, 0.0], [0.0, c, s], [0.0, -s, c]], dtype=np.float64)
    return camera_to_robot(pan_rad) @ tilt


def sight_marker(image_bgr: NDArray[np.uint8], calib: CameraCalibration, pan_rad: float, tilt_rad: float,
                 geometry: MarkerGeometry, marker_id: int) -> MarkerSighting | None:  # fmt: skip
    """The marker's pose in the robot frame from one image, or None when it is not seen.

    Args:
        image_bgr: (H, W, 3) uint8 image.
        calib: the camera's intrinsics (and distortion).
        pan_rad, tilt_rad: the head angles of the image (left +, down +).
        geometry: the marker's metric size (``imgnav.sim.station_marker.marker_from_station`` in the
            simulator, ``--marker`` on a robot).
        marker_id: the station's DICT_4X4_50 id (-1: the first marker seen).
    """
    grey = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY) if image_bgr.ndim == 3 else image_bgr
    corners, ids, _rejected = _DETECTOR.detectMarkers(grey)
    found: object = ids  # None when no marker is seen (OpenCV's stubs say otherwise)
    if found is None:
        return None
    hits = [i for i, found in enumerate(np.asarray(ids).ravel()) if marker_id < 0 or int(found) == marker_id]
    if not hits:
        return None
    image_points = np.asarray(corners[hits[0]], np.float64).reshape(4, 2)
    hw, hh = geometry.width_m / 2.0, geometry.height_m / 2.0
    # ArUco corner order: top-left, top-right, bottom-right, bottom-left; marker x right, y up, z out
    object_points = np.array([[-hw, hh, 0.0], [hw, hh, 0.0], [hw, -hh, 0.0], [-hw, -hh, 0.0]], np.float64)
    ok, rvec, tvec = cv2.solvePnP(object_points, image_points, calib.K, calib.D, flags=cv2.SOLVEPNP_IPPE)
    if not ok:
        return None
    rot, _ = cv2.Rodrigues(rvec)
    to_robot = robot_from_camera(pan_rad, tilt_rad)
    centre = to_robot @ np.asarray(tvec, np.float64).reshape(3)
    normal = to_robot @ np.asarray(rot, np.float64)[:, 2]
    return MarkerSighting(float(centre[0]), float(centre[1]), math.atan2(float(normal[1]), float(normal[0])))


__all__ = ["MarkerGeometry", "MarkerSighting", "robot_from_camera", "sight_marker"]
