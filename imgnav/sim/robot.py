"""The simulated robot body: a differential-drive disc with noisy wheel encoders and a pan-tilt head.

The true pose follows each command exactly (unicycle kinematics) unless the disc hits a face; the
odometry pose integrates what the wheel encoders report, which carry a per-wheel scale error drawn
once per robot and random noise growing with the square root of wheel travel, so odometry drifts
the way a real robot's does. Pure: faces and a ``numpy.random.Generator`` come in, a new
:class:`RobotState` goes out.

Frames: world frame, x east, y north, angles CCW from +x in (-pi, pi]. The odometry frame
coincides with the world frame at :func:`spawn` unless another start is given.

This module holds the robot's parameters and state, its pose arithmetic and its commands
(:func:`spawn`, :func:`move`, :func:`turn`, :func:`point_head`); the disc's collision checks
(:func:`collides`, :func:`obstacle_polygons`, :func:`path_points`) live in :mod:`imgnav.sim.collision`
and are re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from imgnav.errors import ConfigError, InputError
from imgnav.robot.model import RobotModel
from imgnav.session.model import HeadAngles, Pose2D
from imgnav.sim.collision import collides, obstacle_polygons, path_points
from imgnav.sim.geometry import Faces


@dataclass(frozen=True, slots=True)
class RobotParams:
    """The simulated robot: its body and head (the robot model) and what only a simulator adds.

    Attributes:
        body: the robot model (footprint, wheel base, head limits); the one description of the robot.
        wheel_scale_std: std of each wheel's systematic scale error (fraction), drawn once per robot.
        wheel_noise_std_per_sqrt_m: std of the random encoder error per sqrt(metre) of wheel travel.
        collision_step_m: spacing of the collision checks along a move.
        safety_margin_m: extra clearance beyond ``body.radius_m`` that planners keep from faces.
    """

    body: RobotModel = field(default_factory=RobotModel)
    wheel_scale_std: float = 0.005  # 0.5 % per wheel: an uncalibrated robot (UMBmark-style E_d)
    wheel_noise_std_per_sqrt_m: float = 0.005
    collision_step_m: float = 0.01
    safety_margin_m: float = 0.05

    def __post_init__(self) -> None:
        if not (math.isfinite(self.collision_step_m) and self.collision_step_m > 0.0):
            msg = f"RobotParams.collision_step_m must be a positive number of metres, got {self.collision_step_m!r}"
            raise ConfigError(msg)
        stds = {"wheel_scale_std": self.wheel_scale_std, "safety_margin_m": self.safety_margin_m}
        stds["wheel_noise_std_per_sqrt_m"] = self.wheel_noise_std_per_sqrt_m
        for name, value in stds.items():
            if not (math.isfinite(value) and value >= 0.0):
                msg = f"RobotParams.{name} must be finite and >= 0, got {value!r}"
                raise ConfigError(msg)


@dataclass(frozen=True, slots=True)
class RobotState:
    """Everything the simulator knows about the robot after a command.

    Attributes:
        pose: true ``T_world_robot``.
        odom: odometry pose ``T_odom_robot`` integrated from the noisy encoders.
        head: pan/tilt of the camera head.
        wheel_scale: (left, right) systematic encoder scale errors (fractions), fixed per robot.
        bumped: the last command was stopped by a collision.
        travelled_m: true distance the body's centre has driven so far (turns add nothing).
    """

    pose: Pose2D
    odom: Pose2D
    head: HeadAngles
    wheel_scale: tuple[float, float]
    bumped: bool = False
    travelled_m: float = 0.0


def wrap_angle(angle_rad: float) -> float:
    """The same angle in (-pi, pi]."""
    wrapped = math.remainder(angle_rad, math.tau)
    return wrapped + math.tau if wrapped <= -math.pi else wrapped


def advance(pose: Pose2D, distance_m: float) -> Pose2D:
    """The pose after driving ``distance_m`` straight ahead (negative: backwards)."""
    return Pose2D(
        pose.x_m + distance_m * math.cos(pose.yaw_rad),
        pose.y_m + distance_m * math.sin(pose.yaw_rad),
        pose.yaw_rad,
    )


def rotate(pose: Pose2D, angle_rad: float) -> Pose2D:
    """The pose after turning in place by ``angle_rad`` (left positive), yaw wrapped to (-pi, pi]."""
    return Pose2D(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad + angle_rad))


def pose_from_wheels(pose: Pose2D, left_m: float, right_m: float, wheel_base_m: float) -> Pose2D:
    """Differential-drive odometry update with midpoint integration.

    ``d = (dl + dr) / 2``, ``dtheta = (dr - dl) / b``, ``x += d cos(theta + dtheta / 2)``,
    ``y += d sin(theta + dtheta / 2)``, ``theta += dtheta`` (Siegwart & Nourbakhsh, Introduction
    to Autonomous Mobile Robots, Sect. 5.2.4).

    Args:
        pose: the pose before the wheels turned.
        left_m, right_m: each wheel's travel along the floor, metres (forward positive).
        wheel_base_m: distance between the wheels, metres.

    Returns:
        The pose after, yaw wrapped to (-pi, pi].
    """
    d = (left_m + right_m) / 2.0
    dtheta = (right_m - left_m) / wheel_base_m
    heading = pose.yaw_rad + dtheta / 2.0
    return Pose2D(pose.x_m + d * math.cos(heading), pose.y_m + d * math.sin(heading), wrap_angle(pose.yaw_rad + dtheta))


def spawn(pose: Pose2D, params: RobotParams, rng: np.random.Generator, odom: Pose2D | None = None) -> RobotState:
    """A robot standing at ``pose`` with freshly drawn encoder scale errors and its head level.

    Args:
        pose: true start pose.
        params: the robot's body and encoder noise.
        rng: draws the per-wheel scale errors (two normal samples).
        odom: the odometry pose at the start; defaults to ``pose`` (odometry frame = world frame).
    """
    _check_finite("spawn pose", pose.x_m, pose.y_m, pose.yaw_rad)
    scale = rng.normal(0.0, params.wheel_scale_std, size=2)
    start = Pose2D(pose.x_m, pose.y_m, wrap_angle(pose.yaw_rad))
    return RobotState(
        pose=start,
        odom=start if odom is None else odom,
        head=HeadAngles(0.0, 0.0),
        wheel_scale=(float(scale[0]), float(scale[1])),
    )


def move(
    state: RobotState, distance_m: float, faces: Faces, params: RobotParams, rng: np.random.Generator
) -> RobotState:
    """Drive straight by ``distance_m`` (negative: backwards), stopping short of any face.

    The path is checked every ``params.collision_step_m``; at the first position where the disc
    would touch a face or stand inside an obstacle the robot stops at the last free position and
    ``bumped`` is set. The encoders report only the distance actually driven.

    Args:
        state: the robot before the move.
        distance_m: commanded travel, metres.
        faces: the world's faces.
        params: body size, collision step and encoder noise.
        rng: draws the encoder noise (two normal samples per call).

    Returns:
        The robot after the move.

    Raises:
        InputError: ``distance_m`` is not finite.
    """
    _check_finite("move distance_m", distance_m)
    driven_m = _free_distance(state.pose, distance_m, faces, params)
    left_m, right_m = _measured_wheels(state, driven_m, driven_m, params, rng)
    return replace(
        state,
        pose=advance(state.pose, driven_m),
        odom=pose_from_wheels(state.odom, left_m, right_m, params.body.wheel_base_m),
        bumped=driven_m != distance_m,
        travelled_m=state.travelled_m + abs(driven_m),
    )


def turn(
    state: RobotState, angle_rad: float, faces: Faces, params: RobotParams, rng: np.random.Generator
) -> RobotState:
    """Turn in place by ``angle_rad`` (left positive); a disc turning on its centre never collides.

    Args:
        state: the robot before the turn.
        angle_rad: commanded rotation, radians.
        faces: the world's faces (unused: turning cannot collide; kept so every command has one shape).
        params: wheel base and encoder noise.
        rng: draws the encoder noise (two normal samples per call).

    Returns:
        The robot after the turn, ``bumped`` False.

    Raises:
        InputError: ``angle_rad`` is not finite.
    """
    del faces
    _check_finite("turn angle_rad", angle_rad)
    arc_m = angle_rad * params.body.wheel_base_m / 2.0
    left_m, right_m = _measured_wheels(state, -arc_m, arc_m, params, rng)
    return replace(
        state,
        pose=rotate(state.pose, angle_rad),
        odom=pose_from_wheels(state.odom, left_m, right_m, params.body.wheel_base_m),
        bumped=False,
    )


def point_head(state: RobotState, pan_rad: float, tilt_rad: float, params: RobotParams) -> RobotState:
    """Point the camera head; angles outside the head's limits are refused, never clamped.

    Raises:
        InputError: an angle is not finite or lies outside the robot model's (``params.body``) pan or tilt limits.
    """
    _check_finite("head angles", pan_rad, tilt_rad)
    limits = [("pan", pan_rad, params.body.pan_min_rad, params.body.pan_max_rad)]
    limits.append(("tilt", tilt_rad, params.body.tilt_min_rad, params.body.tilt_max_rad))
    for name, value, low, high in limits:
        if not low <= value <= high:
            msg = (
                f"{name} {math.degrees(value):.1f} deg is outside the head's {name} limits "
                f"[{math.degrees(low):.1f}, {math.degrees(high):.1f}] deg "
                f"(the robot model's {name}_min_rad..{name}_max_rad); ask for an angle inside them"
            )
            raise InputError(msg)
    return replace(state, head=HeadAngles(pan_rad, tilt_rad))


def _free_distance(pose: Pose2D, distance_m: float, faces: Faces, params: RobotParams) -> float:
    """How far the robot gets along a straight drive before its disc would collide."""
    along_m, points = path_points(pose, distance_m, params.collision_step_m)
    hit = collides(faces, points, params.body.radius_m)
    if not hit.any():
        return distance_m
    first = int(np.argmax(hit))
    return float(along_m[first - 1]) if first > 0 else 0.0


def _measured_wheels(
    state: RobotState, left_m: float, right_m: float, params: RobotParams, rng: np.random.Generator
) -> tuple[float, float]:
    """What the encoders report for true wheel travels: scale error plus sqrt-distance noise."""
    true_m = np.array([left_m, right_m])
    noise = rng.standard_normal(2) * params.wheel_noise_std_per_sqrt_m * np.sqrt(np.abs(true_m))
    measured = true_m * (1.0 + np.array(state.wheel_scale)) + noise
    return float(measured[0]), float(measured[1])


def _check_finite(what: str, *values: float) -> None:
    if not all(math.isfinite(v) for v in values):
        msg = f"{what} must be finite, got {values!r}"
        raise InputError(msg)


__all__ = ["RobotParams", "RobotState", "advance", "collides", "move", "obstacle_polygons", "path_points", "point_head",
           "pose_from_wheels", "rotate", "spawn", "turn", "wrap_angle"]  # fmt: skip
