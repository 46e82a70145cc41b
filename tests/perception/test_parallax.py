"""Floor or not from motion: ray geometry by hand, and the new-floor test on the simulator's renders."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from imgnav.adapters.world_files import load_world
from imgnav.params import FloorParams, ParallaxParams
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.floor_model import learn_floor_region
from imgnav.perception.parallax import (
    ground_evidence,
    new_floor_region,
    obstacle_point,
    pixel_ranges,
    project_points,
    usable_pair,
    view_rays,
)
from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D
from imgnav.session.calibration import normalised_from_pixels, pixels_from_normalised
from imgnav.sim.sim_robot import SimRobot

H_M = 0.4
TILT = math.radians(30.0)
CALIB = CameraCalibration.from_fov(320, 240, math.radians(50.0))


def test_principal_ray_meets_the_floor_at_h_cot_beta() -> None:
    ranges = pixel_ranges(CALIB, HeadAngles(0.0, TILT), H_M)
    # the principal point (159.5, 119.5) lies between pixels: its four neighbours straddle h cot(beta)
    around = ranges[119:121, 159:161]
    assert around.min() < H_M / math.tan(TILT) < around.max()
    assert np.isinf(pixel_ranges(CALIB, HeadAngles(0.0, 0.0), H_M)[0]).all()  # level camera: top row above the horizon


def test_a_floor_point_projects_where_the_hand_computed_pixel_is() -> None:
    # 1.2 m ahead on the floor, camera panned 20 deg left: the point lies 20 deg right of the view axis
    alpha, d = math.radians(20.0), 1.2
    pixels, ahead = project_points(np.array([[d, 0.0, 0.0]]), CALIB, HeadAngles(alpha, TILT), H_M)
    assert ahead.all()
    # camera frame: forward along the view axis X = d cos(alpha), right Y = d sin(alpha), down h
    forward, right = d * math.cos(alpha), d * math.sin(alpha)
    depth = forward * math.cos(TILT) + H_M * math.sin(TILT)
    row = CALIB.cy + CALIB.fy * (H_M * math.cos(TILT) - forward * math.sin(TILT)) / depth
    expect = (CALIB.cx + CALIB.fx * right / depth, row)
    assert pixels[0] == pytest.approx(expect, abs=1e-9)


@pytest.mark.parametrize("distorted", [False, True])
def test_floor_points_of_every_pixel_project_back_onto_it(distorted: bool) -> None:
    calib = CALIB
    if distorted:
        lens = np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
        calib = CameraCalibration(320, 240, CALIB.K, lens, DistortionModel.PLUMB_BOB)
    head = HeadAngles(math.radians(-35.0), TILT)
    rays = view_rays(calib, head)
    down = -rays[:, 2]
    use = down > 0.05
    points = rays[use] * (H_M / down[use])[:, None]
    points[:, 2] = 0.0
    pixels, ahead = project_points(points, calib, head, H_M)
    ys, xs = np.mgrid[0:240, 0:320]
    grid = np.stack([xs.ravel(), ys.ravel()], axis=1)[use]
    assert ahead.all()
    assert np.abs(pixels - grid).max() < 1e-3
    assert np.abs(pixels_from_normalised(normalised_from_pixels(grid, calib), calib) - grid).max() < 1e-3


def test_relative_pose_and_usable_pairs() -> None:
    before, now = Pose2D(1.0, 2.0, math.pi / 2), Pose2D(1.0, 2.5, math.pi / 2 + 0.1)
    rel = now.relative_to(before)
    assert (rel.x_m, rel.y_m, rel.yaw_rad) == pytest.approx((0.5, 0.0, 0.1))
    head = HeadAngles(0.0, TILT)
    p = ParallaxParams()
    assert usable_pair(before, head, now, head, p)
    assert not usable_pair(before, head, Pose2D(1.0, 2.1, math.pi / 2), head, p)  # too little baseline
    assert not usable_pair(before, head, now, HeadAngles(math.radians(50.0), TILT), p)  # facing elsewhere
    assert usable_pair(before, HeadAngles(math.radians(45.0), TILT), Pose2D(1.0, 2.5, math.pi / 2 + 0.75), head, p)


def _oak_model(world_name: str, start: Pose2D, views: int = 4) -> FloorModel:
    """A floor model that has learned the floor around ``start`` (the carried model of an explorer)."""
    robot = SimRobot(load_world(world_name), start=start, seed=0)
    model = None
    for _ in range(views):
        model = segment_floor(robot.capture(0.0, TILT).image, model).model
        robot.move(0.25)
    assert model is not None
    return model


def _pair(world_name: str, end_xy: tuple[float, float], yaw_deg: float, model: FloorModel, pan_deg: float = 0.0,
          yaw_error_deg: float = 0.0):  # fmt: skip
    """Two floor views 0.5 m apart ending at ``end_xy``; the later one's mask, evidence, region and truth."""
    world, yaw, pan = load_world(world_name), math.radians(yaw_deg), math.radians(pan_deg)
    start = Pose2D(end_xy[0] - 0.5 * math.cos(yaw), end_xy[1] - 0.5 * math.sin(yaw), yaw)
    robot = SimRobot(world, start=start, seed=0)
    head = HeadAngles(pan, TILT)
    before, odom_before = robot.capture(pan, TILT), robot.odometry()
    robot.move(0.5)
    now, odom_now = robot.capture(pan, TILT), robot.odometry()
    mask = segment_floor(now.image, model).mask
    motion = odom_now.relative_to(odom_before)
    motion = dataclasses.replace(motion, yaw_rad=motion.yaw_rad + math.radians(yaw_error_deg))
    p = ParallaxParams()
    height = robot.model.camera_height_m
    evidence = ground_evidence(now.image, before.image, robot.calibration, head, head, motion, height, mask, p)
    region = new_floor_region(mask, evidence, p)
    assert now.truth is not None and now.truth.floor_mask is not None
    return now, mask, evidence, region, now.truth.floor_mask


