"""[S08] II-D look-and-move visual servoing to one waypoint node.

Each cycle *looks* (captures at the pan that makes the camera look where one of the waypoint's
well-triangulated views looked, solves the pose by P3P, :mod:`imgnav.control.servo_geometry`)
and *moves* (turn to face the waypoint, drive at most ``max_step_m``). Between looks the pose
guess is carried by odometry. When no PnP pose is found, the five-point essential matrix of the
current image against the waypoint view gives the direction to it (no scale) and the robot steps
``fallback_step_m`` that way. The servo ends *reached* within ``tolerance`` (then turns to the
waypoint's heading if asked) or *failed* with a reason; it never raises for a lost view.

A drive the bump sensor stops means the straight line to the waypoint is not free (look-and-move
assumes it is, [S08] II-D); looking again gives the same line, so after ``max_bumps`` bumps the
robot backs off ``back_off_m`` and the servo ends *blocked*: the caller rejoins the map elsewhere
(:func:`imgnav.control.home.home`).
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from imgnav.control.servo_geometry import MapPoints, compose, points_from_views, pose_from_points, wrap
from imgnav.graph.features import descriptor_matrix, ratio_matches
from imgnav.graph.model import Features, MapGraph, RelativePose
from imgnav.graph.relpose import pair_pose
from imgnav.params import Params
from imgnav.robot import Robot
from imgnav.session.calibration import normalised_from_pixels
from imgnav.session.model import Pose2D

Extractor = Callable[[NDArray[np.uint8]], Features]


class ServoStatus(StrEnum):
    REACHED = "reached"
    FAILED = "failed"  # the waypoint's views were lost, or it was not reached in the cycles allowed
    BLOCKED = "blocked"  # the drive towards it bumped into something


@dataclass(frozen=True, slots=True)
class ServoResult:
    """How a servo to one waypoint ended.

    Attributes:
        node: the waypoint node.
        status: reached, failed or blocked.
        attempts: look-and-move cycles used.
        reason: why it failed ("" when reached).
        pose: the last estimate of the robot in the waypoint's robot frame (odometry-carried).
        pnp_looks, fallback_looks: cycles whose look gave a PnP pose / only an essential-matrix direction.
        bumps: drives stopped by the bump sensor.
    """

    node: int
    status: ServoStatus
    attempts: int
    reason: str
    pose: Pose2D
    pnp_looks: int = 0
    fallback_looks: int = 0
    bumps: int = 0

    @property
    def reached(self) -> bool:
        return self.status is ServoStatus.REACHED


class Servo:
    """Servo a robot to waypoints of one map; triangulated points are cached per (node, view)."""

    def __init__(self, graph: MapGraph, extract: Extractor, params: Params, pan_limit_rad: float = math.radians(170.0)
                 ) -> None:  # fmt: skip
        self.graph, self.extract, self.params = graph, extract, params
        self.pan_limit_rad = pan_limit_rad
        self._points: dict[tuple[int, int], MapPoints] = {}

    def points(self, robot: Robot, node: int, view: int) -> MapPoints:
        key = (node, view)
        if key not in self._points:
            self._points[key] = points_from_views(self.graph, node, view, robot.calibration, self.params.features,
                                                  self.params.servo)  # fmt: skip
        return self._points[key]

    def look(self, robot: Robot, node: int, guess: Pose2D) -> tuple[Pose2D | None, Features, int, float]:
        """One look: (fused PnP pose or None, the last image's features, the view it aimed at, its pan).

        Several waypoint views are looked at (most triangulated points first) and their poses'
        median taken: each view's points rest on different edges, whose direction errors differ.
        """
        p = self.params.servo
        views = self.graph.nodes[node].views
        ranked = sorted(range(len(views)), key=lambda i: -len(self.points(robot, node, i)))
        tried = 0
        feats, aimed, pan = Features(np.zeros((0, 6), np.float32), np.zeros((0, 128), np.uint8)), -1, 0.0
        found: list[Pose2D] = []
        for i in ranked:
            want = wrap(views[i].pan_rad - guess.yaw_rad)
            if abs(want) > self.pan_limit_rad or len(self.points(robot, node, i)) < p.min_points:
                continue
            frame = robot.capture(want, 0.0)
            feats, aimed, pan = self.extract(frame.image), i, want
            est = pose_from_points(feats, self.points(robot, node, i), robot.calibration, want,
                                   self.params.features, p)  # fmt: skip
            if est is not None and abs(wrap(est[0].yaw_rad - guess.yaw_rad)) <= p.max_yaw_jump_rad:
                found.append(est[0])
            tried += 1
            if len(found) >= p.fused_views or tried >= p.candidate_views:
                break
        return (median_pose(found) if found else None), feats, aimed, pan

    def fallback_direction(self, robot: Robot, node: int, feats: Features, view: int, pan: float) -> float | None:
        """Bearing of the waypoint from the robot by the essential matrix (current image -> waypoint view)."""
        if view < 0:
            return None
        stored = self.graph.nodes[node].views[view]
        f = self.params.features
        stored_desc = descriptor_matrix(stored.features, f.root_sift)
        m = ratio_matches(descriptor_matrix(feats, f.root_sift), stored_desc, f.ratio)
        if len(m) < self.params.relpose.min_inliers:
            return None
        xa = normalised_from_pixels(feats.points[m[:, 0]], robot.calibration)
        xb = normalised_from_pixels(stored.features.points[m[:, 1]], robot.calibration)
        est = pair_pose(xa, xb, pan, stored.pan_rad, robot.calibration.fx, self.params.relpose)
        return None if est is None else est[1]

    def to_node(self, robot: Robot, node: int, guess: Pose2D, tolerance_m: float, align: bool = False) -> ServoResult:
        """Look and move until the robot is within ``tolerance_m`` of ``node``.

        Args:
            robot: the robot (its odometry carries the guess between looks).
            node: the waypoint node id.
            guess: prior pose of the robot in the node's robot frame (heading picks the pans to look at).
            tolerance_m: reached within this distance.
            align: turn to the node's heading once reached.
        """
        p = self.params.servo
        pnp = fallback = failures = bumps = 0
        for attempt in range(1, p.max_attempts + 1):
            est, feats, view, pan = self.look(robot, node, guess)
            bumped = False
            if est is not None:
                pnp += 1
                failures = 0
                guess = est
                dist = math.hypot(guess.x_m, guess.y_m)
                if dist < tolerance_m:
                    if align:
                        guess, _ = self._drive(robot, guess, -guess.yaw_rad, 0.0)
                    return ServoResult(node, ServoStatus.REACHED, attempt, "", guess, pnp, fallback, bumps)
                bearing = wrap(math.atan2(-guess.y_m, -guess.x_m) - guess.yaw_rad)
                guess, bumped = self._drive(robot, guess, bearing, min(dist, p.max_step_m))
            else:
                failures += 1
                direction = self.fallback_direction(robot, node, feats, view, pan)
                if direction is not None:
                    fallback += 1
                    guess, bumped = self._drive(robot, guess, direction, p.fallback_step_m)
            if bumped:
                bumps += 1
                guess, _ = self._drive(robot, guess, 0.0, -p.back_off_m)
                if bumps >= p.max_bumps:
                    why = f"blocked: bumped {bumps} time(s) driving towards node {node}"
                    return ServoResult(node, ServoStatus.BLOCKED, attempt, why, guess, pnp, fallback, bumps)
            if failures >= p.max_failures:
                why = f"no P3P pose for node {node} in {failures} consecutive looks"
                return ServoResult(node, ServoStatus.FAILED, attempt, why, guess, pnp, fallback, bumps)
        why = f"not within {tolerance_m:.2f} m of node {node} after {p.max_attempts} look-and-move cycles"
        return ServoResult(node, ServoStatus.FAILED, p.max_attempts, why, guess, pnp, fallback, bumps)

    @staticmethod
    def _drive(robot: Robot, guess: Pose2D, turn_rad: float, distance_m: float) -> tuple[Pose2D, bool]:
        """Turn, then drive (negative: reverse); (the guess carried by odometry, the drive bumped)."""
        before = robot.odometry()
        if abs(turn_rad) > 1e-3:
            robot.turn(turn_rad)
        bumped = False
        if distance_m != 0.0:
            bumped = robot.move(distance_m).bumped
        moved = RelativePose.between(before, robot.odometry())
        tx, ty = moved.translation
        return compose(guess, Pose2D(tx, ty, moved.yaw_rad)), bumped


def median_pose(poses: list[Pose2D]) -> Pose2D:
    """Component-wise median of planar poses (the yaw about the first one's, so it never wraps)."""
    ref = poses[0].yaw_rad
    yaw = ref + float(np.median([wrap(q.yaw_rad - ref) for q in poses]))
    return Pose2D(float(np.median([q.x_m for q in poses])), float(np.median([q.y_m for q in poses])), wrap(yaw))


__all__ = ["Extractor", "median_pose", "Servo", "ServoResult", "ServoStatus"]
