"""Map building speed on the committed lab-teach run, as ratios against a baseline of the same run.

Rows (value: frames/s or ms; ratio: cost against the baseline row of its group):
- build: ``graph build`` (sequence and incremental) frames per second, against reading and
  decoding the same frames alone (baseline 1.00; ratio = build time / read time).
- stages: SIFT per stored view and the five-point relative pose per edge, in milliseconds, against
  decoding one JPEG view (baseline).
"""

from __future__ import annotations

import math
import time
from pathlib import Path

import cv2

from imgnav.adapters.mcap import open_session
from imgnav.api.graph import BuildOptions, build_graph
from imgnav.graph.features import SiftExtractor
from imgnav.graph.model import RelativePose
from imgnav.graph.relpose import node_pose
from imgnav.params import Params

RUN = Path(__file__).resolve().parents[1] / "sample_runs" / "lab-teach.mcap"


def rows() -> list[tuple[str, str, float, float]]:
    t0 = time.perf_counter()
    frames = list(open_session(RUN).frames())
    read_s = time.perf_counter() - t0
    n = len(frames)
    out = [("graph build frames/s", "read + decode only (baseline)", n / read_s, 1.0)]
    for builder in ("sequence", "incremental"):
        t0 = time.perf_counter()
        _graph, report = build_graph([RUN], BuildOptions(builder=builder))
        seconds = time.perf_counter() - t0
        out.append(("graph build frames/s", f"{builder} ({report.nodes} nodes)", n / seconds, seconds / read_s))
    views = [f for f in frames if f.head is not None and abs(f.head.tilt_rad) < math.radians(1.0)][:80]
    jpegs = [cv2.imencode(".jpg", f.image)[1] for f in views]
    t0 = time.perf_counter()
    for j in jpegs:
        cv2.imdecode(j, cv2.IMREAD_COLOR)
    decode_ms = (time.perf_counter() - t0) * 1e3 / len(jpegs)
    extract = SiftExtractor(Params().features)
    t0 = time.perf_counter()
    for f in views:
        extract(f.image)
    sift_ms = (time.perf_counter() - t0) * 1e3 / len(views)
    seq, _ = build_graph([RUN])
    p = Params()
    calib = frames[0].calibration
    assert calib is not None
    t0 = time.perf_counter()
    pairs = list(zip(seq.nodes[:-1], seq.nodes[1:], strict=True))[:20]
    for a, b in pairs:
        assert a.odom is not None and b.odom is not None
        node_pose(a, b, calib, p.features, p.relpose, RelativePose.between(a.odom, b.odom))
    pose_ms = (time.perf_counter() - t0) * 1e3 / len(pairs)
    out += [
        ("graph stage ms", "decode one 320x240 JPEG (baseline)", decode_ms, 1.0),
        ("graph stage ms", "SIFT per view (500 max)", sift_ms, sift_ms / decode_ms),
        ("graph stage ms", "relative pose per edge (8 pairs)", pose_ms, pose_ms / decode_ms),
    ]
    return out
