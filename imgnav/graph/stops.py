"""Stops: the zero-tilt frames taken at one robot position, grouped from a stream of frames ([S08] II-C).

This module holds :class:`Stop` (the frames of one stop and the source they came from) and the one
rule that groups a stream of frames into stops, :class:`StopGrouper`: consecutive frames of one
source at one odometry pose, no head angles twice. :class:`StopAssembler` applies it to the panorama
views (floor views skipped) for the map builders of :mod:`imgnav.graph.build` and the exploration
scores that count stops as they do; ``horizons`` applies it to the floor views of a recording that
has no stop log (:func:`imgnav.api.perception.session_stops`; one with a stop log says which views
each stop took, ``/imgnav/stop``).
"""

from __future__ import annotations

from collections.abc import Callable, Iterable, Iterator
from dataclasses import dataclass, field
from typing import TypeVar

from imgnav.params import GraphParams
from imgnav.session.model import Frame, Pose2D

T = TypeVar("T")


@dataclass(slots=True)
class Stop:
    """The zero-tilt frames taken at one robot position: a panorama ([S08] II-C)."""

    frames: list[Frame] = field(default_factory=list)
    source: int = 0

    @property
    def odom(self) -> Pose2D | None:
        return self.frames[0].odom if self.frames else None


class StopGrouper:
    """Groups a stream of frames into stops as they come.

    A stop is consecutive frames of one source taken at one odometry pose (frames without odometry
    count as one pose) with no head angles (pan and tilt) twice: a robot that looks the same way
    again has started another stop. A frame without head angles is taken as looking straight ahead,
    so a stream of plain photos is a stop a photo.
    """

    def __init__(self) -> None:
        self._current = Stop()

    def push(self, frame: Frame, source: int = 0) -> Stop | None:
        """Add a frame; returns the finished previous stop when this frame starts a new one."""
        cur = self._current
        same = bool(cur.frames) and cur.source == source and _same_pose(cur.odom, frame.odom) and not any(
            _same_angles(f, frame) for f in cur.frames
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


class StopAssembler:
    """:class:`StopGrouper` over the panorama views: frames whose head tilt is within ``panorama_max_tilt_rad``
    of level ([S08] II-C); floor views (tilted) are skipped."""

    def __init__(self, params: GraphParams) -> None:
        self.params = params
        self._grouper = StopGrouper()

    def push(self, frame: Frame, source: int = 0) -> Stop | None:
        """Add a frame; returns the finished previous stop when this frame starts a new one."""
        tilt = frame.head.tilt_rad if frame.head is not None else 0.0
        if abs(tilt) > self.params.panorama_max_tilt_rad:
            return None
        return self._grouper.push(frame, source)

    def flush(self) -> Stop | None:
        """The last, unfinished stop (end of the stream)."""
        return self._grouper.flush()


def _by_pan(frames: list[Frame]) -> list[Frame]:
    return sorted(frames, key=lambda f: f.head.pan_rad if f.head is not None else 0.0)


def grouped(items: Iterable[T], frame: Callable[[T], Frame], source: Callable[[T], str]) -> Iterator[list[T]]:
    """Any items that carry a frame and its source, grouped into stops by :class:`StopGrouper`'s rule."""
    grouper, sources, pending = StopGrouper(), dict[str, int](), list[T]()
    for item in items:
        if (done := grouper.push(frame(item), sources.setdefault(source(item), len(sources)))) is not None:
            yield pending[: len(done.frames)]
            del pending[: len(done.frames)]
        pending.append(item)
    if grouper.flush() is not None:
        yield pending


def _angles(frame: Frame) -> tuple[float, float]:
    return (0.0, 0.0) if frame.head is None else (frame.head.pan_rad, frame.head.tilt_rad)


def _same_angles(a: Frame, b: Frame) -> bool:
    (pan_a, tilt_a), (pan_b, tilt_b) = _angles(a), _angles(b)
    return abs(pan_a - pan_b) < 1e-6 and abs(tilt_a - tilt_b) < 1e-6


def _same_pose(a: Pose2D | None, b: Pose2D | None) -> bool:
    if a is None or b is None:
        return a is b
    return abs(a.x_m - b.x_m) < 1e-6 and abs(a.y_m - b.y_m) < 1e-6 and abs(a.yaw_rad - b.yaw_rad) < 1e-6


__all__ = ["Stop", "StopAssembler", "StopGrouper", "grouped"]
