"""What each ``ParallaxParams`` field changes: one field moved at a time, on the simulator's renders
(corridor-t's vinyl beyond its oak, its east wall, the lab's pillar) or on hand-made evidence.

Every field must appear in :data:`SHOWN` (a test here) or :data:`SHOWN_ELSEWHERE`; a field no test
moves fails :func:`test_every_parallax_field_is_shown`.
"""

from __future__ import annotations

import dataclasses
import math
from functools import cache
from pathlib import Path

import numpy as np
import pytest
from synthetic import carried_floor_model

from imgnav.adapters.world_files import load_world
from imgnav.control.anchor import AnchoredRobot
from imgnav.params import ParallaxParams, Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.parallax import (
    GroundEvidence,
    ground_evidence,
    new_floor_region,
    obstacle_point,
    pixel_ranges,
    usable_pair,
)
from imgnav.perception.stop import observe
from imgnav.session import CameraCalibration, HeadAngles, Pose2D
from imgnav.sim.sim_robot import SimRobot

TILT = math.radians(30.0)
DEFAULT = ParallaxParams()
SHOWN_ELSEWHERE = {
    "learn_from_checks": "tests/perception/test_stop.py",
    "min_epipolar_share": "tests/perception/test_parallax.py",
}


@cache
def _model(world: str, x: float, y: float, yaw: float) -> FloorModel:
    """A floor model as an explorer carries it (:func:`synthetic.carried_floor_model`), once per place."""
    return carried_floor_model(world, Pose2D(x, y, yaw))


@cache
def _views(name: str) -> tuple:
    """Two floor views straight ahead, ``dist`` apart, ending at a named place; the odometry's turn off by
    ``yaw_error_deg``: (now, before, calibration, head, motion, camera height, the later view's colour floor)."""
    oak, tiles = ("corridor-t", 7.5, 5.0, math.pi / 2), ("lab", 5.0, 2.0, 0.0)
    world, model, (x, y), yaw_deg, dist, yaw_error_deg = {
        "vinyl": ("corridor-t", oak, (7.5, 9.0), 90.0, 0.5, 0.0),  # vinyl beyond the oak: a new floor
        "turned": ("corridor-t", oak, (7.5, 9.0), 90.0, 0.5, 2.5),  # ...the odometry's turn 2.5 deg off
        "wall": ("corridor-t", oak, (7.6, 5.0), 0.0, 0.5, 0.0),  # the east wall ahead
        "pillar": ("lab", tiles, (3.2995, 2.5605), 6.0, 0.1, 0.0),  # a drive check's creep at the pillar
    }[name]
    yaw = math.radians(yaw_deg)
    robot = SimRobot(load_world(world), start=Pose2D(x - dist * math.cos(yaw), y - dist * math.sin(yaw), yaw), seed=0)
    head = HeadAngles(0.0, TILT)
    before, odom_before = robot.capture(0.0, TILT), robot.odometry()
    robot.move(dist)
    now, odom_now = robot.capture(0.0, TILT), robot.odometry()
    motion = odom_now.relative_to(odom_before)
    motion = dataclasses.replace(motion, yaw_rad=motion.yaw_rad + math.radians(yaw_error_deg))
    mask = segment_floor(now.image, _model(*model)).mask
    return now.image, before.image, robot.calibration, head, motion, robot.model.camera_height_m, mask


def _evidence(name: str, params: ParallaxParams) -> GroundEvidence:
    now, before, calib, head, motion, height, mask = _views(name)
    return ground_evidence(now, before, calib, head, head, motion, height, mask, params)


def _region(params: ParallaxParams) -> int:
    """Pixels of the new floor found beyond the oak (0: none)."""
    region = new_floor_region(_views("vinyl")[6], _evidence("vinyl", DEFAULT), params)
    return 0 if region is None else int(region.sum())


def _pillar(params: ParallaxParams, evidence: GroundEvidence | None = None) -> tuple[float, float] | None:
    """The obstacle point the check finds in a 0.3 m half-width band 0.8 m long at the pillar."""
    _, _, calib, head, _, height, _ = _views("pillar")
    return obstacle_point(evidence or _evidence("pillar", DEFAULT), calib, head, height, 0.0, 0.3, 0.8, params)


