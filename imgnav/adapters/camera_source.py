"""A live camera: the only module that opens ``cv2.VideoCapture``.

``source`` is what OpenCV takes: a device index (``"0"``), a video file, or a stream URL such
as ``imgnav sim serve``'s ``http://127.0.0.1:PORT/stream.mjpg`` (MJPEG over HTTP, read by
OpenCV's FFMPEG backend). A background thread reads frames as they come so that OpenCV's
buffer never holds stale images; :meth:`CameraSource.frame_after` returns the first frame that
arrived after a given moment (after the head stopped, say).
"""

from __future__ import annotations

import os
import threading
import time
from dataclasses import dataclass
from typing import Protocol

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LinkError

# FFmpeg logs a dropped stream on stderr itself; imgnav reports it as one line (AV_LOG_QUIET = -8)
os.environ.setdefault("OPENCV_FFMPEG_LOGLEVEL", "-8")


class FrameStream(Protocol):
    """What the serial driver needs from a camera (the in-memory fake in tests implements it too)."""

    def frame_after(self, t_s: float, timeout_s: float) -> NDArray[np.uint8]:
        """The first image that arrived after monotonic time ``t_s``; raises LinkError when lost."""
        ...

    def close(self) -> None: ...


@dataclass(frozen=True, slots=True)
class CameraParams:
    """How patient the camera reader is."""

    max_failures: int = 5  # consecutive failed reads before the stream counts as lost
    open_timeout_s: float = 5.0
    read_timeout_s: float = 2.0


class CameraSource:
    """Frames from ``cv2.VideoCapture(source)``, read continuously by a background thread."""

    def __init__(self, source: str, params: CameraParams | None = None) -> None:
        self.source = source
        self.params = params or CameraParams()
        p = self.params
        target: int | str = int(source) if source.isdigit() else source
        options = [cv2.CAP_PROP_OPEN_TIMEOUT_MSEC, round(p.open_timeout_s * 1000),
                   cv2.CAP_PROP_READ_TIMEOUT_MSEC, round(p.read_timeout_s * 1000)]  # fmt: skip
        self._capture = cv2.VideoCapture(target, cv2.CAP_ANY, options)
        if not self._capture.isOpened():
            self._capture.release()
            msg = f"camera '{source}' cannot be opened; pass a device index, a video file or a stream URL"
            raise LinkError(msg)
        self._cond = threading.Condition()
        self._image: NDArray[np.uint8] | None = None
        self._arrived_s = -1.0
        self._lost: str | None = None
        self._closing = threading.Event()
        self._thread = threading.Thread(target=self._read_loop, name="camera-reader", daemon=True)
        self._thread.start()

    def frame_after(self, t_s: float, timeout_s: float) -> NDArray[np.uint8]:
        """The first image (H, W, 3) uint8 BGR that arrived after monotonic time ``t_s``.

        Raises:
            LinkError: the stream is lost (``max_failures`` reads in a row failed), closed, or no
                new frame came within ``timeout_s``.
        """
        deadline = time.monotonic() + timeout_s
        with self._cond:
            while self._lost is None and (self._image is None or self._arrived_s <= t_s):
                remaining = deadline - time.monotonic()
                if remaining <= 0:
                    msg = f"camera stream lost: no frame from '{self.source}' for {timeout_s:g} s"
                    raise LinkError(msg)
                self._cond.wait(remaining)
            if self._lost is not None:
                raise LinkError(self._lost)
            assert self._image is not None
            return self._image

    def close(self) -> None:
        """Stop the reader and release the capture (idempotent)."""
        self._closing.set()
        self._thread.join()
        self._capture.release()

    def _read_loop(self) -> None:
        failures = 0
        while not self._closing.is_set():
            ok, image = self._capture.read()
            if ok and image is not None:
                failures = 0
                with self._cond:
                    self._image, self._arrived_s = np.ascontiguousarray(image, dtype=np.uint8), time.monotonic()
                    self._cond.notify_all()
                continue
            failures += 1
            if failures >= self.params.max_failures:
                with self._cond:
                    self._lost = f"camera stream lost: {failures} reads from '{self.source}' failed in a row"
                    self._cond.notify_all()
                return
            time.sleep(0.05)


__all__ = ["CameraParams", "CameraSource", "FrameStream"]
