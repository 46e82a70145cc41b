"""Another day in a world: obstacles moved by name, lamps relit; the original world stays as it was."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imgnav.adapters.world_files import load_world
from imgnav.errors import InputError
from imgnav.sim.world_variants import Move, move_obstacles, relight


def test_move_obstacles_shifts_and_turns_only_the_named_ones() -> None:
    lab = load_world("lab")
    moved = move_obstacles(lab, {"bench": Move(0.5, -0.1), "pillar": Move(turn_rad=math.pi / 2)})
    before = {o.name: o for o in lab.obstacles}
    for o in moved.obstacles:
        old = before[o.name].polygon
        if o.name == "bench":
            np.testing.assert_allclose(o.polygon, [(x + 0.5, y - 0.1) for x, y in old])
        elif o.name == "pillar":  # a square turned a quarter about its centre covers itself
            np.testing.assert_allclose(sorted(np.round(o.polygon, 9).tolist()), sorted(old))
            assert o.polygon != old
        else:
            assert o.polygon == old
    assert lab.obstacles == tuple(before.values())


def test_move_obstacles_refuses_an_unknown_name() -> None:
    with pytest.raises(InputError, match="no obstacle named 'sofa'"):
        move_obstacles(load_world("lab"), {"sofa": Move(1.0)})


def test_relight_scales_each_lamp_and_the_ambient() -> None:
    lab = load_world("lab")
    lit = relight(lab, [0.0, 1.0, 2.0, 0.5], ambient_gain=1.5)
    assert [m.intensity for m in lit.lights] == pytest.approx([0.0, 0.32, 0.64, 0.16])
    assert lit.ambient == pytest.approx(lab.ambient * 1.5)
    with pytest.raises(InputError, match="4 lights, got 2"):
        relight(lab, [1.0, 1.0])
    with pytest.raises(InputError, match="negative"):
        relight(lab, [1.0, 1.0, 1.0, -1.0])
