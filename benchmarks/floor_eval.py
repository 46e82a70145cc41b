"""Floor segmentation: IoU on floor-dev and the simulator sample runs, ablations, speed.

Usage (from the repository root)::

    .venv/bin/python benchmarks/floor_eval.py            # IoU table + timings, both methods
    .venv/bin/python benchmarks/floor_eval.py --ablation # the default method's ablation table
    .venv/bin/python benchmarks/floor_eval.py --superpixels  # S08 with each cv2.ximgproc algorithm
    .venv/bin/python benchmarks/floor_eval.py --worst 5  # overlays of the worst floor-dev frames to /tmp

floor-dev (../shared/data/floor-dev, evaluation only, skipped when absent): every image on its
own (``model=None``). Sample runs: the tilt-30-deg floor views of each run as a session (the
model carried from frame to frame). Timing: one core (``cv2.setNumThreads(1)``).
"""

from __future__ import annotations

import argparse
import dataclasses
import math
import time
from collections import defaultdict
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.mcap import open_session
from imgnav.params import FloorParams, SuperpixelAlgorithm
from imgnav.perception.floor import FloorMethod, FloorModel, segment_floor

ROOT = Path(__file__).resolve().parents[1]
FLOOR_DEV = ROOT.parent / "shared" / "data" / "floor-dev"
RUNS = sorted((ROOT / "sample_runs").glob("*.mcap"))
FLOOR_TILT_RAD = math.radians(30.0)

Image = NDArray[np.uint8]
Mask = NDArray[np.bool_]


def iou(a: Mask, b: Mask) -> float:
    union = np.logical_or(a, b).sum()
    return 1.0 if union == 0 else float(np.logical_and(a, b).sum() / union)


def clip_of(name: str) -> str:
    if name.startswith("hs_"):
        return "hypersim"
    return name.removeprefix("robot_hand_").rsplit("_f", 1)[0]


def load_floor_dev() -> list[tuple[str, Image, Mask]]:
    if not FLOOR_DEV.is_dir():
        return []
    out = []
    for path in sorted((FLOOR_DEV / "images").glob("*.jpg")):
        image = cv2.imread(str(path))
        mask = cv2.imread(str(FLOOR_DEV / "masks" / f"{path.stem}.png"), cv2.IMREAD_GRAYSCALE) > 127
        out.append((path.stem, image, mask))
    return out


def load_runs() -> dict[str, list[tuple[Image, Mask]]]:
    runs = {}
    for path in RUNS:
        frames = open_session(path).frames()
        views = [(f.image, f.truth.floor_mask) for f in frames if abs(f.head.tilt_rad - FLOOR_TILT_RAD) < 1e-3]
        runs[path.stem] = views
    return runs


def eval_floor_dev(data: list[tuple[str, Image, Mask]], method: FloorMethod, params: FloorParams) -> dict[str, float]:
    per_clip: dict[str, list[float]] = defaultdict(list)
    scores = []
    for name, image, truth in data:
        score = iou(segment_floor(image, None, params, method).mask, truth)
        per_clip[clip_of(name)].append(score)
        scores.append(score)
    table = {clip: float(np.mean(v)) for clip, v in sorted(per_clip.items())}
    table["stock clips (mean of 6)"] = float(np.mean([v for k, v in table.items() if k != "hypersim"]))
    table["all 109"] = float(np.mean(scores))
    return table


def eval_runs(runs: dict[str, list[tuple[Image, Mask]]], method: FloorMethod, params: FloorParams) -> dict[str, float]:
    table = {}
    blocked = 0
    for name, views in runs.items():
        model: FloorModel | None = None
        scores = []
        for image, truth in views:
            result = segment_floor(image, model, params, method)
            model = result.model
            blocked += result.blocked
            scores.append(iou(result.mask, truth))
        table[name] = float(np.mean(scores))
    table["all runs"] = float(np.mean(list(table.values())))
    table["blocked frames"] = float(blocked)
    return table


