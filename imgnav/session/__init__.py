"""The session model: a time-ordered stream of camera frames with what the robot knew at each.

Pure data and pure functions; reading and writing files lives in ``imgnav.adapters``.
"""

from imgnav.session.calibration import CameraCalibration, DistortionModel
from imgnav.session.model import Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.session.summary import DamageReport, SessionInfo, TopicInfo

__all__ = [
    "CameraCalibration",
    "DamageReport",
    "DistortionModel",
    "Frame",
    "GroundTruth",
    "HeadAngles",
    "PolarRange",
    "Pose2D",
    "SessionInfo",
    "TopicInfo",
]
