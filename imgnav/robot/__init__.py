"""The robot: its interface (:class:`Robot`, :class:`Motion`) and its model (:class:`RobotModel`).

Control loops, the simulator and the serial driver meet here; this package imports only the
session model, so ``imgnav.control`` never needs ``imgnav.sim``.
"""

from imgnav.robot.interface import Motion, Robot
from imgnav.robot.model import RobotModel
from imgnav.robot.station import MarkerGeometry

__all__ = ["MarkerGeometry", "Motion", "Robot", "RobotModel"]
