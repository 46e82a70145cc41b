"""Session layer speed, as ratios against a baseline measured in the same run.

Rows:
- read: imgnav's fault-tolerant reader (CRC-checked scan + decode + attach) against mcap's own
  seeking reader with the mcap-ros2 decoder doing the bare decode (baseline = 1.00).
- info: ``session info`` (full CRC-checked scan) against mcap's summary-only read.
- write: frames per second written as PNG and as JPEG (baseline: PNG).

Sessions are generated into a temporary folder; nothing here is a unit test.
"""

from __future__ import annotations

import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path

import cv2
import numpy as np
from mcap.reader import make_reader
from mcap_ros2.decoder import DecoderFactory

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from synthetic import make_frames

from imgnav.adapters.mcap import ImageFormat, SessionWriter, open_session


def _best_of(repeats: int, fn: Callable[[], object]) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _write(path: Path, frames: list, fmt: ImageFormat) -> None:  # type: ignore[type-arg]
    with SessionWriter(path, image_format=fmt) as writer:
        for frame in frames:
            writer.write_frame(frame)


def _baseline_read(path: Path) -> int:
    n = 0
    with open(path, "rb") as f:
        reader = make_reader(f, decoder_factories=[DecoderFactory()])
        for _schema, channel, _message, decoded in reader.iter_decoded_messages():
            if channel.topic == "/camera/image/compressed":
                cv2.imdecode(np.frombuffer(decoded.data, np.uint8), cv2.IMREAD_COLOR)
                n += 1
    return n


def _imgnav_read(path: Path) -> int:
    return sum(1 for _ in open_session(path).frames())


def _summary_only(path: Path) -> object:
    with open(path, "rb") as f:
        return make_reader(f).get_summary()


def rows() -> list[tuple[str, str, float, float]]:
    frames = make_frames(200, width=320, height=240, seed=3)
    rows: list[tuple[str, str, float, float]] = []
    with tempfile.TemporaryDirectory() as tmp:
        png, jpg = Path(tmp) / "png.mcap", Path(tmp) / "jpg.mcap"
        t_png = _best_of(3, lambda: _write(png, frames, ImageFormat.PNG))
        t_jpg = _best_of(3, lambda: _write(jpg, frames, ImageFormat.JPEG))
        rows.append(("write 200 frames 320x240", "PNG (baseline)", t_png, 1.0))
        rows.append(("write 200 frames 320x240", "JPEG q95", t_jpg, t_jpg / t_png))
        assert _imgnav_read(jpg) == _baseline_read(jpg) == 200
        t_base = _best_of(3, lambda: _baseline_read(jpg))
        t_ours = _best_of(3, lambda: _imgnav_read(jpg))
        rows.append(("read 200 JPEG frames", "mcap reader + decode (baseline)", t_base, 1.0))
        rows.append(("read 200 JPEG frames", "imgnav frames() (CRC, attach)", t_ours, t_ours / t_base))
        t_sum = _best_of(3, lambda: _summary_only(jpg))
        t_info = _best_of(3, lambda: open_session(jpg).info())
        rows.append(("session info", "mcap summary only (baseline)", t_sum, 1.0))
        rows.append(("session info", "imgnav info (full CRC scan)", t_info, t_info / t_sum))
    return rows
