"""Fuzzing the robot side: garbage, mutated lines and bad checksums are rejected, counted, never executed."""

from __future__ import annotations

import functools

from hypothesis import given, settings
from hypothesis import strategies as st

from imgnav.adapters.robot_protocol import ProtocolError, encode_command, parse_command, rejected_from_error
from imgnav.adapters.world_files import load_world
from imgnav.control.robot_messages import ErrorCode, ErrorReply, MoveBy, PointHead, TurnBy, Velocity
from imgnav.control.robot_server import RobotServer
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import World

VALID = [
    encode_command(MoveBy(5, 0.5)),
    encode_command(TurnBy(6, 1.0)),
    encode_command(Velocity(7, 0.3, 0.2)),
    encode_command(PointHead(8, 0.2, 0.3)),
]


@functools.cache
def _world() -> World:
    return load_world("lab")


def _feed(line: bytes) -> tuple[RobotServer, SimRobot, bool]:
    """Hand one line to a fresh server as ``imgnav sim serve`` does; True when it was rejected."""
    robot = SimRobot(_world(), seed=1)
    server = RobotServer(robot)
    try:
        command = parse_command(line)
    except ProtocolError as err:
        reply = server.reject(rejected_from_error(err), 0.0)
        assert isinstance(reply, ErrorReply)
        return server, robot, True
    server.handle(command, 0.0)
    return server, robot, False


def _assert_not_executed(server: RobotServer, robot: SimRobot) -> None:
    start = robot.world.start
    assert server.rejected == 1
    assert server.executed == 0
    assert not server.moving
    assert (robot.true_pose.x_m, robot.true_pose.y_m, robot.true_pose.yaw_rad) == start
    assert robot.travelled_m == 0.0
    server.tick(2.0)  # a rejected VEL must not start moving later either
    assert robot.travelled_m == 0.0


@settings(max_examples=300, deadline=None)
@given(st.binary(max_size=300))
def test_random_bytes_are_rejected_and_never_executed(data: bytes) -> None:
    server, robot, rejected = _feed(data)
    assert rejected  # random bytes with a matching checksum and a valid body are vanishingly rare
    _assert_not_executed(server, robot)


@settings(max_examples=300, deadline=None)
@given(st.sampled_from(VALID), st.data())
def test_mutated_valid_lines_are_rejected_or_decode_exactly(line: bytes, data: st.DataObject) -> None:
    index = data.draw(st.integers(0, len(line) - 2))  # keep the newline
    new = data.draw(st.integers(0, 255).filter(lambda b: b != line[index]))
    mutated = line[:index] + bytes([new]) + line[index + 1 :]
    server, robot, rejected = _feed(mutated)
    if rejected:
        _assert_not_executed(server, robot)
    else:  # only a hex digit's case can change without breaking the frame
        assert mutated.upper() == line.upper()


@settings(max_examples=200, deadline=None)
@given(st.sampled_from(VALID), st.integers(0, 255))
def test_bad_checksums_are_rejected_and_counted(line: bytes, checksum: int) -> None:
    body = line[: line.index(b"*")]
    if f"{checksum:02X}".encode() == line[-3:-1]:
        return
    server, robot, rejected = _feed(body + f"*{checksum:02X}\n".encode())
    assert rejected
    _assert_not_executed(server, robot)
    reply = server.reject(rejected_from_error(_error(body + f"*{checksum:02X}\n".encode())), 0.0)
    assert reply.code is ErrorCode.CHECKSUM
    assert reply.seq == 0


def _error(line: bytes) -> ProtocolError:
    try:
        parse_command(line)
    except ProtocolError as err:
        return err
    raise AssertionError(line)
