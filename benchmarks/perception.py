"""Perception speed: segment + horizons + frontiers per frame, medians, one core; peak memory.

Targets: the learned floor (issue 21) <= 25 ms per 320x240 frame and <= 40 ms per 640x480 frame,
printed beside the classical method (issue 4: <= 10 and <= 33 ms). Frames are the floor views of
the lab-teach sample run (scaled up for 640x480). The ratio of a learned row is against the
classical row of the same size; of a classical or s08 640x480 row, against its 320x240 row. The
peak row runs each method alone in a fresh interpreter (this module only) over 20 frames at 640x480
and reports its peak resident memory (MB), against the classical method's.
"""

from __future__ import annotations

import resource
import subprocess
import sys
import time
from pathlib import Path

import cv2
import numpy as np

from imgnav.adapters.mcap import open_session
from imgnav.params import Params
from imgnav.perception.floor import FloorMethod, FloorModel, segment_floor
from imgnav.perception.frontier import detect_frontiers
from imgnav.perception.horizon import polar_from_mask
from imgnav.session import CameraCalibration, Frame

Row = tuple[str, str, float, float]
RUN = Path(__file__).resolve().parents[1] / "sample_runs" / "lab-teach.mcap"


def _scaled(frame: Frame, factor: int) -> tuple[np.ndarray, CameraCalibration]:
    calib = frame.calibration
    assert calib is not None
    if factor == 1:
        return frame.image, calib
    K = calib.K.copy()
    K[:2] *= factor
    K[0, 2] = (calib.cx + 0.5) * factor - 0.5
    K[1, 2] = (calib.cy + 0.5) * factor - 0.5
    image = cv2.resize(frame.image, None, fx=factor, fy=factor, interpolation=cv2.INTER_LINEAR)
    return image, CameraCalibration(calib.width_px * factor, calib.height_px * factor, K, calib.D,
                                    calib.distortion_model)  # fmt: skip


def _median_ms(frames: list[Frame], factor: int, method: FloorMethod, first_views: bool = False) -> float:
    params = Params()
    model: FloorModel | None = None
    times = []
    for frame in frames:
        image, calib = _scaled(frame, factor)
        assert frame.head is not None
        t0 = time.perf_counter()
        result = segment_floor(image, model, params.floor, method)
        polar = polar_from_mask(result.mask, calib, frame.head, 0.40, params.horizon)
        detect_frontiers(polar, params.frontier)
        times.append(time.perf_counter() - t0)
        model = None if first_views else result.model
    return 1000.0 * float(np.median(times[3:]))  # the first frames warm caches


def _frames() -> list[Frame]:
    return [f for f in open_session(RUN).frames() if f.head is not None and f.head.tilt_rad > 0.1][:60]


def _peak_mb(method: FloorMethod) -> float:
    """Peak resident memory (MB) of a process that perceives the frames at 640x480 with ``method``."""
    cv2.setNumThreads(1)
    _median_ms(_frames()[:20], 2, method)
    # VmHWM, not ru_maxrss: Linux carries ru_maxrss over from the parent across fork and exec
    status = Path("/proc/self/status")
    if status.exists():
        for line in status.read_text().splitlines():
            if line.startswith("VmHWM:"):
                return float(line.split()[1]) / 1024.0
    return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0


def _peak_in_fresh_process(method: FloorMethod) -> float:
    """:func:`_peak_mb` in a new interpreter that imports only this module (not the other benchmarks)."""
    here = str(Path(__file__).parent)
    code = (f"import sys; sys.path.insert(0, {here!r}); import perception; from imgnav.params import FloorMethod; "
            f"print(perception._peak_mb(FloorMethod({method.value!r})))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(done.stdout.strip().splitlines()[-1])


def rows() -> list[Row]:
    cv2.setNumThreads(1)
    frames = _frames()
    out: list[Row] = []
    classical = (_median_ms(frames, 1, FloorMethod.CLASSICAL), _median_ms(frames, 2, FloorMethod.CLASSICAL))
    learned = (_median_ms(frames, 1, FloorMethod.LEARNED), _median_ms(frames, 2, FloorMethod.LEARNED))
    for i, (size, target) in enumerate((("320x240", 25), ("640x480", 40))):
        out.append((f"perceive {size} learned", f"median ms/frame <= {target}, vs classical", learned[i],
                    learned[i] / classical[i]))
    peaks = {method: _peak_in_fresh_process(method) for method in (FloorMethod.CLASSICAL, FloorMethod.LEARNED)}
    out.append(("peak memory learned", "MB resident, vs classical", peaks[FloorMethod.LEARNED],
                peaks[FloorMethod.LEARNED] / peaks[FloorMethod.CLASSICAL]))  # fmt: skip
    for method in (FloorMethod.CLASSICAL, FloorMethod.S08):
        small = _median_ms(frames, 1, method)
        big = _median_ms(frames, 2, method)
        target_small, target_big = ("<= 10", "<= 33") if method is FloorMethod.CLASSICAL else ("", "")
        out.append((f"perceive 320x240 {method}", f"median ms/frame {target_small}".rstrip(), small, 1.0))
        out.append((f"perceive 640x480 {method}", f"median ms/frame {target_big}".rstrip(), big, big / small))
    first_small = _median_ms(frames, 1, FloorMethod.CLASSICAL, first_views=True)
    first_big = _median_ms(frames, 2, FloorMethod.CLASSICAL, first_views=True)
    out.append(("first view 320x240 classical", "no carried model, median ms/frame", first_small, 1.0))
    out.append(("first view 640x480 classical", "no carried model, median ms/frame", first_big,
                first_big / first_small))
    return out