def time_ms(images: list[Image], method: FloorMethod, params: FloorParams, size: tuple[int, int]) -> float:
    frames = [cv2.resize(im, size, interpolation=cv2.INTER_AREA) for im in images]
    model = segment_floor(frames[0], None, params, method).model
    start = time.perf_counter()
    for frame in frames:
        model = segment_floor(frame, model, params, method).model
    return 1000.0 * (time.perf_counter() - start) / len(frames)


def print_table(title: str, columns: dict[str, dict[str, float]]) -> None:
    rows = list(next(iter(columns.values())))
    print(f"\n{title}\n{'':<26}" + "".join(f"{c:>20}" for c in columns))
    for row in rows:
        print(f"{row:<26}" + "".join(f"{col[row]:>20.3f}" for col in columns.values()))


def timing_images(dev: list[tuple[str, Image, Mask]], runs: dict[str, list[tuple[Image, Mask]]]) -> list[Image]:
    sim = [im for views in runs.values() for im, _ in views[:10]]
    return [im for _, im, _ in dev[::4]] + sim


def main_table(dev: list[tuple[str, Image, Mask]], runs: dict[str, list[tuple[Image, Mask]]]) -> None:
    params = FloorParams()
    if dev:
        print_table(
            "floor-dev mean IoU (model=None per image)", {m.value: eval_floor_dev(dev, m, params) for m in FloorMethod}
        )
    else:
        print(f"\nfloor-dev: {FLOOR_DEV} absent, skipped")
    print_table(
        "sample runs mean floor IoU (floor views as sessions)",
        {m.value: eval_runs(runs, m, params) for m in FloorMethod},
    )
    images = timing_images(dev, runs)
    timing = {
        m.value: {f"ms @ {w}x{h}": time_ms(images, m, params, (w, h)) for w, h in ((640, 480), (320, 240))}
        for m in FloorMethod
    }
    print_table("ms per frame, one core", timing)


def variants_table(
    dev: list[tuple[str, Image, Mask]],
    runs: dict[str, list[tuple[Image, Mask]]],
    variants: dict[str, tuple[FloorMethod, FloorParams]],
) -> None:
    images = timing_images(dev, runs)
    print(f"\n{'variant':<34}{'floor-dev':>10}{'hypersim':>10}{'stock':>10}{'sim runs':>10}{'ms 640':>8}{'ms 320':>8}")
    for name, (method, params) in variants.items():
        d = eval_floor_dev(dev, method, params) if dev else defaultdict(lambda: math.nan)
        r = eval_runs(runs, method, params)
        t640 = time_ms(images, method, params, (640, 480))
        t320 = time_ms(images, method, params, (320, 240))
        iou_cells = "".join(
            f"{v:>10.3f}" for v in (d["all 109"], d["hypersim"], d["stock clips (mean of 6)"], r["all runs"])
        )
        print(f"{name:<34}{iou_cells}{t640:>8.1f}{t320:>8.1f}", flush=True)


