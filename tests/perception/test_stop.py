"""The stop pipeline: live and recorded frames give one observation; a drive check's views teach a new floor."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control.anchor import AnchoredRobot
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.stop import RecordedLook, observe
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot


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
    before, _ = observe(robot.capture, robot.odometry(), robot.calibration, oak, params, sim.model)
    before = dataclasses.replace(before, floor_views=())  # the stop's own views faced elsewhere (none pair up)
    check = robot.capture(0.0, sim.model.floor_tilt_rad)  # the check's look along the drive
    robot.move(0.5)
    after, model = observe(robot.capture, robot.odometry(), robot.calibration, oak, params, sim.model, before,
                           (check,))  # fmt: skip
    assert after.new_floor == from_checks  # the vinyl beyond the oak, learned from the check's view or not at all
    if from_checks:
        truth = after.floor_views[1].truth
        assert truth is not None and truth.floor_mask is not None
        mask = segment_floor(after.floor_views[1].image, model).mask
        assert (mask & truth.floor_mask).sum() > 0.8 * truth.floor_mask.sum()  # the view ahead: floor, vinyl too


def test_a_recording_of_a_stop_gives_the_live_observation() -> None:
    """The frames a live stop took, served back by pan and tilt, give the same masks, plot and frontiers."""
    sim = SimRobot(load_world("lab"), seed=1)
    taken: list = []

    def look(pan: float, tilt: float):
        taken.append(sim.capture(pan, tilt))
        return taken[-1]

    params = Params()
    live, live_model = observe(look, sim.odometry(), sim.calibration, None, params, sim.model)
    shuffled = list(reversed(taken))  # served by pan and tilt, not by position
    recorded = RecordedLook(shuffled)
    again, again_model = observe(recorded, live.odom, sim.calibration, None, params, sim.model)
    assert recorded.left == ()
    assert [f.frame_id for f in again.floor_views] == [f.frame_id for f in live.floor_views]
    assert [f.frame_id for f in again.panorama] == [f.frame_id for f in live.panorama]
    assert all((a == b).all() for a, b in zip(again.masks, live.masks, strict=True))
    assert np.array_equal(again.polar.ranges_m, live.polar.ranges_m, equal_nan=True)
    assert again.frontiers == live.frontiers
    assert again_model is not None and live_model is not None and again_model.frames == live_model.frames


def test_a_recorded_look_serves_each_frame_once_and_none_for_what_was_not_taken() -> None:
    sim = SimRobot(load_world("lab"), seed=0)
    a, b = sim.capture(0.0, 0.5), sim.capture(0.3, 0.5)
    look = RecordedLook([a, b])
    assert look(0.3, 0.5) is b
    assert look(0.3, 0.5) is None  # served once
    assert look(1.0, 0.5) is None  # never taken
    assert look.left == (a,)
