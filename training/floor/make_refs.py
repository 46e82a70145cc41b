"""Store the shipped floor model's masks on three simulator views, the references its test compares against.

    .venv/bin/python training/floor/make_refs.py     # after retraining (make floor-model runs it)

Views (each with floor and wall): a lab view, a corridor-t view and an office view of the oak floor against the
oak-panelled wall (a floor-coloured wall), 320x240, no noise. Writes
``tests/perception/data/learned/NAME.png`` (the view) and ``NAME-mask.png`` (255 = floor).
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from imgnav.adapters.world_files import load_world
from imgnav.params import FloorMethod
from imgnav.perception.floor import segment_floor
from imgnav.session import HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene

OUT = Path(__file__).resolve().parents[2] / "tests" / "perception" / "data" / "learned"
VIEWS = {  # name: (world, x, y, yaw deg, tilt deg)
    "lab": ("lab", 9.3, 2.2, 150.0, 15.0),
    "corridor-t": ("corridor-t", 7.5, 1.0, 90.0, 10.0),
    "office-panel": ("office", 4.5, 1.6, -90.0, 25.0),
}


def main() -> None:
    OUT.mkdir(parents=True, exist_ok=True)
    camera = Camera.default()
    for name, (world, x, y, yaw, tilt) in VIEWS.items():
        view = render_view(Scene.from_world(load_world(world)), camera, Pose2D(x, y, math.radians(yaw)),
                           HeadAngles(0.0, math.radians(tilt)), 0.40, SensorEffects(noise_std=0.0),
                           np.random.default_rng(0))  # fmt: skip
        mask = segment_floor(view.image, None, method=FloorMethod.LEARNED).mask
        cv2.imwrite(str(OUT / f"{name}.png"), view.image)
        cv2.imwrite(str(OUT / f"{name}-mask.png"), mask.astype(np.uint8) * 255)
        truth_iou = float((mask & view.floor_mask).sum() / max((mask | view.floor_mask).sum(), 1))
        print(f"{name}: floor {mask.mean():.3f} of pixels, IoU with the truth {truth_iou:.3f}")


if __name__ == "__main__":
    main()
