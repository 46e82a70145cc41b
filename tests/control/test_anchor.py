"""The explorer's map-frame pose: odometry moved by one rigid transform, re-anchored where the robot stands."""

from __future__ import annotations

import math

import pytest
from synthetic import box_world

from imgnav.control.anchor import AnchoredRobot, moved
from imgnav.control.servo_geometry import compose
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot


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


def test_the_returned_change_moves_poses_and_frames_of_the_old_frame_into_the_new_one() -> None:
    sim = SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3)
    robot = AnchoredRobot(sim)
    robot.move(0.3)
    old_frame = robot.capture(0.0, 0.0)
    old_pose = robot.odometry()
    change = robot.anchor(Pose2D(1.0, 1.0, 0.7))
    assert _close(compose(change, old_pose), robot.odometry(), 1e-9)  # the same place, in the new frame
    new_frame = moved(old_frame, change)
    assert new_frame.odom is not None and _close(new_frame.odom, robot.odometry(), 1e-9)
    assert new_frame.image is old_frame.image


def test_the_turn_since_the_last_straight_move_is_known_while_the_robot_stands_where_it_ended() -> None:
    robot = AnchoredRobot(SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3))
    assert robot.turn_since_move(1.0, 0.1) is None  # no move yet
    robot.move(0.3)
    robot.anchor(Pose2D(5.0, -2.0, 1.0))  # (an anchor changes the frame, not the motion)
    robot.turn(0.5)
    turned = robot.turn_since_move(1.0, 0.1)
    assert turned is not None and turned == pytest.approx(0.5, abs=0.05)
    assert robot.turn_since_move(0.3, 0.1) is None  # turned more than that
    assert robot.turn_since_move(1.0, 0.5) is None  # the move was shorter than that
    robot.move(-0.1)
    assert robot.turn_since_move(1.0, 0.05) is None  # a move backwards: no floor ahead of it was swept
    robot.move(0.2)
    robot.move(0.0)
    assert robot.turn_since_move(1.0, 0.1) is None  # (the last move, of nothing)


def test_a_move_straight_on_from_the_last_lengthens_it() -> None:
    robot = AnchoredRobot(SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3))
    robot.move(0.07)  # a creep...
    robot.move(0.07)  # ...and the drive after it
    assert robot.turn_since_move(0.1, 0.12) is not None  # one straight line of 0.14 m swept
    robot.turn(0.3)
    robot.move(0.07)
    assert robot.turn_since_move(0.1, 0.12) is None  # turned in between: a new line


def test_backing_along_the_last_move_shortens_it_and_the_drive_back_lengthens_it_again() -> None:
    robot = AnchoredRobot(SimRobot(box_world(), start=Pose2D(0.8, 2.0, 0.0), seed=3))
    robot.move(0.3)
    robot.move(-0.1)  # a check's creep back along the line it came by
    assert robot.turn_since_move(0.1, 0.15) is not None  # 0.2 m of it are still swept, ending here
    assert robot.turn_since_move(0.1, 0.25) is None
    robot.move(0.1)  # ...and forward again
    assert robot.turn_since_move(0.1, 0.25) is not None
    robot.move(-0.35)  # backing past where the line began: no line is left
    assert robot.turn_since_move(0.1, 0.01) is None
