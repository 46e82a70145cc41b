"""A :class:`Robot` that records everything it sees and is sent into an MCAP session.

Frames (image, calibration, head angles, odometry) are written as they are captured, and each
motion command as a ``std_msgs/String`` on ``/imgnav/command``, so the batch commands can re-process
a live run. The recording is closed (finalised, readable) whatever ends the run.
"""

from __future__ import annotations

import time
from pathlib import Path
from types import TracebackType

from imgnav.adapters.mcap import ImageFormat, SessionWriter
from imgnav.control.robot import Motion, Robot
from imgnav.session import CameraCalibration, Frame, Pose2D

COMMAND_TOPIC = "/imgnav/command"


class RecordingRobot:
    """Wraps any robot; ``close()`` (or the ``with`` block) finalises the MCAP file."""

    def __init__(self, robot: Robot, path: Path) -> None:
        self.robot = robot
        self.writer = SessionWriter(path, image_format=ImageFormat.JPEG, jpeg_quality=90)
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

    def _command(self, text: str) -> None:
        self.writer.write_message(COMMAND_TOPIC, "std_msgs/msg/String", {"data": text}, time.time_ns())

    def move(self, distance_m: float) -> Motion:
        self._command(f"move {distance_m:.3f}")
        return self.robot.move(distance_m)

    def turn(self, angle_rad: float) -> Motion:
        self._command(f"turn {angle_rad:.4f}")
        return self.robot.turn(angle_rad)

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


__all__ = ["COMMAND_TOPIC", "RecordingRobot"]
