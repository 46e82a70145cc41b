"""The robot side of the line protocol as a pure state machine: decoded commands in, replies out.

:class:`RobotServer` wraps any :class:`~imgnav.robot.Robot` (the simulator in
``imgnav sim serve``; firmware would implement the same rules). It does no I/O and reads no
clock: time enters as ``now_s`` (seconds, any monotonic origin) on every call, so tests drive it
with a fake clock.

* ``VEL`` is continuous motion: :meth:`RobotServer.tick` integrates it by calling the robot's
  ``move(v dt)`` and ``turn(w dt)`` in steps of at most ``step_s``.
* Watchdog: while a ``VEL`` with non-zero speed is in force and no valid command (heartbeats
  included; ``$STATUS`` excluded, since a monitor may send it) arrived for ``watchdog_s``, the
  motors stop; motion is integrated only up to that deadline, so the robot never drives past it.
* A rejected line (:class:`~imgnav.control.robot_messages.Rejected`) is counted, answered with
  ``$ERR`` and never executed; it does not feed the watchdog.
* A command repeated with the sequence number of one of the last few motion commands (a
  driver's retry after a lost reply) is answered from a cache, not executed twice.
"""

from __future__ import annotations

import math
from collections import OrderedDict
from dataclasses import dataclass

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
    Rejected,
    Reply,
    StatusReport,
    StatusRequest,
    StopNow,
    TurnBy,
    Velocity,
)
from imgnav.robot import Motion, Robot
from imgnav.session import Frame

_REPLY_CACHE = 16  # motion replies kept for retries


@dataclass(frozen=True, slots=True)
class ServerParams:
    """Limits and timing of the robot side."""

    watchdog_s: float = 0.5  # stop a VEL motion after this long without a valid command
    step_s: float = 0.02  # VEL integration step
    max_speed_mps: float = 1.0
    max_turn_rps: float = 3.0
    max_move_m: float = 10.0
    max_turn_rad: float = 4.0 * math.pi
    max_pan_rad: float = math.pi
    max_tilt_rad: float = math.pi / 2.0


