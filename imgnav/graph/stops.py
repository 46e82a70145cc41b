"""Stops: the zero-tilt frames taken at one robot position, grouped from a stream of frames ([S08] II-C).

This module holds :class:`Stop` (one panorama: the frames of one stop and the source they came
from) and :class:`StopAssembler`, which groups a recorded session's or a live robot's frames into
stops as they come (consecutive panorama frames at one odometry pose; floor views skipped), for the
map builders of :mod:`imgnav.graph.build` and the exploration scores that count stops as they do.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from imgnav.params import GraphParams
from imgnav.session.model import Frame, Pose2D


@dataclass(slots=True)
class Stop:
    """The zero-tilt frames taken at one robot position: a panorama ([S08] II-C)."""

    frames: list[Frame] = field(default_factory=list)
    source: int = 0

    @property
    def odom(self) -> Pose2D | None:
        return self.frames[0].odom if self.frames else None


class StopAssembler:
    """Groups a stream of frames into stops: consecutive panorama frames at one odometry pose.

    A frame is a panorama view when its head tilt is within ``panorama_max_tilt_rad`` of level;
    floor views (tilted) are skipped. A stop ends when the odometry changes, a pan repeats, or the
    source changes.
    """

    def __init__(self, params: GraphParams) -> None:
        self.params = params
        self._current = Stop()

    def push(self, frame: Frame, source: int = 0) -> Stop | None:
        """Add a frame; returns the finished previous stop when this frame starts a new one."""
        tilt = frame.head.tilt_rad if frame.head is not None else 0.0
        if abs(tilt) > self.params.panorama_max_tilt_rad:
            return None
        cur = self._current
        same = bool(cur.frames) and cur.source == source and _same_pose(cur.odom, frame.odom) and not any(
            f.head is not None and frame.head is not None and abs(f.head.pan_rad - frame.head.pan_rad) < 1e-6
            for f in cur.frames
        )
        if same or not cur.frames:
            cur.frames.append(frame)
            cur.source = source
            return None
        self._current = Stop([frame], source)
        return cur

    def flush(self) -> Stop | None:
        """The last, unfinished stop (end of the stream)."""
        cur, self._current = self._current, Stop()
        return cur if cur.frames else None


def _by_pan(frames: list[Frame]) -> list[Frame]:
    return sorted(frames, key=lambda f: f.head.pan_rad if f.head is not None else 0.0)


def _same_pose(a: Pose2D | None, b: Pose2D | None) -> bool:
    if a is None or b is None:
        return a is b
    return abs(a.x_m - b.x_m) < 1e-6 and abs(a.y_m - b.y_m) < 1e-6 and abs(a.yaw_rad - b.yaw_rad) < 1e-6


__all__ = ["Stop", "StopAssembler"]
