"""Exploration scores: the floor a robot can reach, and a run scored from its recorded frames and commands."""

from __future__ import annotations

import dataclasses
import math
from pathlib import Path

import numpy as np
import pytest
from synthetic import box_world

from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import RecordingRobot, command_bumped, read_commands
from imgnav.errors import DriverError, InputError
from imgnav.evaluation.explore import (
    closed_outlines,
    coverage_floor,
    coverage_of_frames,
    free_floor_grid,
    reachable_cells,
    score_recording,
)
from imgnav.robot import Motion
from imgnav.session import CameraCalibration, Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.world import Material, MaterialKind, Obstacle, World

STEEL = Material(MaterialKind.METAL, (0.5, 0.5, 0.5))


def _block(x0: float, y0: float, x1: float, y1: float) -> Obstacle:
    return Obstacle("block", ((x0, y0), (x1, y0), (x1, y1), (x0, y1)), 0.7, STEEL)


def _slot_world(width_m: float) -> World:
    """A 4 m box with a dead-end slot ``width_m`` wide between two blocks, open to the north at y = 2."""
    world = box_world(_block(1.0, 0.0, 1.5, 2.0), _block(1.5 + width_m, 0.0, 2.5, 2.0), size_m=4.0)
    return dataclasses.replace(world, start=(3.0, 3.0, 0.0))


def _in_slot(world: World, width_m: float) -> np.ndarray:
    xy = free_floor_grid(world).centres_xy
    return (xy[:, 0] > 1.5) & (xy[:, 0] < 1.5 + width_m) & (xy[:, 1] < 2.0)


def test_reachable_cells_exclude_a_slot_narrower_than_the_robot() -> None:
    world = _slot_world(0.25)  # the 0.4 m robot cannot enter it
    reach = reachable_cells(world, robot_radius_m=0.20)
    assert reach.shape == (len(free_floor_grid(world).centres_xy),) and reach.dtype == bool
    xy = free_floor_grid(world).centres_xy
    slot = _in_slot(world, 0.25)
    deep = slot & (xy[:, 1] < 1.7)  # the body reaches 0.2 m past the mouth at most
    assert slot.sum() == 5 * 40 and deep.any() and not reach[deep].any()
    room = (xy[:, 1] > 2.3) & (xy[:, 1] < 3.7) & (xy[:, 0] > 0.3) & (xy[:, 0] < 3.7)
    assert reach[room].all()
    along_north_wall = (xy[:, 1] > 3.95) & (xy[:, 0] > 0.3) & (xy[:, 0] < 3.7)
    assert reach[along_north_wall].all()  # a centre 0.2 m from the wall: its body covers the wall's edge


def test_reachable_cells_keep_a_slot_wider_than_the_robot() -> None:
    world = _slot_world(0.50)
    reach = reachable_cells(world, robot_radius_m=0.20)
    slot = _in_slot(world, 0.50)
    xy = free_floor_grid(world).centres_xy
    assert reach[slot & (xy[:, 1] > 0.3)].all()


def test_reachable_cells_of_an_empty_box_miss_only_the_corners() -> None:
    """A round body covers all of a square room but the four corners: 4 r^2 (1 - pi/4) of floor."""
    world = dataclasses.replace(box_world(size_m=4.0), start=(2.0, 2.0, 0.0))
    reach = reachable_cells(world, robot_radius_m=0.20, cell_m=0.05)
    missed_m2 = float((~reach).sum()) * 0.05**2
    assert missed_m2 == pytest.approx(4 * 0.2**2 * (1 - math.pi / 4), abs=0.01)
    xy = free_floor_grid(world).centres_xy
    assert not reach[np.argmin(xy[:, 0] + xy[:, 1])]  # the south-west corner cell
    floor = coverage_floor(world, 0.20)
    assert floor.coverage(np.ones(len(xy), dtype=bool)) == (1.0, 1.0)
    assert floor.coverage(np.zeros(len(xy), dtype=bool)) == (0.0, 0.0)


def test_reachable_cells_bad_input() -> None:
    with pytest.raises(InputError, match="robot_radius_m"):
        reachable_cells(box_world(), robot_radius_m=-0.1)
    with pytest.raises(InputError, match="cell_m"):
        reachable_cells(box_world(), cell_m=0.0)
    with pytest.raises(InputError, match="closed wall outline"):
        reachable_cells(box_world(walls=False))


def _frame(i: int, tilt_deg: float, pan_deg: float, xy: tuple[float, float], mask: bool = True) -> Frame:
    calib = CameraCalibration.from_fov(32, 24, math.radians(60.0))
    pose = Pose2D(xy[0], xy[1], 0.0)
    truth = GroundTruth(pose=pose, floor_mask=np.zeros((24, 32), dtype=bool) if mask else None)
    return Frame(f"{i:06d}", i * 100_000_000, np.zeros((24, 32, 3), np.uint8), calib,
                 HeadAngles(math.radians(pan_deg), math.radians(tilt_deg)), pose, truth)  # fmt: skip