def _on(p: ParallaxParams) -> int:
    return int(_evidence("vinyl", p).on.sum())


def _off(p: ParallaxParams) -> int:
    return int(_evidence("wall", p).off.sum())


# field -> (the value it is moved to, what is measured, how the measure must move: "<", ">" or "!=")
SHOWN: dict[str, tuple[object, object, str]] = {
    "blur_sigma_px": (2.0, _on, "!="),
    "window_px": (15, lambda p: int(_evidence("vinyl", p).busy.sum()), ">"),  # (a wider window holds more texture)
    "shift_px": (0, _on, "<"),  # no slack: the odometry's error costs ground matches
    "min_std": (6.0, lambda p: int(_evidence("vinyl", p).busy.sum()), "<"),
    "strong_std": (30.0, _off, "<"),
    "on_ncc": (0.85, _on, "<"),
    "on_margin": (0.35, _on, "<"),
    "off_ncc": (0.6, _off, ">"),
    "off_sweep_m": ((), _off, "<"),  # no near planes: fewer rivals beat the ground
    "region_gap_m": (0.4, _region, "<"),
    "region_max_range_m": (1.2, _region, "<"),
    "cell_min_pixels": (200, _region, "<"),
    "min_cells": (1000, _region, "<"),
    "max_off_cells_ratio": (0.0, _region, "<"),
    "max_off_ratio": (0.0, _region, "<"),
    "cell_px": (32, _pillar, "!="),
    "obstacle_cell_min_pixels": (1000, _pillar, "!="),  # (None: no obstacle)
    "obstacle_min_cells": (1000, _pillar, "!="),
    "obstacle_min_textured_px": (10**6, _pillar, "!="),  # ((0, 0): too bare to judge, blocked)
    "obstacle_height_m": (0.0, _pillar, "!="),  # (on the floor: its point lies beyond the band)
}


def _moved(a: object, b: object, how: str) -> bool:
    if how == "!=":
        return a != b
    return a < b if how == "<" else a > b  # type: ignore[operator]


@pytest.mark.parametrize("field", sorted(SHOWN))
def test_a_parallax_field_changes_what_it_says(field: str) -> None:
    value, measure, how = SHOWN[field]
    before, after = measure(DEFAULT), measure(dataclasses.replace(DEFAULT, **{field: value}))  # type: ignore[operator]
    assert _moved(after, before, how), (field, before, after)


def test_the_obstacle_point_is_taken_obstacle_height_m_high() -> None:
    point, low = _pillar(DEFAULT), _pillar(dataclasses.replace(DEFAULT, obstacle_height_m=0.05))
    assert point is not None and low is not None and low[0] > point[0]  # a lower point: farther along its ray
    assert _pillar(dataclasses.replace(DEFAULT, obstacle_cell_min_pixels=1000)) is None
    assert _pillar(dataclasses.replace(DEFAULT, obstacle_min_textured_px=10**6)) == (0.0, 0.0)


def test_the_heading_search_spans_heading_search_rad_in_heading_step_rad_steps() -> None:
    fixed = _evidence("turned", DEFAULT).heading_correction_rad
    assert fixed == pytest.approx(math.radians(-2.5), abs=math.radians(0.6))  # the 2.5 deg error, found
    narrow = _evidence("turned", dataclasses.replace(DEFAULT, heading_search_rad=math.radians(1.0)))
    assert abs(narrow.heading_correction_rad) <= math.radians(1.0) + 1e-9
    coarse = _evidence("turned", dataclasses.replace(DEFAULT, heading_step_rad=math.radians(1.5)))
    steps = coarse.heading_correction_rad / math.radians(1.5)
    assert steps == pytest.approx(round(steps), abs=1e-6) and coarse.heading_correction_rad != fixed


