"""[M07] III-C homing: the marker's geometry, the success metric, and bounded homing runs in aibo-arena."""

from __future__ import annotations

import math

import numpy as np
import pytest

from imgnav.adapters.world_files import load_world
from imgnav.api.home import HomeRequest, eval_home
from imgnav.control.home_dock import goal_from_sighting
from imgnav.control.home_marker import MarkerSighting, marker_from_station, sight_marker
from imgnav.control.robot import SimRobot
from imgnav.evaluation.home import front_face_centre, sample_starts, station_gap_m
from imgnav.session import Pose2D
from imgnav.sim.geometry import distance_to_faces
from imgnav.sim.scene import Scene

WORLD = load_world("aibo-arena")


def test_marker_geometry_follows_the_station_drawing() -> None:
    assert WORLD.station is not None
    g = marker_from_station(WORLD.station)
    # face 0.4 x 0.27 m, texture 320 x 213 px, marker int(0.75 * int(0.8 * 213)) = 127 px
    assert g.width_m == pytest.approx(127 / 320 * 0.4)
    assert g.height_m == pytest.approx(127 / 213 * 0.27)
    assert g.centre_height_m == pytest.approx(0.15, abs=1e-3)


def test_marker_sighting_matches_the_truth() -> None:
    st = WORLD.station
    assert st is not None
    pose = Pose2D(3.5, 2.8, math.radians(30.0))
    robot = SimRobot(WORLD, start=pose)
    seen = sight_marker(robot.capture(0.2, math.radians(5.0)).image, robot.calibration, 0.2, math.radians(5.0),
                        marker_from_station(st), st.marker_id)  # fmt: skip
    assert seen is not None
    fx, fy = front_face_centre(st)
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    assert seen.x_m == pytest.approx(c * (fx - pose.x_m) + s * (fy - pose.y_m), abs=0.05)
    assert seen.y_m == pytest.approx(-s * (fx - pose.x_m) + c * (fy - pose.y_m), abs=0.05)


def test_station_gap_hand_computed() -> None:
    st = WORLD.station
    assert st is not None
    fx, fy = front_face_centre(st)
    assert (fx, fy) == pytest.approx((4.45 - 0.2 / math.sqrt(2.0), 3.55 - 0.2 / math.sqrt(2.0)))
    assert station_gap_m(Pose2D(fx - 0.5, fy, 0.0), st, 0.2) == pytest.approx(0.3)


def test_goal_lies_on_the_face_normal() -> None:
    gx, gy = goal_from_sighting(MarkerSighting(1.0, 0.0, math.pi), 0.3)
    assert (gx, gy) == pytest.approx((0.7, 0.0))


def test_starts_are_collision_free_and_seeded() -> None:
    a = sample_starts(WORLD, (1.2, 1.1, 4.8, 3.9), 10, np.random.default_rng(4))
    b = sample_starts(WORLD, (1.2, 1.1, 4.8, 3.9), 10, np.random.default_rng(4))
    assert a == b
    pts = np.array([[p.x_m, p.y_m] for p in a])
    assert (distance_to_faces(Scene.from_world(WORLD).faces, pts) > 0.25).all()


@pytest.mark.slow
def test_homing_two_starts_in_aibo_arena() -> None:
    report = eval_home(HomeRequest("aibo-arena", starts=2, seed=0))
    assert report.station_nodes > 0
    assert len(report.evaluation.trials) == 2
    for trial in report.evaluation.trials:
        assert math.isfinite(trial.gap_m)
        assert trial.success or trial.reason
