"""A :class:`Robot` that records everything it sees and is sent into an MCAP session.

Frames (image, calibration, head angles, odometry, and the simulator's ground truth where the
robot gives it) are written as they are captured, and handed on as the file holds them (the image
through its JPEG), and each motion command as a ``std_msgs/String``
on ``/imgnav/command`` once the robot has answered it: ``move 0.500``, ``turn -0.8727``, with
`` bumped`` appended when the bump sensor stopped the motion (``move 0.500 bumped``) and
`` failed`` when the command raised. The batch commands re-process the run; ``imgnav eval explore``
counts its collisions from the commands (:func:`read_commands`). An explorer logs what it
decided through the recorder too (it is a :class:`imgnav.control.explore_run.Journal`): each stop on
``/imgnav/stop`` and each re-anchoring on ``/imgnav/anchor`` (JSON in ``std_msgs/String``,
:mod:`imgnav.session.journal`), so the run replays offline (:func:`read_journal`). The recording is
closed (finalised, readable) whatever ends the run.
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
from imgnav.adapters.mcap.scan import McapScan, summary_topics
from imgnav.errors import SessionError
from imgnav.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D
from imgnav.session.journal import AnchorRecord, StopRecord

COMMAND_TOPIC = "/imgnav/command"
STOP_TOPIC = "/imgnav/stop"
ANCHOR_TOPIC = "/imgnav/anchor"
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
        frame = self.writer.write_frame_as_read(self.robot.capture(pan_rad, tilt_rad))
        self.frames += 1
        return frame  # as the recording holds it (through its JPEG): what the robot acts on replays exactly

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

    def stopped(self, record: StopRecord) -> None:
        """Log a stop the explorer made (its views, checks and links)."""
        self.writer.write_message(STOP_TOPIC, "std_msgs/msg/String", {"data": record.to_json()}, time.time_ns())

    def anchored(self, map_from_odom: Pose2D) -> None:
        """Log a re-anchoring: it applies to the frames recorded from now on."""
        text = AnchorRecord(self.frames, map_from_odom).to_json()
        self.writer.write_message(ANCHOR_TOPIC, "std_msgs/msg/String", {"data": text}, time.time_ns())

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


def read_journal(path: Path) -> tuple[list[StopRecord], list[AnchorRecord]]:
    """The stops and re-anchorings an explorer logged in ``path``, in the order logged (both empty for a
    recording without them: ``sim record``, a teleoperated run).

    Raises:
        SessionError: the file is missing or not MCAP, or a record is damaged.
    """
    stops: list[StopRecord] = []
    anchors: list[AnchorRecord] = []
    topics = summary_topics(Path(path))
    if topics is not None and STOP_TOPIC not in topics:  # most logs: the summary says so, no scan
        return stops, anchors
    decoders = ChannelDecoders()
    for schema, channel, message in McapScan(Path(path)):
        if channel.topic not in (STOP_TOPIC, ANCHOR_TOPIC):
            continue
        decoder = decoders.for_channel(schema, channel)
        if decoder is None:
            continue
        text = string_from_msg(decoder(message.data))
        if channel.topic == STOP_TOPIC:
            stops.append(StopRecord.from_json(text, str(path)))
        else:
            anchors.append(AnchorRecord.from_json(text, str(path)))
    return stops, anchors


def command_bumped(text: str) -> bool:
    """Whether a recorded command's motion was stopped by the bump sensor (``move 0.500 bumped``)."""
    return text.split()[-1:] == [BUMPED]


__all__ = ["ANCHOR_TOPIC", "BUMPED", "COMMAND_TOPIC", "FAILED", "STOP_TOPIC", "RecordingRobot", "command_bumped",
           "read_commands", "read_journal"]
