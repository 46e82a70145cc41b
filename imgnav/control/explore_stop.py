"""One exploration stop: floor views to a merged polar plot and frontiers, then the panorama ([S08] Fig. 3)."""

from __future__ import annotations

from dataclasses import dataclass

from imgnav.control.robot import Robot
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.frontier import Frontier, detect_frontiers
from imgnav.perception.horizon import merge_polar, polar_from_mask
from imgnav.session import Frame, HeadAngles, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.sim.record import panorama_pans_rad


@dataclass(frozen=True, slots=True)
class Observation:
    """What the robot saw at one stop.

    Attributes:
        odom: odometry pose at the stop.
        polar: merged d(theta) of the floor views, robot frame ([S08] II-B).
        frontiers: its frontiers, nearest the heading first.
        floor_views: the tilted frames (kept for evaluation; truth rides on them).
        panorama: the zero-tilt frames, the node's views ([S08] II-C).
    """

    odom: Pose2D
    polar: PolarRange
    frontiers: tuple[Frontier, ...]
    floor_views: tuple[Frame, ...]
    panorama: tuple[Frame, ...]


def observe(robot: Robot, model: FloorModel | None, params: Params,
            camera_height_m: float) -> tuple[Observation, FloorModel | None]:  # fmt: skip
    """Capture and process one stop: floor views at ``capture.floor_pans_rad``, then the panorama.

    Each floor view is segmented with the carried floor model ([S08] II-A) and turned into a polar
    plot at its own pan (:func:`polar_from_mask` adds the pan, so every plot is in the robot frame);
    the plots are merged and scanned for frontiers ([S08] II-B).

    Args:
        robot: the robot, standing still.
        model: the floor model carried from the previous stop (None at the first).
        params: capture, floor, horizon and frontier parameters.
        camera_height_m: h, the camera centre above the floor, metres.

    Returns:
        The observation and the floor model to carry to the next stop.
    """
    cap = params.capture
    odom = robot.odometry()
    floor_views, plots = [], []
    for pan in cap.floor_pans_rad:
        frame = robot.capture(pan, cap.floor_tilt_rad)
        result = segment_floor(frame.image, model, params.floor)
        model = result.model
        head = HeadAngles(pan, cap.floor_tilt_rad)
        calib = frame.calibration or robot.calibration
        plots.append(polar_from_mask(result.mask, calib, head, camera_height_m, params.horizon))
        floor_views.append(frame)
    polar = merge_polar(plots, params.horizon)
    frontiers = tuple(detect_frontiers(polar, params.frontier, 0.0))
    panorama = tuple(robot.capture(pan, 0.0) for pan in panorama_pans_rad(cap.panorama_pans))
    return Observation(odom, polar, frontiers, tuple(floor_views), panorama), model


__all__ = ["Observation", "observe"]
