"""The learned floor: the shipped ONNX model, its stored references, its knobs and its error lines."""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import cv2
import numpy as np
import pytest

from imgnav.errors import InputError
from imgnav.params import FloorMethod, FloorParams
from imgnav.perception.floor import segment_floor
from imgnav.perception.floor_learned import load_floor_net, shipped_model
from imgnav.session import HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene
from imgnav.sim.world_schema import world_from_dict

REFS = Path(__file__).parent / "data" / "learned"
# onnxruntime builds may differ in the last bits of a logit: a pixel whose probability sits at the
# threshold may flip. 0.2% of 320x240 is 154 pixels, a thin sliver of the boundary.
REF_TOLERANCE = 0.002
LEARNED = FloorParams(method=FloorMethod.LEARNED)


def test_the_shipped_model_loads_and_is_small() -> None:
    net = load_floor_net()
    assert net.input_wh == (160, 128)
    assert shipped_model().stat().st_size < 10_000_000  # issue 21: under about 10 MB


@pytest.mark.parametrize("name", ["lab", "corridor-t", "office-panel"])
def test_masks_on_stored_views_match_the_stored_references(name: str) -> None:
    image = cv2.imread(str(REFS / f"{name}.png"), cv2.IMREAD_COLOR)
    reference = cv2.imread(str(REFS / f"{name}-mask.png"), cv2.IMREAD_GRAYSCALE) > 127
    mask = segment_floor(image, None, LEARNED).mask
    assert mask.shape == reference.shape
    assert float((mask != reference).mean()) <= REF_TOLERANCE
    assert 0.05 < float(reference.mean()) < 0.95  # a reference with both floor and not floor


def _box_world() -> Scene:
    walls = [{"points": [[0, 0], [4, 0], [4, 4], [0, 4], [0, 0]], "material": "paint"}]
    return Scene.from_world(world_from_dict({"name": "box",
        "materials": {"paint": {"kind": "paint", "color": [0.7, 0.7, 0.65]},
                      "tiles": {"kind": "tiles", "color": [0.5, 0.4, 0.3], "color2": [0.3, 0.3, 0.3]}},
        "walls": walls, "floor": "tiles", "ceiling": "paint"}, "test"))  # fmt: skip


def _view(x: float, yaw_deg: float, tilt_deg: float = 15.0) -> tuple[np.ndarray, np.ndarray]:
    view = render_view(_box_world(), Camera.default(), Pose2D(x, 2.0, math.radians(yaw_deg)),
                       HeadAngles(0.0, math.radians(tilt_deg)), 0.4, SensorEffects(noise_std=0.0),
                       np.random.default_rng(0))  # fmt: skip
    return view.image, view.floor_mask


def test_open_floor_is_found_and_the_colour_model_is_learned_from_it() -> None:
    image, truth = _view(0.5, 0.0)
    result = segment_floor(image, None, LEARNED)
    iou = float((result.mask & truth).sum() / (result.mask | truth).sum())
    assert iou > 0.9 and not result.blocked
    assert result.model.frames == 1
    assert result.model.floor_hist.argmax() != result.model.background_hist.argmax()  # learned, not uniform


def test_a_wall_right_ahead_is_blocked_and_keeps_the_carried_model() -> None:
    carried = segment_floor(_view(0.5, 0.0)[0], None, LEARNED).model
    wall, truth = _view(3.75, 0.0, tilt_deg=5.0)  # 0.25 m from the wall, looking at it
    assert truth.mean() < 0.2
    result = segment_floor(wall, carried, LEARNED)
    assert result.blocked and result.model == carried


def test_a_higher_threshold_keeps_fewer_floor_pixels() -> None:
    image = cv2.imread(str(REFS / "office-panel.png"), cv2.IMREAD_COLOR)
    counts = [int(segment_floor(image, None, replace(LEARNED, learned_threshold=t)).mask.sum())
              for t in (0.2, 0.5, 0.8)]
    assert counts[0] > counts[1] > counts[2]


def test_a_bad_model_file_is_an_input_error_naming_the_file(tmp_path: Path) -> None:
    bad = tmp_path / "floor.onnx"
    bad.write_bytes(b"\x08\x01garbage")
    with pytest.raises(InputError, match=rf"floor model {bad} is not a valid ONNX model.*make floor-model"):
        segment_floor(np.zeros((64, 64, 3), np.uint8), None, replace(LEARNED, learned_model=str(bad)))
    with pytest.raises(InputError, match=r"cannot be read.*make floor-model"):
        load_floor_net(str(tmp_path / "absent.onnx"))
