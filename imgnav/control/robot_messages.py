"""The typed messages of the robot line protocol: what a driver sends and what the robot answers.

The wire format (``$BODY*CS``) lives in :mod:`imgnav.adapters.robot_protocol`; this module holds
only the values, so the pure robot-side state machine (:mod:`imgnav.control.robot_server`) and
the drivers share them without doing I/O. Sequence numbers are 1..65535 (wrapping); 0 means
"unknown" and is used only in the error reply to a line whose sequence number cannot be trusted.
"""

from __future__ import annotations

import enum
from dataclasses import dataclass

SEQ_UNKNOWN = 0
SEQ_MAX = 65535


class ErrorCode(enum.StrEnum):
    """Why the robot rejected a line (the ``<code>`` field of ``$ERR``)."""

    GARBAGE = "garbage"  # not a ``$BODY*CS`` frame: no ``$``, no ``*``, not ASCII, too long
    CHECKSUM = "checksum"  # the checksum does not match the body
    UNKNOWN = "unknown"  # a well-formed line naming no known command
    FIELDS = "fields"  # wrong field count, or a field of the wrong type
    RANGE = "range"  # a value outside what the robot accepts (speed, distance, head angle)


@dataclass(frozen=True, slots=True)
class Velocity:
    """``$VEL``: drive continuously at ``v_mps`` forward and ``w_radps`` left until changed or stopped."""

    seq: int
    v_mps: float
    w_radps: float


@dataclass(frozen=True, slots=True)
class MoveBy:
    """``$MOVE``: drive straight by ``distance_m`` (negative: backwards); answered when done."""

    seq: int
    distance_m: float


@dataclass(frozen=True, slots=True)
class TurnBy:
    """``$TURN``: turn in place by ``angle_rad`` (left positive); answered when done."""

    seq: int
    angle_rad: float


@dataclass(frozen=True, slots=True)
class PointHead:
    """``$HEAD``: point the camera head (absolute angles, pan left positive, tilt down positive)."""

    seq: int
    pan_rad: float
    tilt_rad: float


@dataclass(frozen=True, slots=True)
class OdomRequest:
    """``$ODOM``: ask for the odometry pose."""

    seq: int


@dataclass(frozen=True, slots=True)
class StopNow:
    """``$STOP``: stop the motors now."""

    seq: int


@dataclass(frozen=True, slots=True)
class Heartbeat:
    """``$HB``: the driver is alive (feeds the watchdog)."""

    seq: int


@dataclass(frozen=True, slots=True)
class StatusRequest:
    """``$STATUS``: ask for the robot's state (moving, speeds, counters)."""

    seq: int


Command = Velocity | MoveBy | TurnBy | PointHead | OdomRequest | StopNow | Heartbeat | StatusRequest


@dataclass(frozen=True, slots=True)
class Ack:
    """``$ACK``: the command was accepted (VEL, STOP, HB)."""

    seq: int


@dataclass(frozen=True, slots=True)
class Done:
    """``$DONE``: a MOVE, TURN or HEAD finished; the odometry after it and the bump flag."""

    seq: int
    x_m: float
    y_m: float
    yaw_rad: float
    bumped: bool


@dataclass(frozen=True, slots=True)
class OdomReport:
    """``$ODOM`` reply: odometry pose ``T_odom_robot`` and whether the last motion bumped."""

    seq: int
    x_m: float
    y_m: float
    yaw_rad: float
    bumped: bool


@dataclass(frozen=True, slots=True)
class StatusReport:
    """``$STATUS`` reply: the robot's state and counters."""

    seq: int
    moving: bool  # a VEL with non-zero speed is in force
    v_mps: float
    w_radps: float
    rejected: int  # lines rejected so far (garbage, checksum, unknown, fields, range)
    watchdog_stops: int  # times the watchdog stopped the motors


@dataclass(frozen=True, slots=True)
class ErrorReply:
    """``$ERR``: the line was rejected and nothing was executed."""

    seq: int
    code: ErrorCode
    text: str


Reply = Ack | Done | OdomReport | StatusReport | ErrorReply


@dataclass(frozen=True, slots=True)
class Rejected:
    """A line that could not be decoded into a command: why, and its sequence number if trustworthy."""

    code: ErrorCode
    text: str
    seq: int = SEQ_UNKNOWN


__all__ = [
    "SEQ_UNKNOWN", "SEQ_MAX", "ErrorCode",
    "Velocity", "MoveBy", "TurnBy", "PointHead", "OdomRequest", "StopNow", "Heartbeat", "StatusRequest", "Command",
    "Ack", "Done", "OdomReport", "StatusReport", "ErrorReply", "Reply", "Rejected",
]  # fmt: skip
