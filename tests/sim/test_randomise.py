"""Domain randomisation: reproducible, within the stated ranges, and covering the hard cases."""

from __future__ import annotations

import math

import numpy as np

from imgnav.sim.randomise import (
    HEIGHT_RANGE_M,
    HFOV_RANGE_RAD,
    TILT_RANGE_RAD,
    random_view,
    random_world,
    render_sample,
)


def test_a_seed_reproduces_the_room_the_camera_and_the_pixels() -> None:
    def one(seed: int) -> tuple[np.ndarray, np.ndarray]:
        rng = np.random.default_rng(seed)
        world = random_world(rng)
        return render_sample(world, random_view(rng, world, size_px=(64, 48)), rng)

    (a, ma), (b, mb), (c, _) = one(3), one(3), one(4)
    assert np.array_equal(a, b) and np.array_equal(ma, mb)
    assert not np.array_equal(a, c)
    assert a.shape == (48, 64, 3) and ma.shape == (48, 64) and ma.dtype == np.bool_


def test_cameras_span_the_stated_heights_tilts_and_lenses() -> None:
    rng = np.random.default_rng(0)
    views = []
    for _ in range(300):
        world = random_world(rng)
        views.append(random_view(rng, world))
    heights = [v.camera_height_m for v in views]
    tilts = [v.head.tilt_rad for v in views]
    hfovs = [2 * math.atan(v.calibration.width_px / (2 * v.calibration.fx)) for v in views]
    assert HEIGHT_RANGE_M[0] <= min(heights) < 0.3 and 1.4 < max(heights) <= HEIGHT_RANGE_M[1]
    assert TILT_RANGE_RAD[0] <= min(tilts) < math.radians(5) and math.radians(55) < max(tilts) <= TILT_RANGE_RAD[1]
    assert HFOV_RANGE_RAD[0] - 1e-9 <= min(hfovs) and max(hfovs) <= HFOV_RANGE_RAD[1] + 1e-9
    assert 0.3 < np.mean([v.calibration.has_distortion for v in views]) < 0.7


def test_rooms_include_floor_coloured_walls_rugs_and_corridors() -> None:
    rng = np.random.default_rng(1)
    worlds = [random_world(rng) for _ in range(200)]
    floor_coloured = np.mean([max(abs(a - b) for a, b in zip(w.walls[0].material.color, w.floor.color, strict=True))
                              < 0.15 for w in worlds])  # fmt: skip
    assert 0.15 < floor_coloured < 0.5
    assert np.mean([bool(w.floor_regions) for w in worlds]) > 0.4
    widths = [min(w.bounds()[2] - w.bounds()[0], w.bounds()[3] - w.bounds()[1]) for w in worlds]
    assert min(widths) < 3.0 and max(widths) > 8.0  # corridors and halls
