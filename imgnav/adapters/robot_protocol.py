"""The robot line protocol: pure encode and parse functions (no I/O), shared by every driver and robot.

Framing (NMEA style): one ASCII line per message, ``$BODY*CS\\n`` where ``BODY`` is
comma-separated fields and ``CS`` is the XOR of every byte of ``BODY`` as two hex digits
(upper case when sent, either case accepted). A trailing ``\\r`` is ignored. A line is at most
:data:`MAX_LINE_BYTES` bytes. Every command carries a sequence number ``<seq>`` (1..65535,
wrapping; 0 is "unknown") that its reply echoes. Numbers are decimal (``-0.25``, ``1e-05``);
``nan``, ``inf``, ``_`` and spaces are rejected. Units are SI: metres, radians, seconds.

Commands (driver -> robot) and their replies::

    $VEL,<seq>,<v_mps>,<w_radps>*CS    drive continuously      -> $ACK,<seq>*CS
    $MOVE,<seq>,<m>*CS                 relative straight move  -> $DONE,<seq>,<x>,<y>,<yaw>,<bumped 0|1>*CS
    $TURN,<seq>,<rad>*CS               relative turn, left +  -> $DONE,...   (when the motion is done)
    $HEAD,<seq>,<pan_rad>,<tilt_rad>*CS  point the head       -> $DONE,...
    $ODOM,<seq>*CS                     odometry query          -> $ODOM,<seq>,<x>,<y>,<yaw>,<bumped>*CS
    $STOP,<seq>*CS                     stop the motors now     -> $ACK,<seq>*CS
    $HB,<seq>*CS                       heartbeat               -> $ACK,<seq>*CS
    $STATUS,<seq>*CS                   state query             -> $STATUS,<seq>,<moving 0|1>,<v>,<w>,
                                                                        <rejected>,<watchdog_stops>*CS

Any rejected line is answered ``$ERR,<seq>,<code>,<text>*CS`` and **never executed**; ``<seq>``
is 0 when the line's own sequence number cannot be trusted (garbage, bad checksum). Codes
(:class:`~imgnav.control.robot_messages.ErrorCode`): ``garbage``, ``checksum``, ``unknown``,
``fields`` (wrong count or type), ``range`` (a value the robot refuses).

Safety rules a robot implements (see :mod:`imgnav.control.robot_server`): a watchdog stops a
``VEL`` motion when no valid command (heartbeats included, ``$STATUS`` not) arrived for
``watchdog_s`` (0.5 s); a
command repeated with the same ``<seq>`` (a driver's retry) is answered again, not executed again.

:func:`parse_command` and :func:`parse_reply` are total: any byte string either decodes into
a typed message or raises :class:`ProtocolError` carrying the :class:`ErrorCode` and the
trustworthy sequence number, which :func:`rejected_from_error` turns into a ``Rejected`` value.
"""

from __future__ import annotations

import math
import re
from collections.abc import Callable, Sequence
from typing import TypeVar

from imgnav.control.robot_messages import (
    SEQ_MAX,
    SEQ_UNKNOWN,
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
    Rejected,
    Reply,
    StatusReport,
    StatusRequest,
    StopNow,
    TurnBy,
    Velocity,
)
from imgnav.errors import LinkError

MAX_LINE_BYTES = 200
_FRAME = re.compile(rb"\$([\x20-\x7e]*)\*([0-9A-Fa-f]{2})\r?\n?")
_NUMBER = re.compile(r"[+-]?(?:\d+(?:\.\d*)?|\.\d+)(?:[eE][+-]?\d+)?")
_INTEGER = re.compile(r"\d{1,5}")
_TEXT_FORBIDDEN = re.compile(r"[^\x20-\x7e]|[$*,]")


class ProtocolError(LinkError):
    """A line that is not a valid protocol message; nothing it says may be executed."""

    def __init__(self, code: ErrorCode, text: str, seq: int = SEQ_UNKNOWN) -> None:
        super().__init__(f"robot link: {code.value}: {text}")
        self.code = code
        self.text = text
        self.seq = seq


