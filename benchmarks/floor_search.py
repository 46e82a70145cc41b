"""Search the default floor method's first-view knobs (``FloorParams.first_view_*``) on floor-dev.

Usage (from the repository root)::

    .venv/bin/python benchmarks/floor_search.py          # 2-fold by clip, then the full set
    .venv/bin/python benchmarks/floor_search.py --rounds 1

Every floor-dev photo is a first view (``model=None``), so only the first-view knobs matter there.
Protocol (honest): coordinate search (each knob in turn over its grid, the others held, ``--rounds``
sweeps, knobs visited in a fixed order, ties keep the current value) tuned on one fold and scored
on the other; fold A = Hypersim + Library_01, Mall_03, hospital_01, fold B = Living_room_01,
corridor_01, lobby_01. The same search on the whole set gives the final choice; the held-out
scores estimate how well it generalises. The sample runs (sessions, 4 first views) and the
first-view time per frame are checked for every result; the GrabCut grid stops where a first
view would run over ~8 ms at 320x240. Score: mean IoU over a fold's images.
"""

from __future__ import annotations

import argparse
import dataclasses
import time

import cv2
import numpy as np
from floor_eval import Image, Mask, clip_of, eval_runs, iou, load_floor_dev, load_runs

from imgnav.params import FloorParams
from imgnav.perception.floor import FloorMethod, segment_floor

Data = list[tuple[str, Image, Mask]]
FOLD_A = {"hypersim", "Library_01", "Mall_03", "hospital_01"}
GRID: dict[str, tuple[object, ...]] = {
    "first_view_prior_strength": (0.0, 0.5, 1.0, 1.5, 2.0, 3.0, 4.0),
    "first_view_edge_penalty": (0.0, 1.0, 2.0, 3.0, 4.0, 6.0),
    "first_view_background_above_edge": (False, True),
    "first_view_background_height": (0.1, 0.2, 0.3, 0.4),
    "first_view_background_weight": (0.2, 0.35, 0.5, 0.7),
    "first_view_grow_edge_max": (0.0, 0.3, 0.5, 0.7),
    "first_view_grabcut_iterations": (0, 1),  # 2 iterations: ~11.6 ms a first view at 320x240, over 8 ms
    "first_view_grabcut_width_px": (48, 64),  # 96 px: over the 320x240 budget as well
}


def score(data: Data, params: FloorParams) -> float:
    """Mean first-view IoU over ``data``."""
    return float(np.mean([iou(segment_floor(image, None, params).mask, truth) for _, image, truth in data]))


def coordinate_search(data: Data, start: FloorParams, rounds: int) -> tuple[FloorParams, float]:
    """Each knob of ``GRID`` in turn set to its best value on ``data``, ``rounds`` sweeps."""
    best, best_score = start, score(data, start)
    for _ in range(rounds):
        changed = False
        for knob, values in GRID.items():
            for value in values:
                if value == getattr(best, knob):
                    continue
                candidate = dataclasses.replace(best, **{knob: value})
                candidate_score = score(data, candidate)
                if candidate_score > best_score + 1e-4:
                    best, best_score, changed = candidate, candidate_score, True
        if not changed:
            break
    return best, best_score


def first_view_ms(data: Data, params: FloorParams, size: tuple[int, int]) -> float:
    """Mean time of a first view (``model=None``) at ``size``, one core."""
    frames = [cv2.resize(image, size, interpolation=cv2.INTER_AREA) for _, image, _ in data[::3]]
    start = time.perf_counter()
    for frame in frames:
        segment_floor(frame, None, params, FloorMethod.CLASSICAL)
    return 1000.0 * (time.perf_counter() - start) / len(frames)


def knobs(params: FloorParams) -> str:
    return ", ".join(f"{k.removeprefix('first_view_')}={getattr(params, k)}" for k in GRID)


def report(name: str, params: FloorParams, dev: Data, runs: dict[str, list[tuple[Image, Mask]]]) -> None:
    fold_a = [d for d in dev if clip_of(d[0]) in FOLD_A]
    fold_b = [d for d in dev if clip_of(d[0]) not in FOLD_A]
    per_clip = {
        clip: score([d for d in dev if clip_of(d[0]) == clip], params) for clip in sorted({clip_of(d[0]) for d in dev})
    }
    sim = eval_runs(runs, FloorMethod.CLASSICAL, params)
    t640, t320 = first_view_ms(dev, params, (640, 480)), first_view_ms(dev, params, (320, 240))
    print(f"\n{name}: {knobs(params)}")
    print(f"  fold A {score(fold_a, params):.3f}  fold B {score(fold_b, params):.3f}  all {score(dev, params):.3f}")
    print("  per clip: " + ", ".join(f"{c} {v:.3f}" for c, v in per_clip.items()))
    print(f"  sample runs {sim['all runs']:.3f}  first view ms @640x480 {t640:.1f}  @320x240 {t320:.1f}", flush=True)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=2, help="coordinate-search sweeps")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    dev, runs = load_floor_dev(), load_runs()
    if not dev:
        raise SystemExit("floor-dev is absent: nothing to search on")
    fold_a = [d for d in dev if clip_of(d[0]) in FOLD_A]
    fold_b = [d for d in dev if clip_of(d[0]) not in FOLD_A]
    start = FloorParams()
    report("current defaults", start, dev, runs)
    for tune_name, tune, held_name, held in (("A", fold_a, "B", fold_b), ("B", fold_b, "A", fold_a)):
        tuned, tuned_score = coordinate_search(tune, start, args.rounds)
        print(f"\ntuned on fold {tune_name}: {tuned_score:.3f}; held-out fold {held_name}: {score(held, tuned):.3f}")
        report(f"tuned on fold {tune_name}", tuned, dev, runs)
    final, final_score = coordinate_search(dev, start, args.rounds)
    print(f"\ntuned on all 109: {final_score:.3f}")
    report("tuned on all 109 (final choice)", final, dev, runs)


if __name__ == "__main__":
    main()
