"""Simulator speed: milliseconds per rendered frame, and the time to record 100 stops of ``lab``.

Targets (issue 3): <= 60 ms per 320x240 frame on one core; 100 stops of ``lab`` in under 2 minutes.
Ratios are against the 320x240 lab frame measured in the same run.
"""

from __future__ import annotations

import math
import tempfile
import time
from pathlib import Path

import cv2
import numpy as np

from imgnav.adapters.world_files import load_world
from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.session import HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene

Row = tuple[str, str, float, float]
VIEWS = [(Pose2D(1.5, 1.5, 0.3), 0.0), (Pose2D(6.0, 1.2, 1.8), 0.0), (Pose2D(9.0, 4.0, 3.0), 30.0),
         (Pose2D(3.0, 3.8, -2.0), 30.0)]  # fmt: skip


def _ms_per_frame(world: str, width: int, height: int, repeats: int = 5) -> float:
    scene = Scene.from_world(load_world(world))
    camera = Camera.default(width, height)
    rng = np.random.default_rng(0)
    for pose, tilt in VIEWS:  # warm the ray-fan and texture caches
        render_view(scene, camera, pose, HeadAngles(0.0, math.radians(tilt)), 0.4, SensorEffects(), rng)
    best = math.inf
    for _ in range(repeats):
        t0 = time.perf_counter()
        for pose, tilt in VIEWS:
            render_view(scene, camera, pose, HeadAngles(0.0, math.radians(tilt)), 0.4, SensorEffects(), rng)
        best = min(best, (time.perf_counter() - t0) / len(VIEWS))
    return best * 1000.0


def rows() -> list[Row]:
    cv2.setNumThreads(1)  # one core, as the target says
    base = _ms_per_frame("lab", 320, 240)
    out: list[Row] = [("render lab 320x240", "ms/frame (baseline, target <= 60)", base, 1.0)]
    big = _ms_per_frame("lab", 640, 480)
    out.append(("render lab 640x480", "ms/frame", big, big / base))
    corridor = _ms_per_frame("corridor-t", 320, 240)
    out.append(("render corridor-t 320x240", "ms/frame", corridor, corridor / base))
    with tempfile.TemporaryDirectory() as tmp:
        t0 = time.perf_counter()
        report = record_to_file(RecordRequest("lab", stops=100, seed=0), Path(tmp) / "lab.mcap")
        seconds = time.perf_counter() - t0
    per_frame_ms = 1000.0 * seconds / report.frames
    out.append((f"record lab {report.stops} stops", "s total (target < 120)", seconds, per_frame_ms / base))
    return out