def checksum(body: str) -> str:
    """The two-hex-digit XOR of every byte of ``body`` (upper case)."""
    value = 0
    for byte in body.encode("ascii"):
        value ^= byte
    return f"{value:02X}"


def _line(fields: Sequence[str]) -> bytes:
    body = ",".join(fields)
    return f"${body}*{checksum(body)}\n".encode("ascii")


def _num(value: float) -> str:
    if not math.isfinite(value):
        msg = f"cannot send a non-finite number ({value}); pass a finite value"
        raise ValueError(msg)
    return repr(float(value))


def _flag(value: bool) -> str:
    return "1" if value else "0"


def _seq(seq: int) -> str:
    if not SEQ_UNKNOWN <= seq <= SEQ_MAX:
        msg = f"sequence number {seq} outside 0..{SEQ_MAX}"
        raise ValueError(msg)
    return str(seq)


def encode_command(command: Command) -> bytes:
    """The wire line of a command, ``$BODY*CS\\n``.

    Raises:
        ValueError: a number is not finite or the sequence number is out of range (a caller bug).
    """
    s = _seq(command.seq)
    match command:
        case Velocity(_, v, w):
            return _line(("VEL", s, _num(v), _num(w)))
        case MoveBy(_, m):
            return _line(("MOVE", s, _num(m)))
        case TurnBy(_, rad):
            return _line(("TURN", s, _num(rad)))
        case PointHead(_, pan, tilt):
            return _line(("HEAD", s, _num(pan), _num(tilt)))
        case OdomRequest():
            return _line(("ODOM", s))
        case StopNow():
            return _line(("STOP", s))
        case Heartbeat():
            return _line(("HB", s))
        case StatusRequest():
            return _line(("STATUS", s))


def encode_reply(reply: Reply) -> bytes:
    """The wire line of a reply; an error text has ``$ * ,`` and non-printables replaced by spaces."""
    s = _seq(reply.seq)
    match reply:
        case Ack():
            return _line(("ACK", s))
        case Done(_, x, y, yaw, bumped):
            return _line(("DONE", s, _num(x), _num(y), _num(yaw), _flag(bumped)))
        case OdomReport(_, x, y, yaw, bumped):
            return _line(("ODOM", s, _num(x), _num(y), _num(yaw), _flag(bumped)))
        case StatusReport(_, moving, v, w, rejected, stops):
            return _line(("STATUS", s, _flag(moving), _num(v), _num(w), str(rejected), str(stops)))
        case ErrorReply(_, code, text):
            return _line(("ERR", s, code.value, _TEXT_FORBIDDEN.sub(" ", text)[:100]))


def _fields(line: bytes) -> list[str]:
    """The fields of a framed line whose checksum matches; raises ProtocolError otherwise."""
    if len(line) > MAX_LINE_BYTES:
        raise ProtocolError(ErrorCode.GARBAGE, f"line longer than {MAX_LINE_BYTES} bytes")
    frame = _FRAME.fullmatch(line)
    if frame is None:
        raise ProtocolError(ErrorCode.GARBAGE, "not a $BODY*CS line of printable ASCII")
    body = frame.group(1).decode("ascii")
    if checksum(body) != frame.group(2).decode("ascii").upper():
        raise ProtocolError(ErrorCode.CHECKSUM, f"checksum {frame.group(2).decode('ascii')} != {checksum(body)}")
    fields = body.split(",")
    if len(fields) < 2:
        raise ProtocolError(ErrorCode.FIELDS, f"'{fields[0]}' has no sequence number")
    if not _INTEGER.fullmatch(fields[1]) or int(fields[1]) > SEQ_MAX:
        raise ProtocolError(ErrorCode.FIELDS, f"sequence number '{fields[1]}' is not an integer 0..{SEQ_MAX}")
    return fields


def _number(text: str, seq: int) -> float:
    if not _NUMBER.fullmatch(text):
        raise ProtocolError(ErrorCode.FIELDS, f"'{text}' is not a finite decimal number", seq)
    value = float(text)
    if not math.isfinite(value):
        raise ProtocolError(ErrorCode.RANGE, f"'{text}' overflows a float", seq)
    return value