def test_a_pair_is_used_from_min_baseline_m_to_max_baseline_m_facing_within_max_view_turn_rad() -> None:
    head, start = HeadAngles(0.0, TILT), Pose2D(0.0, 0.0, 0.0)
    at = lambda d, turn_deg=0.0: Pose2D(d, 0.0, math.radians(turn_deg))  # noqa: E731
    assert usable_pair(start, head, at(0.3), head, DEFAULT)
    assert not usable_pair(start, head, at(0.3), head, dataclasses.replace(DEFAULT, min_baseline_m=0.35))
    assert usable_pair(start, head, at(0.7), head, DEFAULT)
    assert not usable_pair(start, head, at(0.7), head, dataclasses.replace(DEFAULT, max_baseline_m=0.6))
    assert usable_pair(start, head, at(0.4, 20.0), head, DEFAULT)
    assert not usable_pair(start, head, at(0.4, 20.0), head, dataclasses.replace(DEFAULT, max_view_turn_rad=0.3))


def _hand_made(on_columns: tuple[slice, ...]) -> tuple[GroundEvidence, CameraCalibration, HeadAngles]:
    """Evidence by hand: off-the-ground pixels low in the view straight ahead (near the robot), columns 160-175,
    and ground pixels above them (beyond) in ``on_columns``."""
    calib, head = CameraCalibration.from_fov(320, 240, math.radians(50.0)), HeadAngles(0.0, TILT)
    off, on = np.zeros((240, 320), bool), np.zeros((240, 320), bool)
    off[176:208, 160:176] = True
    for columns in on_columns:
        on[40:170, columns] = True
    busy = np.ones((240, 320), bool)
    return GroundEvidence(on, off, busy, busy, pixel_ranges(calib, head, 0.4), 0.0), calib, head


def test_an_off_pixel_counts_only_where_its_column_shows_little_ground_beyond_it() -> None:
    def point(on_columns: tuple[slice, ...], params: ParallaxParams) -> tuple[float, float] | None:
        evidence, calib, head = _hand_made(on_columns)
        return obstacle_point(evidence, calib, head, 0.4, 0.0, 0.3, 1.5, params)

    assert point((), DEFAULT) is not None  # nothing beyond: it hides what lies behind it, an obstacle
    assert point((slice(160, 176),), DEFAULT) is None  # ground beyond it in its columns: a misfit on the floor
    lenient = dataclasses.replace(DEFAULT, obstacle_beyond_on_ratio=10.0)  # obstacle_beyond_on_ratio
    assert point((slice(160, 176),), lenient) is not None
    beside = (slice(148, 158), slice(178, 188))  # ground beyond, 2 to 12 pixels either side of the off columns
    assert point(beside, dataclasses.replace(DEFAULT, obstacle_column_px=1)) is not None  # obstacle_column_px
    assert point(beside, dataclasses.replace(DEFAULT, obstacle_column_px=25)) is None


@pytest.mark.parametrize("learn", [True, False])
def test_learn_new_floor_is_what_teaches_the_colour_model_a_floor_the_parallax_finds(learn: bool) -> None:
    params = dataclasses.replace(Params(), parallax=dataclasses.replace(DEFAULT, learn_new_floor=learn))
    oak = _model("corridor-t", 7.5, 5.0, math.pi / 2)
    sim = SimRobot(load_world("corridor-t"), start=Pose2D(7.5, 8.5, math.pi / 2), seed=0)
    robot = AnchoredRobot(sim)
    before, _ = observe(robot.capture, robot.odometry(), robot.calibration, oak, params, sim.model)
    before = dataclasses.replace(before, floor_views=())  # (as tests/perception/test_stop.py: the check's view pairs)
    check = robot.capture(0.0, sim.model.floor_tilt_rad)
    robot.move(0.5)
    after, _ = observe(robot.capture, robot.odometry(), robot.calibration, oak, params, sim.model, before, (check,))
    assert after.new_floor == learn  # the vinyl beyond the oak, learned or not at all


def test_every_parallax_field_is_shown() -> None:
    here = Path(__file__).read_text()
    for f in dataclasses.fields(ParallaxParams):
        if f.name in SHOWN or f.name in SHOWN_ELSEWHERE:
            continue
        assert f"{f.name}=" in here or f"{f.name}\"" in here, f"no test moves parallax.{f.name}"
    for name, file in SHOWN_ELSEWHERE.items():
        assert name in (Path(__file__).parents[2] / file).read_text()
