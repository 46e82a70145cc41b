"""The coverage picture: seen and missed floor, the path, and a cross where the simulated robot bumped."""

from __future__ import annotations

import numpy as np
from synthetic import box_world

from imgnav.evaluation.explore import ExploreScore, coverage_floor
from imgnav.evaluation.explore_picture import draw_coverage
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.topdown import BUMP_BGR


def _score(floor_cells: int, bumps: tuple[Pose2D, ...]) -> ExploreScore:
    return ExploreScore(0.0, 0.0, (), 0.0, 0, len(bumps), float("inf"), 0.95, np.zeros(floor_cells, dtype=bool),
                        bumps=bumps)  # fmt: skip


def _bump_pixels(picture: np.ndarray) -> int:
    return int(np.all(picture == np.array(BUMP_BGR, dtype=np.uint8), axis=2).sum())


def test_each_bump_a_simulated_robot_felt_is_marked_on_the_coverage_picture() -> None:
    world = box_world()
    floor = coverage_floor(world)
    robot = SimRobot(world, seed=0)
    while not robot.move(0.25).bumped:  # drive into the box's wall
        pass
    assert robot.collisions == 1 and len(robot.bumps) == 1
    plain = draw_coverage(world, floor, _score(len(floor.grid.centres_xy), ()))
    marked = draw_coverage(world, floor, _score(len(floor.grid.centres_xy), tuple(robot.bumps)))
    assert _bump_pixels(marked) > _bump_pixels(plain) + 20  # the cross (the legend's swatch is in both)