@pytest.fixture(scope="module")
def oak() -> FloorModel:
    return _oak_model("corridor-t", Pose2D(7.5, 5.0, math.pi / 2))


def test_vinyl_beyond_the_oak_is_found_to_be_floor(oak: FloorModel) -> None:
    now, mask, evidence, region, truth = _pair("corridor-t", (7.5, 9.0), 90.0, oak)
    assert (mask & ~truth).sum() < 0.02 * mask.size  # the carried model sees the oak only...
    beyond = truth & ~mask
    assert beyond.sum() > 0.2 * truth.sum()  # ...and misses the vinyl
    assert region is not None and (region & truth).sum() >= 0.95 * region.sum()
    assert (evidence.on & truth).sum() >= 0.95 * evidence.on.sum()  # on-the-ground pixels are floor
    learned = learn_floor_region(oak, now.image, region, FloorParams())
    after = segment_floor(now.image, learned).mask
    iou = lambda m: (m & truth).sum() / (m | truth).sum()  # noqa: E731
    assert iou(after) > iou(mask) + 0.2


WALLS = [((7.6, 5.0), 0.0, 0.0), ((7.5, 5.0), 90.0, 50.0), ((7.5, 5.0), 90.0, -50.0)]  # east wall ahead, either side


@pytest.mark.parametrize(("end", "yaw", "pan"), WALLS)
def test_walls_beyond_the_boundary_are_not_floor(oak: FloorModel, end: tuple[float, float], yaw: float,
                                                 pan: float) -> None:  # fmt: skip
    _, _, evidence, region, truth = _pair("corridor-t", end, yaw, oak, pan_deg=pan)
    assert region is None
    assert (evidence.off & ~truth).sum() >= 0.8 * evidence.off.sum()  # off-the-ground pixels are not floor


def test_the_odometry_heading_error_is_found_and_taken_out(oak: FloorModel) -> None:
    _, _, evidence, region, truth = _pair("corridor-t", (7.5, 9.0), 90.0, oak, yaw_error_deg=2.5)
    assert evidence.heading_correction_rad == pytest.approx(math.radians(-2.5), abs=math.radians(0.6))
    assert region is not None and (region & truth).sum() >= 0.95 * region.sum()


def test_a_rug_is_floor_and_the_furniture_is_not() -> None:
    model = _oak_model("lab", Pose2D(5.0, 2.0, 0.0))
    *_, rug, rug_truth = _pair("lab", (7.6, 4.0), 0.0, model)
    assert rug is not None and (rug & rug_truth).sum() >= 0.9 * rug.sum()
    for end, yaw in (((1.6, 3.85), 90.0), ((3.6, 4.3), 90.0), ((6.55, 0.9), -96.0)):  # chair, desk, south wall
        *_, region, _ = _pair("lab", end, yaw, model)
        assert region is None, (end, yaw)


