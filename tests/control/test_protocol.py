"""The robot line protocol: encode/parse round trips, exact rejection of bad lines."""

from __future__ import annotations

import math

import pytest
from hypothesis import given
from hypothesis import strategies as st

from imgnav.adapters.robot_protocol import (
    ProtocolError,
    checksum,
    encode_command,
    encode_reply,
    parse_command,
    parse_reply,
)
from imgnav.control.robot_messages import (
    Ack,
    Command,
    Done,
    ErrorCode,
    ErrorReply,
    Heartbeat,
    MoveBy,
    OdomReport,
    OdomRequest,
    PointHead,
    Reply,
    StatusReport,
    StatusRequest,
    StopNow,
    TurnBy,
    Velocity,
)
from imgnav.errors import LinkError

seqs = st.integers(1, 65535)
reals = st.floats(allow_nan=False, allow_infinity=False, width=64)
flags = st.booleans()
counts = st.integers(0, 10**12)
commands = st.one_of(
    st.builds(Velocity, seqs, reals, reals),
    st.builds(MoveBy, seqs, reals),
    st.builds(TurnBy, seqs, reals),
    st.builds(PointHead, seqs, reals, reals),
    st.builds(OdomRequest, seqs),
    st.builds(StopNow, seqs),
    st.builds(Heartbeat, seqs),
    st.builds(StatusRequest, seqs),
)
replies = st.one_of(
    st.builds(Ack, seqs),
    st.builds(Done, seqs, reals, reals, reals, flags),
    st.builds(OdomReport, seqs, reals, reals, reals, flags),
    st.builds(StatusReport, seqs, flags, reals, reals, counts, counts),
    st.builds(ErrorReply, seqs, st.sampled_from(ErrorCode), st.text("abc xyz-09.", min_size=1, max_size=30)),
)


def test_checksum_is_the_xor_of_the_body() -> None:
    # H 0x48 ^ B 0x42 ^ , 0x2C ^ 1 0x31 = 0x17
    assert checksum("HB,1") == "17"
    assert encode_command(Heartbeat(1)) == b"$HB,1*17\n"


def test_examples_on_the_wire() -> None:
    assert encode_command(Velocity(7, 0.25, -0.5)).startswith(b"$VEL,7,0.25,-0.5*")
    assert encode_reply(Done(3, 1.0, 2.0, 0.5, True)).startswith(b"$DONE,3,1.0,2.0,0.5,1*")
    assert parse_command(b"$MOVE,12,0.5*" + checksum("MOVE,12,0.5").encode() + b"\r\n") == MoveBy(12, 0.5)


@given(commands)
def test_command_round_trip(command: Command) -> None:
    line = encode_command(command)
    assert line.endswith(b"\n") and line.isascii()
    assert parse_command(line) == command


@given(replies)
def test_reply_round_trip(reply: Reply) -> None:
    assert parse_reply(encode_reply(reply)) == reply


def _framed(body: str) -> bytes:
    return f"${body}*{checksum(body)}\n".encode()


@pytest.mark.parametrize(
    ("line", "code", "seq"),
    [
        (b"", ErrorCode.GARBAGE, 0),
        (b"hello\n", ErrorCode.GARBAGE, 0),
        (b"$HB,1\n", ErrorCode.GARBAGE, 0),  # no checksum
        (b"$HB,1*1\n", ErrorCode.GARBAGE, 0),
        ("$HB,1é*17\n".encode(), ErrorCode.GARBAGE, 0),
        (b"$HB,1*18\n", ErrorCode.CHECKSUM, 0),
        (b"$" + b"A" * 300 + b"*00\n", ErrorCode.GARBAGE, 0),
        (_framed("FLY,4,1"), ErrorCode.UNKNOWN, 4),
        (_framed("MOVE,4"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,1,2"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,abc"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,nan"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,inf"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,1_0"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4, 1"), ErrorCode.FIELDS, 4),
        (_framed("MOVE,4,1e999"), ErrorCode.RANGE, 4),
        (_framed("MOVE,x,1"), ErrorCode.FIELDS, 0),
        (_framed("MOVE,70000,1"), ErrorCode.FIELDS, 0),
        (_framed("MOVE,0,1"), ErrorCode.FIELDS, 0),
        (_framed("HB"), ErrorCode.FIELDS, 0),
        (_framed(""), ErrorCode.FIELDS, 0),
    ],
)
def test_bad_command_lines_are_rejected_exactly(line: bytes, code: ErrorCode, seq: int) -> None:
    with pytest.raises(ProtocolError) as caught:
        parse_command(line)
    assert caught.value.code is code
    assert caught.value.seq == seq
    assert isinstance(caught.value, LinkError)
    assert "\n" not in str(caught.value)


def test_bad_replies_are_rejected() -> None:
    for line in (_framed("DONE,1,0,0,0,2"), _framed("ERR,1,oops,x"), _framed("STATUS,1,1,0,0,-1,0"), b"$ACK*00\n"):
        with pytest.raises(ProtocolError):
            parse_reply(line)


def test_encoding_refuses_non_finite_numbers_and_bad_seq() -> None:
    with pytest.raises(ValueError, match="non-finite"):
        encode_command(MoveBy(1, math.inf))
    with pytest.raises(ValueError, match="sequence"):
        encode_command(Heartbeat(70000))


def test_error_text_cannot_break_the_frame() -> None:
    reply = parse_reply(encode_reply(ErrorReply(2, ErrorCode.FIELDS, "bad $field*, here\n")))
    assert isinstance(reply, ErrorReply)
    assert reply.text == "bad  field   here "