def _bool(text: str, seq: int) -> bool:
    if text not in ("0", "1"):
        raise ProtocolError(ErrorCode.FIELDS, f"'{text}' is not a flag 0|1", seq)
    return text == "1"


def _count(text: str, seq: int) -> int:
    if not re.fullmatch(r"\d{1,18}", text):
        raise ProtocolError(ErrorCode.FIELDS, f"'{text}' is not a count", seq)
    return int(text)


_Builder = Callable[[int, list[str]], Command]
_COMMANDS: dict[str, tuple[int, _Builder]] = {
    "VEL": (2, lambda s, a: Velocity(s, _number(a[0], s), _number(a[1], s))),
    "MOVE": (1, lambda s, a: MoveBy(s, _number(a[0], s))),
    "TURN": (1, lambda s, a: TurnBy(s, _number(a[0], s))),
    "HEAD": (2, lambda s, a: PointHead(s, _number(a[0], s), _number(a[1], s))),
    "ODOM": (0, lambda s, a: OdomRequest(s)),
    "STOP": (0, lambda s, a: StopNow(s)),
    "HB": (0, lambda s, a: Heartbeat(s)),
    "STATUS": (0, lambda s, a: StatusRequest(s)),
}


def _pose_reply(kind: type[Done] | type[OdomReport]) -> Callable[[int, list[str]], Reply]:
    return lambda s, a: kind(s, _number(a[0], s), _number(a[1], s), _number(a[2], s), _bool(a[3], s))


def _status_reply(s: int, a: list[str]) -> Reply:
    return StatusReport(s, _bool(a[0], s), _number(a[1], s), _number(a[2], s), _count(a[3], s), _count(a[4], s))


def _error_reply(s: int, a: list[str]) -> Reply:
    try:
        code = ErrorCode(a[0])
    except ValueError:
        raise ProtocolError(ErrorCode.FIELDS, f"'{a[0]}' is not an error code", s) from None
    return ErrorReply(s, code, a[1])


_REPLIES: dict[str, tuple[int, Callable[[int, list[str]], Reply]]] = {
    "ACK": (0, lambda s, a: Ack(s)),
    "DONE": (4, _pose_reply(Done)),
    "ODOM": (4, _pose_reply(OdomReport)),
    "STATUS": (5, lambda s, a: _status_reply(s, a)),
    "ERR": (2, _error_reply),
}


_T = TypeVar("_T")


def _decode(line: bytes, table: dict[str, tuple[int, Callable[[int, list[str]], _T]]], side: str) -> _T:
    fields = _fields(line)
    name, seq, args = fields[0], int(fields[1]), fields[2:]
    if name not in table:
        raise ProtocolError(ErrorCode.UNKNOWN, f"unknown {side} '{name}'; known: {', '.join(table)}", seq)
    count, build = table[name]
    if len(args) != count:
        raise ProtocolError(ErrorCode.FIELDS, f"{name} takes {count} fields after <seq>, got {len(args)}", seq)
    return build(seq, args)


def parse_command(line: bytes) -> Command:
    """Decode one line sent to the robot.

    Args:
        line: the bytes of one line, with or without its ``\\n``.

    Returns:
        The command.

    Raises:
        ProtocolError: garbage, bad checksum, unknown command, wrong field count or type; its
            ``seq`` is the line's sequence number once the checksum matched, else 0.
    """
    command = _decode(line, _COMMANDS, "command")
    if command.seq == SEQ_UNKNOWN:
        raise ProtocolError(ErrorCode.FIELDS, f"a command's sequence number must be 1..{SEQ_MAX}, got 0")
    return command


def parse_reply(line: bytes) -> Reply:
    """Decode one line sent by the robot; raises :class:`ProtocolError` as :func:`parse_command` does."""
    return _decode(line, _REPLIES, "reply")


def rejected_from_error(error: ProtocolError) -> Rejected:
    """The typed "rejected" value of a parse failure, as the robot-side state machine takes it."""
    return Rejected(error.code, error.text, error.seq)


__all__ = [
    "MAX_LINE_BYTES", "ProtocolError", "checksum",
    "encode_command", "encode_reply", "parse_command", "parse_reply", "rejected_from_error",
]  # fmt: skip