class RobotServer:
    """Executes decoded protocol commands on a robot, with a VEL integrator and a watchdog."""

    def __init__(self, robot: Robot, params: ServerParams | None = None, now_s: float = 0.0) -> None:
        self.robot = robot
        self.params = params or ServerParams()
        self.v_mps = 0.0
        self.w_radps = 0.0
        self.pan_rad = 0.0
        self.tilt_rad = 0.0
        self.bumped = False
        self.rejected = 0  # lines rejected (never executed)
        self.executed = 0  # valid commands handled
        self.watchdog_stops = 0
        self.stopped_at_s: float | None = None  # when the watchdog last stopped the motors
        self.generation = 0  # changes whenever the robot or its head moved (camera frames go stale)
        self._last_valid_s = now_s
        self._last_tick_s = now_s
        self._replies: OrderedDict[int, Reply] = OrderedDict()

    @property
    def moving(self) -> bool:
        """A VEL with non-zero speed is in force."""
        return self.v_mps != 0.0 or self.w_radps != 0.0

    def handle(self, command: Command, now_s: float) -> Reply:
        """Execute one valid command at time ``now_s`` and return its reply."""
        self.tick(now_s)
        if not isinstance(command, StatusRequest):  # a monitor's query is no sign that the driver lives
            self._last_valid_s = now_s
        self.executed += 1
        cached = self._replies.get(command.seq)
        if cached is not None and isinstance(command, MoveBy | TurnBy | PointHead):
            return cached
        reply = self._execute(command, now_s)
        if isinstance(command, MoveBy | TurnBy | PointHead):
            self._replies[command.seq] = reply
            while len(self._replies) > _REPLY_CACHE:
                self._replies.popitem(last=False)
        return reply

    def reject(self, rejected: Rejected, now_s: float) -> ErrorReply:
        """Count a line that did not decode and return its ``$ERR`` reply; nothing is executed."""
        self.tick(now_s)
        self.rejected += 1
        return ErrorReply(rejected.seq, rejected.code, rejected.text)

    def tick(self, now_s: float) -> None:
        """Advance a VEL motion to ``now_s`` (never past the watchdog deadline) and run the watchdog."""
        deadline_s = self._last_valid_s + self.params.watchdog_s
        until_s = min(now_s, deadline_s)
        if self.moving and until_s > self._last_tick_s:
            self._integrate(until_s - self._last_tick_s)
        self._last_tick_s = max(self._last_tick_s, now_s)
        if self.moving and now_s >= deadline_s:
            self._halt()
            self.watchdog_stops += 1
            self.stopped_at_s = deadline_s

    def status(self, seq: int) -> StatusReport:
        """The ``$STATUS`` reply."""
        return StatusReport(seq, self.moving, self.v_mps, self.w_radps, self.rejected, self.watchdog_stops)

    def capture(self) -> Frame:
        """One camera frame at the current head angles (the camera stream calls this)."""
        return self.robot.capture(self.pan_rad, self.tilt_rad)

    def shutdown(self) -> None:
        """Stop the motors (the server is going away)."""
        self._halt()

    def _halt(self) -> None:
        self.v_mps = self.w_radps = 0.0
        self.robot.stop()

    def _integrate(self, dt_s: float) -> None:
        steps = max(1, math.ceil(dt_s / self.params.step_s - 1e-9))
        step_s = dt_s / steps
        for _ in range(steps):
            if self.v_mps != 0.0:
                motion = self.robot.move(self.v_mps * step_s)
                self.bumped = motion.bumped
                if motion.bumped:
                    self._halt()
            if self.w_radps != 0.0:
                self.robot.turn(self.w_radps * step_s)
            self.generation += 1
            if not self.moving:
                return

    def _execute(self, command: Command, now_s: float) -> Reply:
        error = self._out_of_range(command)
        if error is not None:
            return ErrorReply(command.seq, ErrorCode.RANGE, error)
        match command:
            case Velocity(seq, v, w):
                self.v_mps, self.w_radps = v, w
                self._last_tick_s = now_s
                if not self.moving:
                    self.robot.stop()
                return Ack(seq)
            case MoveBy(seq, distance_m):
                self._halt()
                return self._done(seq, self.robot.move(distance_m))
            case TurnBy(seq, angle_rad):
                self._halt()
                return self._done(seq, self.robot.turn(angle_rad))
            case PointHead(seq, pan, tilt):
                self.pan_rad, self.tilt_rad = pan, tilt
                self.generation += 1
                odom = self.robot.odometry()
                return Done(seq, odom.x_m, odom.y_m, odom.yaw_rad, self.bumped)
            case OdomRequest(seq):
                odom = self.robot.odometry()
                return OdomReport(seq, odom.x_m, odom.y_m, odom.yaw_rad, self.bumped)
            case StopNow(seq):
                self._halt()
                return Ack(seq)
            case Heartbeat(seq):
                return Ack(seq)
            case StatusRequest(seq):
                return self.status(seq)

    def _done(self, seq: int, motion: Motion) -> Done:
        self.bumped = motion.bumped
        self.generation += 1
        return Done(seq, motion.odom.x_m, motion.odom.y_m, motion.odom.yaw_rad, motion.bumped)

    def _out_of_range(self, command: Command) -> str | None:
        p = self.params
        checks: tuple[tuple[str, float, float], ...] = ()
        match command:
            case Velocity(_, v, w):
                checks = (("v_mps", v, p.max_speed_mps), ("w_radps", w, p.max_turn_rps))
            case MoveBy(_, m):
                checks = (("distance_m", m, p.max_move_m),)
            case TurnBy(_, rad):
                checks = (("angle_rad", rad, p.max_turn_rad),)
            case PointHead(_, pan, tilt):
                checks = (("pan_rad", pan, p.max_pan_rad), ("tilt_rad", tilt, p.max_tilt_rad))
        for name, value, limit in checks:
            if abs(value) > limit:
                return f"{name} {value:g} outside +-{limit:g}"
        return None


__all__ = ["RobotServer", "ServerParams"]
