"""The robot-side state machine: VEL integration, the watchdog (fake clock), limits, retries."""

from __future__ import annotations

import functools
import math

import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control.robot_messages import (
    Ack,
    Done,
    ErrorCode,
    ErrorReply,
    Heartbeat,
    MoveBy,
    OdomReport,
    OdomRequest,
    PointHead,
    Rejected,
    StatusReport,
    StatusRequest,
    StopNow,
    TurnBy,
    Velocity,
)
from imgnav.control.robot_server import RobotServer, ServerParams
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import World


@functools.cache
def _world() -> World:
    return load_world("lab")


def _server(**params: float) -> tuple[RobotServer, SimRobot]:
    robot = SimRobot(_world(), seed=3)
    return RobotServer(robot, ServerParams(**params)), robot


def _run(server: RobotServer, start_s: float, end_s: float, dt_s: float = 0.01) -> None:
    t = start_s
    while t < end_s - 1e-9:
        t += dt_s
        server.tick(t)


def test_watchdog_stops_a_silent_vel_within_its_timeout() -> None:
    server, robot = _server()
    assert server.handle(Velocity(1, 0.2, 0.0), 0.0) == Ack(1)
    _run(server, 0.0, 0.3)
    assert server.moving
    assert robot.travelled_m == pytest.approx(0.2 * 0.3, rel=1e-6)
    _run(server, 0.3, 1.0)
    assert not server.moving
    assert server.watchdog_stops == 1
    assert server.stopped_at_s is not None
    assert server.stopped_at_s <= 0.5
    assert robot.travelled_m == pytest.approx(0.2 * 0.5, rel=1e-6)  # never driven past the deadline


def test_a_late_tick_does_not_drive_past_the_deadline() -> None:
    server, robot = _server()
    server.handle(Velocity(1, 0.4, 0.0), 0.0)
    server.tick(10.0)  # the loop stalled for 10 s
    assert not server.moving
    assert robot.travelled_m == pytest.approx(0.4 * 0.5, rel=1e-6)


def test_heartbeats_keep_it_moving_and_status_does_not() -> None:
    server, robot = _server()
    server.handle(Velocity(1, 0.1, 0.5), 0.0)
    for i in range(1, 10):
        server.handle(Heartbeat(i + 1), i * 0.2)
    assert server.moving
    assert robot.odometry().yaw_rad != 0.0
    for i in range(10):
        report = server.handle(StatusRequest(20 + i), 1.8 + 0.1 * (i + 1))
        assert isinstance(report, StatusReport)
    assert not server.moving
    assert server.watchdog_stops == 1


def test_move_turn_head_odom_stop() -> None:
    server, _robot = _server()
    done = server.handle(MoveBy(1, 0.5), 0.0)
    assert isinstance(done, Done) and not done.bumped
    assert done.x_m == pytest.approx(_world().start[0] + 0.5, abs=0.05)
    turned = server.handle(TurnBy(2, math.pi / 2), 0.1)
    assert isinstance(turned, Done)
    assert turned.yaw_rad == pytest.approx(math.pi / 2, abs=0.05)
    assert isinstance(server.handle(PointHead(3, 0.3, 0.2), 0.2), Done)
    frame = server.capture()
    assert frame.image.shape == (240, 320, 3)
    assert frame.head is not None and frame.head.pan_rad == 0.3
    odom = server.handle(OdomRequest(4), 0.3)
    assert isinstance(odom, OdomReport) and odom.x_m == turned.x_m
    server.handle(Velocity(5, 0.2, 0.0), 0.4)
    assert server.handle(StopNow(6), 0.45) == Ack(6)
    assert not server.moving


def test_bump_during_vel_stops_and_reports() -> None:
    server, _robot = _server()
    server.handle(Velocity(1, 1.0, 0.0), 0.0)
    t = 0.0
    for i in range(200):  # heartbeats every 0.1 s: only the wall stops it
        t += 0.1
        server.handle(Heartbeat(i + 2), t)
        if not server.moving:
            break
    assert not server.moving
    assert server.watchdog_stops == 0
    odom = server.handle(OdomRequest(999), t)
    assert isinstance(odom, OdomReport) and odom.bumped


def test_out_of_range_commands_are_refused_and_not_executed() -> None:
    server, robot = _server()
    for command in (Velocity(1, 5.0, 0.0), MoveBy(2, 100.0), PointHead(3, 0.0, 3.0)):
        reply = server.handle(command, 0.0)
        assert isinstance(reply, ErrorReply) and reply.code is ErrorCode.RANGE and reply.seq == command.seq
    assert robot.travelled_m == 0.0
    assert not server.moving


def test_a_repeated_motion_is_answered_not_executed_twice() -> None:
    server, robot = _server()
    first = server.handle(MoveBy(7, 0.3), 0.0)
    again = server.handle(MoveBy(7, 0.3), 0.1)
    assert again == first
    assert robot.travelled_m == pytest.approx(0.3)


def test_rejected_lines_are_counted_and_do_not_feed_the_watchdog() -> None:
    server, _robot = _server()
    server.handle(Velocity(1, 0.2, 0.0), 0.0)
    for i in range(10):
        reply = server.reject(Rejected(ErrorCode.CHECKSUM, "bad"), 0.1 * (i + 1))
        assert reply.code is ErrorCode.CHECKSUM and reply.seq == 0
    assert server.rejected == 10
    assert not server.moving
    assert server.watchdog_stops == 1
