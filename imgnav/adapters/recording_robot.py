"""A :class:`Robot` that records everything it sees and is sent into an MCAP session.

Frames (image, calibration, head angles, odometry, and the simulator's ground truth where the
robot gives it) are written as they are captured, and each motion command as a ``std_msgs/String``
on ``/imgnav/command`` once the robot has answered it: ``move 0.500``, ``turn -0.8727``, with
`` bumped`` appended when the bump sensor stopped the motion (``move 0.500 bumped``) and
`` failed`` when the command raised. The batch commands re-process the run; ``imgnav eval explore``
counts its collisions from the commands (:func:`read_commands`). The recording is closed
(finalised, readable) whatever ends the run.
"""

from __future__ import annotations

import contextlib
import time
from collections.abc import Callable
from pathlib import Path
from types import TracebackType

from imgnav.adapters.mcap import ImageFormat, SessionWriter
from imgnav.adapters.mcap.decoding import ChannelDecoders
from imgnav.adapters.mcap.messages import string_from_msg
from imgnav.adapters.mcap.scan import McapScan
from imgnav.errors import SessionError
from imgnav.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D

COMMAND_TOPIC = "/imgnav/command"
BUMPED = "bumped"  # the last word of a command whose motion the bump sensor stopped
FAILED = "failed"  # ...of a command that raised (link lost, say)


class RecordingRobot:
    """Wraps any robot; ``close()`` (or the ``with`` block) finalises the MCAP file."""

    def __init__(self, robot: Robot, path: Path, metadata: dict[str, str] | None = None) -> None:
        """Args: the robot to wrap; the MCAP file to write; extra ``imgnav`` metadata (world, policy...)."""
        self.robot = robot
        self.writer = SessionWriter(path, image_format=ImageFormat.JPEG, jpeg_quality=90, metadata=metadata)
        self.frames = 0
        self._closed = False

    @property
    def calibration(self) -> CameraCalibration:
        return self.robot.calibration

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        frame = self.robot.capture(pan_rad, tilt_rad)
        self.writer.write_frame(frame)
        self.frames += 1
        return frame

    @property
    def travelled_m(self) -> float | None:
        """The wrapped robot's true distance driven where it knows it (the simulator), else None."""
        value = getattr(self.robot, "travelled_m", None)
        return float(value) if isinstance(value, int | float) else None

    def _command(self, text: str) -> None:
        self.writer.write_message(COMMAND_TOPIC, "std_msgs/msg/String", {"data": text}, time.time_ns())

    def _commanded(self, text: str, motion: Callable[[], Motion]) -> Motion:
        """Run a motion, then record it with what it did (bumped, or failed when it raised)."""
        try:
            done = motion()
        except BaseException:
            with contextlib.suppress(SessionError):  # the motion's error is the one to report
                self._command(f"{text} {FAILED}")
            raise
        self._command(f"{text} {BUMPED}" if done.bumped else text)
        return done

    def move(self, distance_m: float) -> Motion:
        return self._commanded(f"move {distance_m:.3f}", lambda: self.robot.move(distance_m))

    def turn(self, angle_rad: float) -> Motion:
        return self._commanded(f"turn {angle_rad:.4f}", lambda: self.robot.turn(angle_rad))

    def odometry(self) -> Pose2D:
        return self.robot.odometry()

    def stop(self) -> None:
        self.robot.stop()

    def close(self) -> Path | None:
        if self._closed:
            return None
        self._closed = True
        return self.writer.close()

    def __enter__(self) -> RecordingRobot:
        return self

    def __exit__(self, kind: type[BaseException] | None, error: BaseException | None, tb: TracebackType | None
                 ) -> None:  # fmt: skip
        self.close()


def read_commands(path: Path) -> list[str]:
    """The command texts a :class:`RecordingRobot` wrote to ``path``, in the order written.

    Raises:
        SessionError: the file is missing or not MCAP.
    """
    decoders, texts = ChannelDecoders(), []
    for schema, channel, message in McapScan(Path(path)):
        if channel.topic != COMMAND_TOPIC:
            continue
        decoder = decoders.for_channel(schema, channel)
        if decoder is not None:
            texts.append(string_from_msg(decoder(message.data)))
    return texts


def command_bumped(text: str) -> bool:
    """Whether a recorded command's motion was stopped by the bump sensor (``move 0.500 bumped``)."""
    return text.split()[-1:] == [BUMPED]


__all__ = ["BUMPED", "COMMAND_TOPIC", "FAILED", "RecordingRobot", "command_bumped", "read_commands"]
