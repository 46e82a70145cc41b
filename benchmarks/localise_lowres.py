"""Low-resolution queries: recall@1 of lab-query at 160x120 against the 320x240 lab-teach map, per remedy.

``python benchmarks/localise_lowres.py`` builds the map from ``sample_runs/lab-teach.mcap``
(``imgnav.api.graph.build_graph`` + ``train_index``), shrinks every zero-tilt lab-query frame to
160x120 and localises it with each variant: upsampling before SIFT (``min_detect_width_px``),
geometric verification on or off (``verify``), a lower SIFT contrast threshold. A query is correct
within 1 m and 45 deg of its true camera pose (as ``imgnav eval localise``).
"""

from __future__ import annotations

import dataclasses
import math
import time
from pathlib import Path

import cv2
import numpy as np

from imgnav.adapters.mcap import open_session
from imgnav.api.graph import build_graph
from imgnav.graph.model import MapGraph
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.session import Frame, Pose2D

RUNS = Path(__file__).resolve().parents[1] / "sample_runs"


def _truth(graph: MapGraph) -> dict[tuple[int, int], tuple[Pose2D, float]]:
    session = open_session(RUNS / "lab-teach.mcap")
    keys = [(n.node_id, j, v) for n in graph.nodes for j, v in enumerate(n.views)]
    poses = session.truth_at([v.stamp_ns for _n, _j, v in keys])
    return {(n, j): (p, v.pan_rad) for (n, j, v), p in zip(keys, poses, strict=True) if p is not None}


def _ok(stored: tuple[Pose2D, float], frame: Frame) -> bool:
    (sp, span), qp = stored, frame.truth.pose if frame.truth and frame.truth.pose else None
    if qp is None or frame.head is None:
        return False
    h = abs(math.remainder((qp.yaw_rad + frame.head.pan_rad) - (sp.yaw_rad + span), 2 * math.pi))
    return math.hypot(qp.x_m - sp.x_m, qp.y_m - sp.y_m) <= 1.0 and h <= math.radians(45.0)


def main() -> None:
    graph, _ = build_graph([RUNS / "lab-teach.mcap"])
    truth = _truth(graph)
    queries = [f for f in open_session(RUNS / "lab-query.mcap").frames() if f.head and abs(f.head.tilt_rad) < 0.01]
    small = [dataclasses.replace(f, image=np.ascontiguousarray(cv2.resize(f.image, (160, 120),
                                                                          interpolation=cv2.INTER_AREA)))
             for f in queries]  # fmt: skip
    base = Params()
    loc_p = base.localise
    variants = {
        "320x240 queries (reference)": (base, queries),
        "160x120, no upsampling, verified": (dataclasses.replace(base, localise=dataclasses.replace(
            loc_p, min_detect_width_px=0)), small),
        "160x120, upsampled x2, verified": (base, small),
        "160x120, upsampled x2, not verified": (dataclasses.replace(base, localise=dataclasses.replace(
            loc_p, verify="none")), small),
        "160x120, upsampled x2, verified, RootSIFT": (dataclasses.replace(base, features=dataclasses.replace(
            base.features, root_sift=True)), small),
        "160x120, no upsampling, contrast 0.02": (dataclasses.replace(base, localise=dataclasses.replace(
            loc_p, min_detect_width_px=0), features=dataclasses.replace(base.features, contrast_threshold=0.02)),
            small),
    }  # fmt: skip
    index = train_index(graph, base.localise)
    print(f"{'variant':<40} {'queries':>7} {'recall@1':>9} {'median ms':>10} {'keypoints':>10}")
    for name, (params, frames) in variants.items():
        loc = Localiser(graph, index, params)
        hits, times, kps = 0, [], []
        for f in frames:
            feats = loc.features(f.image)
            kps.append(len(feats))
            if not len(feats):
                continue
            t0 = time.perf_counter()
            r = loc.localise(f.frame_id, feats)
            times.append(time.perf_counter() - t0)
            hits += bool(r.best and (r.best.node, r.best.view) in truth and _ok(truth[(r.best.node, r.best.view)], f))
        print(f"{name:<40} {len(frames):>7} {hits / len(frames):>9.3f} {1e3 * float(np.median(times)):>10.1f} "
              f"{float(np.median(kps)):>10.0f}")


if __name__ == "__main__":
    main()
