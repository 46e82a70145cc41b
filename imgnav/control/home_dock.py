"""The last metres of homing: drive to a stopping point in front of the station's marker ([M07] III-C).

Look-and-move again, with the marker as the landmark: sight it (``sight_marker``), put the goal
``robot_radius + stop_gap`` along the face's outward normal from the marker centre, turn to the
goal and drive (at most 1 m a cycle), carry the marker's estimate by odometry so the head points
at it on the next look (tilted down as it gets near, since it sits below the camera).

The first look points where the map says the marker is (the caller's guess: the station node's
stored sighting carried to the robot, :func:`sighting_in_robot`); without one, or when it is not
there, the head scans pans spaced half the field of view apart (:func:`scan_pans_rad`), so a
marker anywhere in the head's range lies well inside some image, not cut by its border.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from imgnav.control.home_marker import MarkerGeometry, MarkerSighting, sight_marker
from imgnav.control.servo_geometry import wrap
from imgnav.graph.model import RelativePose
from imgnav.params import HomeParams
from imgnav.robot import Robot, RobotModel
from imgnav.session.calibration import CameraCalibration
from imgnav.session.model import Pose2D

MAX_TILT_RAD = math.radians(50.0)  # the steepest look at a near marker (within the head's tilt limit)
MAX_STEP_M = 1.0


@dataclass(frozen=True, slots=True)
class DockResult:
    """How the marker approach ended: docked, cycles used, the last sighting, and why it stopped."""

    docked: bool
    attempts: int
    sighting: MarkerSighting | None
    reason: str


def goal_from_sighting(s: MarkerSighting, standoff_m: float) -> tuple[float, float]:
    """The stopping point, robot frame: ``standoff_m`` out along the face normal from the marker centre."""
    return s.x_m + standoff_m * math.cos(s.normal_rad), s.y_m + standoff_m * math.sin(s.normal_rad)


def scan_pans_rad(calib: CameraCalibration, hp: HomeParams, body: RobotModel) -> list[float]:
    """Pans over the head's range, at least ``search_pans`` and at most half the horizontal field of view apart."""
    half_fov = math.atan(calib.width_px / 2.0 / calib.fx)
    count = max(hp.search_pans, math.ceil((body.pan_max_rad - body.pan_min_rad) / half_fov) + 1)
    return [float(a) for a in np.linspace(body.pan_min_rad, body.pan_max_rad, count)]


def _look(robot: Robot, marker: MarkerGeometry, hp: HomeParams, body: RobotModel, bearing: float | None,
          range_m: float) -> MarkerSighting | None:  # fmt: skip
    """Sight the marker toward ``bearing`` (or scan the head's pans when unknown)."""
    drop = body.camera_height_m - marker.centre_height_m
    tilt = max(body.tilt_min_rad, min(math.atan2(drop, max(range_m, 0.1)), MAX_TILT_RAD, body.tilt_max_rad))
    pans = ([max(body.pan_min_rad, min(body.pan_max_rad, bearing))] if bearing is not None
            else scan_pans_rad(robot.calibration, hp, body))  # fmt: skip
    for pan in sorted(pans, key=abs):
        frame = robot.capture(float(pan), tilt)
        seen = sight_marker(frame.image, robot.calibration, float(pan), tilt, marker, body.station_marker_id)
        if seen is not None:
            return seen
    return None


def dock(robot: Robot, marker: MarkerGeometry, hp: HomeParams, body: RobotModel, guess_bearing_rad: float | None,
         guess_range_m: float = 1.5) -> DockResult:  # fmt: skip
    """Drive to the body's radius plus ``stop_gap_m`` in front of the marker; never raises for a lost marker.

    Args:
        robot: the robot.
        marker: the marker's metric geometry.
        hp: standoff, tolerance, cycles and scan.
        body: the robot model (radius, head limits, camera height, station marker id).
        guess_bearing_rad: where the marker should be, robot frame (None: scan).
        guess_range_m: how far (tilts the first look).
    """
    standoff = body.radius_m + hp.stop_gap_m
    known: MarkerSighting | None = None
    bearing, range_m = guess_bearing_rad, guess_range_m
    misses = 0
    for attempt in range(1, hp.approach_attempts + 1):
        seen = _look(robot, marker, hp, body, bearing, range_m)
        if seen is None and bearing is not None:
            seen = _look(robot, marker, hp, body, None, range_m)  # the estimate was off: scan
        if seen is None:
            misses += 1
            if known is None or misses >= 2:
                return DockResult(False, attempt, known, "the station's marker is not in view")
            seen = known  # drive on the odometry-carried estimate once
        else:
            misses = 0
        known = seen
        gx, gy = goal_from_sighting(seen, standoff)
        dist = math.hypot(gx, gy)
        if dist < hp.approach_tolerance_m:
            _turn_to(robot, math.atan2(seen.y_m, seen.x_m))
            return DockResult(True, attempt, seen, "")
        before = robot.odometry()
        _turn_to(robot, math.atan2(gy, gx))
        robot.move(min(dist, MAX_STEP_M))
        known = _carried(seen, RelativePose.between(before, robot.odometry()))
        bearing, range_m = math.atan2(known.y_m, known.x_m), known.range_m
    why = f"not at the stopping point after {hp.approach_attempts} cycles"
    return DockResult(False, hp.approach_attempts, known, why)


def _turn_to(robot: Robot, angle_rad: float) -> None:
    if abs(angle_rad) > 1e-3:
        robot.turn(wrap(angle_rad))


def _carried(s: MarkerSighting, moved: RelativePose) -> MarkerSighting:
    """The sighting re-expressed in the robot frame after the motion ``moved`` (old frame -> new)."""
    tx, ty = moved.translation
    return sighting_in_robot(s, Pose2D(tx, ty, moved.yaw_rad))


def sighting_in_robot(s: MarkerSighting, pose: Pose2D) -> MarkerSighting:
    """A sighting given in some frame, in the frame of a robot at ``pose`` in that frame."""
    c, si = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    dx, dy = s.x_m - pose.x_m, s.y_m - pose.y_m
    return MarkerSighting(c * dx + si * dy, -si * dx + c * dy, wrap(s.normal_rad - pose.yaw_rad))


def robot_pose_goal(s: MarkerSighting, standoff_m: float) -> Pose2D:
    """The stopping pose (facing the marker) in the robot frame."""
    gx, gy = goal_from_sighting(s, standoff_m)
    return Pose2D(gx, gy, wrap(s.normal_rad + math.pi))


__all__ = ["DockResult", "dock", "goal_from_sighting", "robot_pose_goal", "scan_pans_rad", "sighting_in_robot"]