def ablation_variants() -> dict[str, tuple[FloorMethod, FloorParams]]:
    base = FloorParams()
    r = dataclasses.replace
    return {
        "s08 (paper)": (FloorMethod.S08, base),
        "default (all)": (FloorMethod.CLASSICAL, base),
        " - background model (uniform)": (FloorMethod.CLASSICAL, r(base, background_weight=1.0)),
        " - position prior": (FloorMethod.CLASSICAL, r(base, prior_strength=0.0)),
        " + refit pass": (FloorMethod.CLASSICAL, r(base, refit=True)),
        " - connectivity to seed": (FloorMethod.CLASSICAL, r(base, keep_connected=False)),
        " - first-view edge cue": (FloorMethod.CLASSICAL, r(base, first_view_edge_penalty=0.0)),
        " edge cue: keep short edge fragments": (FloorMethod.CLASSICAL, r(base, edge_min_width_px=1)),
        " + background above first edge": (FloorMethod.CLASSICAL, r(base, first_view_background_above_edge=True)),
        " - edge-bounded growth": (FloorMethod.CLASSICAL, r(base, first_view_grow_edge_max=0.0)),
        " growth on every frame": (FloorMethod.CLASSICAL, r(base, grow_edge_max=base.first_view_grow_edge_max)),
        " edge cue on every frame": (FloorMethod.CLASSICAL, r(base, edge_penalty=base.first_view_edge_penalty)),
        " Canny 50/150 -> 80/200": (FloorMethod.CLASSICAL, r(base, edge_canny_low=80.0, edge_canny_high=200.0)),
        " first view: no GrabCut": (FloorMethod.CLASSICAL, r(base, first_view_grabcut_iterations=0)),
        " first view: GrabCut 1 it @ 96 px": (
            FloorMethod.CLASSICAL,
            r(base, first_view_grabcut_iterations=1, first_view_grabcut_width_px=96),
        ),
        " first view: position prior 1": (FloorMethod.CLASSICAL, r(base, first_view_prior_strength=1.0)),
        " later frames: + GrabCut 1 it @ 64 px": (
            FloorMethod.CLASSICAL,
            r(base, grabcut_iterations=1, grabcut_width_px=64),
        ),
        " - closing": (FloorMethod.CLASSICAL, r(base, close_px=0)),
        " - hole filling": (FloorMethod.CLASSICAL, r(base, hole_max_fraction=0.0)),
        " - histogram smoothing": (FloorMethod.CLASSICAL, r(base, smooth_histograms=False)),
        " + texture cue": (FloorMethod.CLASSICAL, r(base, use_texture=True)),
        " SLIC -> graph superpixels": (FloorMethod.CLASSICAL, r(base, default_superpixels=SuperpixelAlgorithm.GRAPH)),
        " SLIC -> SEEDS superpixels": (FloorMethod.CLASSICAL, r(base, default_superpixels=SuperpixelAlgorithm.SEEDS)),
        " work width 160 -> 320": (FloorMethod.CLASSICAL, r(base, work_width_px=320)),
    }


def superpixel_variants() -> dict[str, tuple[FloorMethod, FloorParams]]:
    base = FloorParams()
    return {
        f"s08 + {a.value}": (FloorMethod.S08, dataclasses.replace(base, s08_superpixels=a)) for a in SuperpixelAlgorithm
    }


def write_worst(dev: list[tuple[str, Image, Mask]], count: int, method: FloorMethod) -> None:
    scored = []
    for name, image, truth in dev:
        mask = segment_floor(image, None, FloorParams(), method).mask
        scored.append((iou(mask, truth), name, image, truth, mask))
    scored.sort(key=lambda item: item[0])
    for rank, (score, name, image, truth, mask) in enumerate(scored[:count]):
        overlay = image.copy()
        overlay[mask & truth] = (0.5 * overlay[mask & truth] + (0, 127, 0)).astype(np.uint8)  # true positive: green
        overlay[mask & ~truth] = (0.5 * overlay[mask & ~truth] + (0, 0, 127)).astype(np.uint8)  # false floor: red
        overlay[~mask & truth] = (0.5 * overlay[~mask & truth] + (127, 0, 0)).astype(np.uint8)  # missed floor: blue
        path = Path("/tmp") / f"floor_worst_{rank}_{name}.png"
        cv2.imwrite(str(path), np.hstack([image, overlay]))
        print(f"{score:.3f} {name} -> {path}")


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--ablation", action="store_true", help="the default method's ablation table")
    parser.add_argument("--superpixels", action="store_true", help="S08 with each superpixel algorithm")
    parser.add_argument("--worst", type=int, default=0, help="write overlays of the N worst floor-dev frames to /tmp")
    args = parser.parse_args()
    cv2.setNumThreads(1)
    dev, runs = load_floor_dev(), load_runs()
    if args.worst:
        write_worst(dev, args.worst, FloorMethod.CLASSICAL)
    elif args.ablation:
        variants_table(dev, runs, ablation_variants())
    elif args.superpixels:
        variants_table(dev, runs, superpixel_variants())
    else:
        main_table(dev, runs)


if __name__ == "__main__":
    main()
