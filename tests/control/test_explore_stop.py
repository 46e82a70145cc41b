"""A stop's floor learning: the drive check's views facing the drive are parallax partners too."""

from __future__ import annotations

import dataclasses
import math

import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control.anchor import AnchoredRobot
from imgnav.control.explore_stop import observe
from imgnav.control.robot import SimRobot
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.session import Pose2D


@pytest.fixture(scope="module")
def oak() -> FloorModel:
    """corridor-t's stem floor (oak) as an explorer carries it to the cross corridor's vinyl."""
    robot = SimRobot(load_world("corridor-t"), start=Pose2D(7.5, 5.0, math.pi / 2), seed=0)
    model = None
    for _ in range(4):
        model = segment_floor(robot.capture(0.0, math.radians(30.0)).image, model).model
        robot.move(0.25)
    assert model is not None
    return model


@pytest.mark.parametrize("from_checks", [True, False])
def test_a_check_s_view_along_the_drive_teaches_the_next_stop_a_new_floor(oak: FloorModel, from_checks: bool
                                                                          ) -> None:  # fmt: skip
    parallax = dataclasses.replace(Params().parallax, learn_from_checks=from_checks)
    params = dataclasses.replace(Params(), parallax=parallax)
    sim = SimRobot(load_world("corridor-t"), start=Pose2D(7.5, 8.5, math.pi / 2), seed=0)
    robot = AnchoredRobot(sim)
    before, _ = observe(robot, oak, params, sim.camera_height_m)
    before = dataclasses.replace(before, floor_views=())  # the stop's own views faced elsewhere (none pair up)
    check = robot.capture(0.0, params.capture.floor_tilt_rad)  # the check's look along the drive
    robot.move(0.5)
    after, model = observe(robot, oak, params, sim.camera_height_m, before, (check,))
    assert after.new_floor == from_checks  # the vinyl beyond the oak, learned from the check's view or not at all
    if from_checks:
        truth = after.floor_views[1].truth
        assert truth is not None and truth.floor_mask is not None
        mask = segment_floor(after.floor_views[1].image, model).mask
        assert (mask & truth.floor_mask).sum() > 0.8 * truth.floor_mask.sum()  # the view ahead: floor, vinyl too
