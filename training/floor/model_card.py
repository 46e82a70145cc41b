"""Write the learned floor's model card (docs/floor-model.md) from the training record and fresh scores.

Runs in the project's own venv (no torch): the scores come from the same functions as
``imgnav eval segment``. The validation renders are the training command's own; floor-dev
(../shared/data/floor-dev) is scored for reporting only, and skipped when absent.

    .venv/bin/python training/floor/model_card.py --model imgnav/perception/models/floor.onnx -o docs/floor-model.md
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import time
from pathlib import Path

import numpy as np

from imgnav.api.evaluate import SegmentEval, eval_segment_images, eval_segment_sessions
from imgnav.api.perception import SegmentOptions
from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.params import FloorMethod, FloorParams, Params
from imgnav.perception.floor import segment_floor

ROOT = Path(__file__).resolve().parents[2]
FLOOR_DEV = ROOT.parent / "shared" / "data" / "floor-dev"
SAMPLE_RUNS = sorted((ROOT / "sample_runs").glob("*.mcap"))
# the new world, for checking only: `imgnav sim record office --route sample_runs/routes/office.csv
# --steps 200 --seed 5`
OFFICE = RecordRequest("office", stops=200, seed=5, route=ROOT / "sample_runs" / "routes" / "office.csv")


def _options(method: FloorMethod, model: Path, adapt: bool = False) -> SegmentOptions:
    params = dataclasses.replace(Params(), floor=FloorParams(learned_model=str(model)))
    return SegmentOptions(method, params, floor_views_only=True, adapt=adapt)


def _office_session() -> Path:
    path = ROOT / "out" / "office.mcap"
    if not path.exists():
        path.parent.mkdir(parents=True, exist_ok=True)
        record_to_file(OFFICE, path)
    return path


def val_iou(model: Path, data: Path) -> float | None:
    """Mean IoU of the learned method on the validation renders (None when they are absent)."""
    path = data / "val.npz"
    if not path.exists():
        return None
    val = np.load(path)
    params = FloorParams(learned_model=str(model))
    ious = []
    for image, mask in zip(val["images"], val["masks"].astype(bool), strict=True):
        pred = segment_floor(np.ascontiguousarray(image), None, params, FloorMethod.LEARNED).mask
        union = (pred | mask).sum()
        ious.append(float((pred & mask).sum() / union) if union else 1.0)
    return float(np.mean(ious))


def _table(results: dict[str, SegmentEval], subtotal: tuple[str, list[str]] | None = None) -> list[str]:
    """Per-clip mean IoU of each method, a frame-weighted ``subtotal`` (name, its clips) and the total."""
    methods = list(results)
    first = next(iter(results.values())).summary
    clips = list(first.per_clip_iou)
    lines = ["| clip | frames | " + " | ".join(methods) + " |", "|---|---|" + "---|" * len(methods)]
    for clip in clips:
        cells = " | ".join(f"{results[m].summary.per_clip_iou[clip]:.3f}" for m in methods)
        lines.append(f"| {clip} | {first.per_clip_frames[clip]} | {cells} |")
    if subtotal is not None:
        name, group = subtotal
        frames = sum(first.per_clip_frames[c] for c in group)
        means = [sum(results[m].summary.per_clip_iou[c] * first.per_clip_frames[c] for c in group) / frames
                 for m in methods]  # fmt: skip
        lines.append(f"| {name} | {frames} | " + " | ".join(f"**{v:.3f}**" for v in means) + " |")
    cells = " | ".join(f"**{results[m].summary.mean_iou:.3f}**" for m in methods)
    lines.append(f"| all | {first.frames} | {cells} |")
    return lines


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--model", type=Path, required=True)
    parser.add_argument("--data", type=Path, default=ROOT / "out" / "floor-data")
    parser.add_argument("-o", "--out", type=Path, required=True)
    args = parser.parse_args()
    record = json.loads(args.model.with_suffix(".json").read_text(encoding="utf-8"))
    started = time.perf_counter()
    methods = (FloorMethod.LEARNED, FloorMethod.CLASSICAL, FloorMethod.S08)
    sessions = [*SAMPLE_RUNS, _office_session()]
    runs = {m.value: eval_segment_sessions(sessions, _options(m, args.model)) for m in methods}
    runs["learned, adapted"] = eval_segment_sessions(sessions, _options(FloorMethod.LEARNED, args.model, adapt=True))
    dev = ({m.value: eval_segment_images(FLOOR_DEV / "images", FLOOR_DEV / "masks", _options(m, args.model))
            for m in methods} if FLOOR_DEV.is_dir() else None)  # fmt: skip
    val = val_iou(args.model, args.data)
    template = (Path(__file__).parent / "model_card_template.md").read_text(encoding="utf-8")
    curve = "\n".join(f"| {c['epoch']} | {c['loss']:.3f} | {c['val_mean_iou']:.3f} | {c['minutes']:.1f} |"
                      for c in record["curve"])  # fmt: skip
    text = template.format(
        size_mb=args.model.stat().st_size / 1e6, params=record["parameters"], tensors=record["pretrained_tensors"],
        input_h=record["input_hw"][0], input_w=record["input_hw"][1], train=record["train_samples"],
        val=record["val_samples"], epochs=record["epochs"], batch=record["batch"], lr=record["lr"],
        seed=record["seed"], threads=record["threads"], minutes=record["train_minutes"], curve=curve,
        best=record["best_val_mean_iou"], val_iou="absent" if val is None else f"{val:.3f}",
        runs="\n".join(_table(runs, ("sample runs", [r.stem for r in SAMPLE_RUNS]))),
        dev="\n".join(_table(dev)) if dev else "floor-dev was absent when this card was written.",
        card_seconds=time.perf_counter() - started,
    )
    args.out.write_text(text, encoding="utf-8")
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