def test_score_recording_counts_distance_floor_views_and_stops() -> None:
    """Two stops (floor view, then a 2-view panorama) 1 m and then 1 m apart: 2 m, 2 stops, 2 floor views."""
    frames = [_frame(0, 30, 0, (1.0, 1.0)), _frame(1, 0, 0, (1.0, 1.0)), _frame(2, 0, 45, (1.0, 1.0)),
              _frame(3, 30, 0, (2.0, 1.0)), _frame(4, 0, 0, (2.0, 1.0)), _frame(5, 0, 45, (2.0, 2.0))]  # fmt: skip
    floor = coverage_floor(dataclasses.replace(box_world(size_m=3.0), start=(1.5, 1.5, 0.0)))
    scored = score_recording(iter(frames), floor, 0.4, collisions=2)
    assert (scored.frames, scored.floor_views, scored.stops) == (6, 2, 3)  # the last view moved: a third stop
    assert scored.score.travelled_m == pytest.approx(2.0)
    assert scored.score.coverage == 0.0 and scored.score.collisions == 2 and scored.score.nodes == 3
    assert scored.score.coverage_per_stop == (0.0, 0.0, 0.0) and math.isinf(scored.score.metres_to_target)


def test_score_recording_matches_coverage_of_frames_on_simulated_views() -> None:
    world = dataclasses.replace(box_world(size_m=3.0), start=(1.5, 1.5, 0.0))
    robot = SimRobot(world, start=Pose2D(1.0, 1.5, 0.0), seed=0)
    frames = [robot.capture(math.radians(p), math.radians(30.0)) for p in (-50, 0, 50)]
    frames.append(robot.capture(0.0, 0.0))
    scored = score_recording(frames, coverage_floor(world), robot.model.camera_height_m, 0)
    expected = coverage_of_frames(frames[:3], world, robot.model.camera_height_m)
    assert scored.score.coverage == pytest.approx(expected, abs=1e-12) and expected > 0.05
    assert scored.score.coverage_per_stop == (pytest.approx(expected, abs=1e-12),)
    assert 0.0 < scored.score.coverage <= scored.score.coverage_reachable <= 1.0


def test_score_recording_bad_input() -> None:
    floor = coverage_floor(box_world(size_m=3.0))
    with pytest.raises(InputError, match="true pose and floor mask"):
        score_recording([_frame(0, 30, 0, (1.0, 1.0), mask=False)], floor, 0.4, 0)
    with pytest.raises(InputError, match="no floor views"):
        score_recording([_frame(0, 0, 0, (1.0, 1.0))], floor, 0.4, 0)


class _Failing(SimRobot):
    def move(self, distance_m: float) -> Motion:
        msg = "link lost"
        raise DriverError(msg)


def test_recording_robot_marks_bumped_and_failed_commands(tmp_path: Path) -> None:
    world = box_world(size_m=3.0)
    sim = SimRobot(world, start=Pose2D(1.5, 1.5, 0.0), seed=0)
    with RecordingRobot(sim, tmp_path / "run.mcap", metadata={"world": "box"}) as robot:
        robot.capture(0.0, math.radians(30.0))
        assert not robot.move(0.3).bumped
        robot.turn(math.radians(10.0))
        assert robot.move(3.0).bumped  # into the east wall
        assert robot.travelled_m == pytest.approx(sim.travelled_m)
    commands = read_commands(tmp_path / "run.mcap")
    assert commands == ["move 0.300", "turn 0.1745", "move 3.000 bumped"]
    assert [command_bumped(c) for c in commands] == [False, False, True]
    session = open_session(tmp_path / "run.mcap")
    assert session.metadata["imgnav"]["world"] == "box" and len(session) == 1
    frame = next(iter(session.frames()))
    assert frame.truth is not None and frame.truth.floor_mask is not None and frame.truth.pose is not None
    failing = _Failing(world, start=Pose2D(1.5, 1.5, 0.0))
    with RecordingRobot(failing, tmp_path / "lost.mcap") as robot, pytest.raises(DriverError):
        robot.move(0.1)
    assert read_commands(tmp_path / "lost.mcap") == ["move 0.100 failed"]
    assert not command_bumped("move 0.100 failed") and not command_bumped("")


def test_walls_of_several_materials_chain_into_one_closed_outline() -> None:
    south = ((0.0, 0.0), (4.0, 0.0))  # a panelled wall, drawn apart from the painted rest
    rest = ((0.0, 0.0), (0.0, 3.0), (4.0, 3.0), (4.0, 0.0))  # meets it at both ends, drawn the other way
    partition = ((2.0, 3.0), (2.0, 2.0))  # an open wall inside: bounds nothing
    outlines = closed_outlines([south, rest, partition])
    assert len(outlines) == 1 and outlines[0][0] == outlines[0][-1] and len(outlines[0]) == 5
    assert closed_outlines([south, partition]) == []  # no chain closes: no outline
