"""The station's ArUco marker in the robot frame: the final approach of homing ([M07] III-C).

[M07] ends homing at the vertex from which the charging station is seen; the robot then docks by
the station's pattern. Here the pattern is the DICT_4X4_50 marker on the station's front face
(:mod:`imgnav.graph.station`); its metric size follows from how the face is drawn
(:func:`marker_from_station`), and ``cv2.solvePnP`` (IPPE, four coplanar corners) gives its pose.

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
from imgnav.session.calibration import CameraCalibration
from imgnav.sim.world import Station

_DETECTOR = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                    cv2.aruco.DetectorParameters())  # fmt: skip
_TEXTURE_LONG_PX = 320  # imgnav.sim.decals.LONG_SIDE_PX: the station texture's long side
_ASPECT_STEP = 0.05  # imgnav.sim.decals: texture aspect ratios are rounded to this


@dataclass(frozen=True, slots=True)
class MarkerGeometry:
    """The marker's metric size and where its centre sits.

    Attributes:
        width_m, height_m: the marker's outer black square, metres (the texture may stretch it a little).
        centre_height_m: the marker centre's height above the floor.
    """

    width_m: float
    height_m: float
    centre_height_m: float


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


def marker_from_station(station: Station) -> MarkerGeometry:
    """The marker's metric geometry as ``imgnav.sim`` draws it.

    The station's front face is a decal ``size_m`` wide and ``0.9 height_m`` tall, starting
    ``0.05 height_m`` above the floor (``imgnav.sim.scene``); its texture (long side 320 px,
    aspect rounded to 0.05) has a white square of 0.8 min(w, h) px holding a marker of 0.75 of that,
    both centred (``imgnav.sim.decals._paint_station``).
    """
    face_w, face_h, bottom = station.size_m, 0.9 * station.height_m, 0.05 * station.height_m
    aspect = max(_ASPECT_STEP, round(face_w / face_h / _ASPECT_STEP) * _ASPECT_STEP)
    w = _TEXTURE_LONG_PX if aspect >= 1.0 else max(8, round(_TEXTURE_LONG_PX * aspect))
    h = _TEXTURE_LONG_PX if aspect < 1.0 else max(8, round(_TEXTURE_LONG_PX / aspect))
    marker_px = int(0.75 * int(0.8 * min(w, h)))
    top_px = (h - marker_px) // 2
    centre_from_top = (top_px + marker_px / 2.0) / h
    return MarkerGeometry(marker_px / w * face_w, marker_px / h * face_h, bottom + face_h * (1.0 - centre_from_top))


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
        geometry: the marker's metric size (:func:`marker_from_station`).
        marker_id: the station's DICT_4X4_50 id.
    """
    grey = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY) if image_bgr.ndim == 3 else image_bgr
    corners, ids, _rejected = _DETECTOR.detectMarkers(grey)
    found: object = ids  # None when no marker is seen (OpenCV's stubs say otherwise)
    if found is None:
        return None
    hits = [i for i, found in enumerate(np.asarray(ids).ravel()) if int(found) == marker_id]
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


__all__ = ["MarkerGeometry", "MarkerSighting", "marker_from_station", "robot_from_camera", "sight_marker"]
