"""[M07] III-C: "the charging station is visible from this view", by its ArUco marker.

The AIBO recognises its station by a built-in visual pattern; the simulator's station plate (and
a real one) carries an ArUco marker of ``DICT_4X4_50``, found with OpenCV's detector.
"""

from __future__ import annotations

import cv2
import numpy as np
from numpy.typing import NDArray

_DETECTOR = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50),
                                    cv2.aruco.DetectorParameters())  # fmt: skip


def station_markers(image_bgr: NDArray[np.uint8]) -> list[int]:
    """The ids of the DICT_4X4_50 markers seen in an image."""
    grey = cv2.cvtColor(image_bgr, cv2.COLOR_BGR2GRAY) if image_bgr.ndim == 3 else image_bgr
    _corners, ids, _rejected = _DETECTOR.detectMarkers(grey)
    return [] if ids is None else sorted(int(i) for i in np.asarray(ids).ravel())


def sees_station(image_bgr: NDArray[np.uint8], marker_id: int) -> bool:
    """True when the station's marker (``marker_id``; -1: any marker) is in the image."""
    ids = station_markers(image_bgr)
    return bool(ids) if marker_id < 0 else marker_id in ids


__all__ = ["sees_station", "station_markers"]
