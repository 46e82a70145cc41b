"""The explorer's map-frame pose: odometry moved by one rigid transform, re-anchored where the robot stands."""

from __future__ import annotations

import math

import pytest
from synthetic import box_world

from imgnav.control.anchor import AnchoredRobot
from imgnav.control.robot import SimRobot
from imgnav.session import Pose2D


def _close(a: Pose2D, b: Pose2D, tol: float = 1e-9) -> bool:
    return (math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) <= tol
            and abs(math.remainder(a.yaw_rad - b.yaw_rad, math.tau)) <= tol)  # fmt: skip


def test_unanchored_it_is_the_odometry() -> None:
    sim = SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3)
    robot = AnchoredRobot(sim)
    robot.move(0.4)
    robot.turn(0.5)
    assert _close(robot.odometry(), sim.odometry())
    assert robot.travelled_m == pytest.approx(sim.travelled_m)


def test_anchored_the_pose_frames_and_motions_follow_the_anchor_and_keep_the_odometry_s_motion() -> None:
    sim = SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3)
    robot = AnchoredRobot(sim)
    robot.move(0.3)
    robot.anchor(Pose2D(5.0, -2.0, 1.0))
    assert _close(robot.odometry(), Pose2D(5.0, -2.0, 1.0))
    before = sim.odometry()
    motion = robot.move(0.5)
    assert not motion.bumped
    step = sim.odometry().relative_to(before)  # the odometry's own motion...
    assert _close(motion.odom.relative_to(Pose2D(5.0, -2.0, 1.0)), step)  # ...is the anchored one
    assert motion.odom.x_m == pytest.approx(5.0 + step.x_m * math.cos(1.0) - step.y_m * math.sin(1.0))
    turned = robot.turn(-0.4).odom
    frame = robot.capture(0.0, 0.0)
    assert frame.odom is not None and _close(frame.odom, turned) and _close(robot.odometry(), turned)
    assert frame.truth is not None and frame.truth.pose == sim.true_pose  # the truth is left alone