def test_lines_along_the_motion_say_nothing(oak: FloorModel) -> None:
    # driving up corridor-t's stem looking 50 deg left at its wall: the wall's horizontal tile joints
    # run along the motion, so they match the ground plane as well as the wall; they must not count
    _, _, evidence, region, truth = _pair("corridor-t", (7.17, 2.39), 93.0, oak, pan_deg=50.0)
    assert region is None
    assert (evidence.on & ~truth).sum() <= 0.15 * max(int(evidence.on.sum()), 1)
    p = dataclasses.replace(ParallaxParams(), min_epipolar_share=0.0)  # the measure off: the joints count as ground
    world, yaw, pan = load_world("corridor-t"), math.radians(93.0), math.radians(50.0)
    robot = SimRobot(world, start=Pose2D(7.17 - 0.5 * math.cos(yaw), 2.39 - 0.5 * math.sin(yaw), yaw), seed=0)
    head = HeadAngles(pan, TILT)
    before, odom_before = robot.capture(pan, TILT), robot.odometry()
    robot.move(0.5)
    now, odom_now = robot.capture(pan, TILT), robot.odometry()
    assert now.truth is not None and now.truth.floor_mask is not None
    mask = segment_floor(now.image, oak).mask
    loose = ground_evidence(now.image, before.image, robot.calibration, head, head, odom_now.relative_to(odom_before),
                            robot.model.camera_height_m, mask, p)  # fmt: skip
    assert (loose.on & ~now.truth.floor_mask).sum() > 3 * max(int((evidence.on & ~truth).sum()), 1)


def _creep(model: FloorModel, world_name: str, x: float, y: float, yaw_deg: float, creep_m: float = 0.10):
    """Two views straight ahead, ``creep_m`` apart (an explorer's drive check); the obstacle point and the truth."""
    robot = SimRobot(load_world(world_name), start=Pose2D(x, y, math.radians(yaw_deg)), seed=0)
    head = HeadAngles(0.0, TILT)
    before, odom_before = robot.capture(0.0, TILT), robot.odometry()
    robot.move(creep_m)
    now, odom_now = robot.capture(0.0, TILT), robot.odometry()
    mask = segment_floor(now.image, model).mask
    p = ParallaxParams()
    evidence = ground_evidence(now.image, before.image, robot.calibration, head, head,
                               odom_now.relative_to(odom_before), robot.model.camera_height_m, mask, p)  # fmt: skip
    point = obstacle_point(evidence, robot.calibration, head, robot.model.camera_height_m, 0.0, 0.3, 0.8, p)
    assert now.truth is not None and now.truth.floor_mask is not None and now.truth.ranges is not None
    return mask, point, now.truth


# where the explorer bumped before the check: the lab's south wall (skirting the grout's grey) at
# two places, its concrete pillar; and open floor, where nothing may be found
BUMPS = [(4.21, 0.43, 215.0), (0.75, 0.36, -131.0), (3.20, 2.55, 6.0)]


@pytest.fixture(scope="module")
def lab_tiles() -> FloorModel:
    return _oak_model("lab", Pose2D(5.0, 2.0, 0.0))


@pytest.mark.parametrize(("x", "y", "yaw"), BUMPS)
def test_an_obstacle_the_colours_call_floor_is_found(lab_tiles: FloorModel, x: float, y: float, yaw: float) -> None:
    mask, point, truth = _creep(lab_tiles, "lab", x, y, yaw)
    assert (mask & ~truth.floor_mask).sum() > 0.05 * mask.size  # the colour model calls some of it floor
    assert point is not None
    ranges = truth.ranges
    bearings = ranges.angles_rad
    along, across = ranges.ranges_m * np.cos(bearings), np.abs(ranges.ranges_m * np.sin(bearings))
    nearest = float(along[(across <= 0.3) & np.isfinite(along)].min())  # the truth's nearest point in the band
    assert 0.0 < point[0] <= nearest + 0.05
    assert abs(point[1]) <= 0.3


def test_a_plain_wall_filling_the_view_blocks(lab_tiles: FloorModel) -> None:
    # 1 cm from the lab's west wall after the creep: its foot lies below the image, its paint is bare
    mask, point, _ = _creep(lab_tiles, "lab", 0.31, 0.48, -171.0)
    assert mask.mean() > 0.5  # the colours call the wall floor
    assert point == (0.0, 0.0)


@pytest.mark.parametrize(("x", "y", "yaw"), [(5.5, 2.0, 0.0), (6.0, 1.5, 90.0), (2.0, 1.2, 0.0)])
def test_open_floor_has_no_obstacle(lab_tiles: FloorModel, x: float, y: float, yaw: float) -> None:
    _, point, truth = _creep(lab_tiles, "lab", x, y, yaw)
    ranges = truth.ranges
    along, across = ranges.ranges_m * np.cos(ranges.angles_rad), np.abs(ranges.ranges_m * np.sin(ranges.angles_rad))
    assert float(along[(across <= 0.3) & np.isfinite(along)].min()) > 0.8  # the premise: the band is clear to the reach
    assert point is None
