"""The simulator's ground truth is right: floor masks, ranges, depths and image positions.

Everything here is checked against geometry written out independently in the test: a brute-force
ray caster (no angular culling, every pixel against every plane) and the [S08] Sect. II-B
equations phi = atan((y - cy) / fy), d = h cot(beta + phi), theta = alpha + atan((x - cx) / fx).
"""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest
from numpy.typing import NDArray

from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.raycast import HitKind
from imgnav.sim.render import SensorEffects, View, render_view, true_ranges
from imgnav.sim.scene import Scene
from imgnav.sim.world import Material, MaterialKind, Obstacle, Wall, World

_PAINT = Material(MaterialKind.PAINT, (0.8, 0.8, 0.8))
_WOOD = Material(MaterialKind.WOOD, (0.5, 0.3, 0.2))
_QUIET = SensorEffects(noise_std=0.0)
_ROOM = ((0.0, 0.0), (6.0, 0.0), (6.0, 6.0), (0.0, 6.0), (0.0, 0.0))
_CEILING_M = 2.5


def _box(x0: float, y0: float, x1: float, y1: float) -> tuple[tuple[float, float], ...]:
    return ((x0, y0), (x1, y0), (x1, y1), (x0, y1))


def _world(*obstacles: Obstacle) -> World:
    return World(
        name="box",
        walls=(Wall(points=_ROOM, material=_PAINT),),
        floor=Material(MaterialKind.TILES, (0.6, 0.6, 0.6)),
        ceiling=Material(MaterialKind.CEILING, (0.9, 0.9, 0.9)),
        ceiling_m=_CEILING_M,
        obstacles=obstacles,
    )


_LOW = Obstacle("crate", _box(4.0, 1.0, 4.6, 1.8), 0.3, _WOOD)  # lower than the camera: its top is seen
_TALL = Obstacle("pillar", _box(1.0, 4.0, 1.5, 4.5), 2.0, _WOOD)


def _render(scene: Scene, camera: Camera, pose: Pose2D, head: HeadAngles, h: float) -> View:
    return render_view(scene, camera, pose, head, h, _QUIET, np.random.default_rng(0))


# --- the brute-force reference ----------------------------------------------------------------


def _pixel_rays(calib: CameraCalibration, tilt_rad: float, heading_rad: float) -> NDArray[np.float64]:
    """(P, 3) world-frame ray of every pixel (row-major), camera z = 1 scaling, undistorted pinhole."""
    v, u = np.mgrid[0 : calib.height_px, 0 : calib.width_px].astype(np.float64)
    x = ((u - calib.cx) / calib.fx).ravel()
    y = ((v - calib.cy) / calib.fy).ravel()
    cam = np.stack([x, y, np.ones_like(x)], axis=1)  # x right, y down, z along the optical axis
    # Camera axes in the level heading frame (forward, left, up): right = -left, down = -up, z = fwd.
    level = np.array([[0.0, 0.0, 1.0], [-1.0, 0.0, 0.0], [0.0, -1.0, 0.0]])
    cb, sb = math.cos(tilt_rad), math.sin(tilt_rad)
    pitch_down = np.array([[cb, 0.0, sb], [0.0, 1.0, 0.0], [-sb, 0.0, cb]])  # about +left: fwd goes down
    ch, sh = math.cos(heading_rad), math.sin(heading_rad)
    yaw = np.array([[ch, -sh, 0.0], [sh, ch, 0.0], [0.0, 0.0, 1.0]])
    rays: NDArray[np.float64] = cam @ (yaw @ pitch_down @ level).T
    return rays


def _reference_kind(
    world: World, calib: CameraCalibration, pose: Pose2D, head: HeadAngles, h: float
) -> NDArray[np.int8]:
    """HitKind of every pixel by intersecting its ray with every plane and keeping the nearest."""
    d = _pixel_rays(calib, head.tilt_rad, pose.yaw_rad + head.pan_rad)
    dx, dy, dz = d[:, 0], d[:, 1], d[:, 2]
    o = np.array([pose.x_m, pose.y_m, h])
    best = np.full(dx.shape, np.inf)
    kind = np.full(dx.shape, int(HitKind.NONE), dtype=np.int8)

    def take(t: NDArray[np.float64], ok: NDArray[np.bool_], what: HitKind) -> None:
        closer = ok & (t > 0) & (t < best)
        best[closer] = t[closer]
        kind[closer] = what

    with np.errstate(divide="ignore", invalid="ignore"):
        take(-h / dz, dz < 0, HitKind.FLOOR)
        take((world.ceiling_m - h) / dz, dz > 0, HitKind.CEILING)
        segments = [
            (p, q, world.ceiling_m) for w in world.walls for p, q in zip(w.points[:-1], w.points[1:], strict=True)
        ]
        for ob in world.obstacles:
            ring = (*ob.polygon, ob.polygon[0])
            segments += [(p, q, ob.height_m) for p, q in itertools.pairwise(ring)]
        for (ax, ay), (bx, by), top in segments:
            ex, ey = bx - ax, by - ay
            den = dx * ey - dy * ex  # o + t d = a + s (b - a), horizontally
            t = ((ax - o[0]) * ey - (ay - o[1]) * ex) / den
            s = ((ax - o[0]) * dy - (ay - o[1]) * dx) / den
            z = o[2] + t * dz
            take(t, (s >= 0) & (s <= 1) & (z >= 0) & (z <= top), HitKind.FACE)
        for ob in world.obstacles:  # axis-aligned boxes only
            xs, ys = [p[0] for p in ob.polygon], [p[1] for p in ob.polygon]
            t = (ob.height_m - h) / dz
            hx, hy = o[0] + t * dx, o[1] + t * dy
            inside = (hx >= min(xs)) & (hx <= max(xs)) & (hy >= min(ys)) & (hy <= max(ys))
            take(t, (dz < 0) & (ob.height_m < h) & inside, HitKind.TOP)
    return kind.reshape(calib.height_px, calib.width_px)


_VIEWS = [
    (Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, 0.0), 0.40),
    (Pose2D(3.0, 3.0, 0.3), HeadAngles(0.5, math.radians(15.0)), 0.40),
    (Pose2D(2.0, 2.5, -0.7), HeadAngles(0.0, math.radians(20.0)), 0.55),  # faces the crate
    (Pose2D(2.5, 2.5, 2.0), HeadAngles(0.2, math.radians(10.0)), 0.40),  # faces the pillar
    (Pose2D(5.0, 5.0, math.radians(45.0)), HeadAngles(0.0, math.radians(45.0)), 0.80),  # into a corner
    (Pose2D(0.5, 0.5, math.radians(45.0)), HeadAngles(0.0, math.radians(-10.0)), 0.30),  # looks up: ceiling
]


@pytest.mark.parametrize(("pose", "head", "h"), _VIEWS)
def test_floor_mask_is_exactly_the_pixels_whose_ray_hits_the_floor(pose: Pose2D, head: HeadAngles, h: float) -> None:
    world = _world(_LOW, _TALL)
    camera = Camera.default()
    view = _render(Scene.from_world(world), camera, pose, head, h)
    reference = _reference_kind(world, camera.calibration, pose, head, h)
    assert view.floor_mask.shape == (240, 320)
    assert view.floor_mask.dtype == np.bool_
    assert 0 < np.count_nonzero(reference == HitKind.FLOOR) < reference.size
    mismatches = int(np.count_nonzero(view.floor_mask != (reference == HitKind.FLOOR)))
    assert mismatches == 0
    assert np.count_nonzero(view.hit_kind != reference) == 0


def test_reference_rays_match_the_camera_rays() -> None:
    camera = Camera.default()
    tilt = math.radians(30.0)
    fan = camera.fan(tilt)
    rays = _pixel_rays(camera.calibration, tilt, 0.0)
    np.testing.assert_allclose(np.stack([fan.forward, fan.left, fan.up], axis=1), rays, atol=1e-12)


def test_the_brute_force_reference_sees_a_wrong_mask() -> None:
    """The comparison can fail: a mask rendered for another height differs from the reference."""
    world = _world(_LOW, _TALL)
    camera = Camera.default()
    pose, head = Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, 0.0)
    view = _render(Scene.from_world(world), camera, pose, head, 0.40)
    reference = _reference_kind(world, camera.calibration, pose, head, 0.45)
    assert np.count_nonzero(view.floor_mask != (reference == HitKind.FLOOR)) > 100


# --- [S08] Sect. II-B: d = h cot(beta + phi) --------------------------------------------------


@pytest.mark.parametrize("tilt_deg", [5.0, 20.0, 30.0, 45.0])
@pytest.mark.parametrize("h", [0.30, 0.40, 0.80])
def test_range_of_floor_pixels_is_h_cot_beta_plus_phi(tilt_deg: float, h: float) -> None:
    scene = Scene.from_world(_world())
    camera = Camera.default()
    calib = camera.calibration
    beta = math.radians(tilt_deg)
    view = _render(scene, camera, Pose2D(0.2, 3.0, 0.0), HeadAngles(0.0, beta), h)
    rows, cols = np.nonzero(view.floor_mask)
    assert rows.size > 1000
    x = (cols - calib.cx) / calib.fx
    y = (rows - calib.cy) / calib.fy
    depth = view.depth_m[rows, cols].astype(np.float64)
    forward = depth * (math.cos(beta) - y * math.sin(beta))  # hit point along the robot's heading
    lateral = depth * x
    expected = h / np.tan(beta + np.arctan(y))  # phi = atan((y - cy) / fy)
    # d is the distance along the heading for every floor pixel, whatever its column.
    np.testing.assert_allclose(forward, expected, rtol=1e-5)
    # In the centre column (x = cx to within half a pixel) it is the horizontal distance too.
    centre = np.abs(cols - calib.cx) <= 0.5
    assert np.count_nonzero(centre) > 10
    horizontal = np.hypot(forward, lateral)[centre]
    assert np.max(np.abs(horizontal / expected[centre] - 1.0)) < 0.01


def test_floor_pixels_below_the_horizon_only_at_tilt_zero() -> None:
    scene = Scene.from_world(_world())
    camera = Camera.default()
    view = _render(scene, camera, Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, 0.0), 0.40)
    rows, _cols = np.nonzero(view.floor_mask)
    assert rows.min() > camera.calibration.cy


# --- projection: a wall ahead and a vertical edge at a known bearing -------------------------


@pytest.mark.parametrize("h", [0.30, 0.40, 0.60])
def test_wall_floor_boundary_is_at_cy_plus_fy_h_over_distance(h: float) -> None:
    scene = Scene.from_world(_world())
    camera = Camera.default()
    calib = camera.calibration
    view = _render(scene, camera, Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, 0.0), h)  # wall x = 6: 3 m ahead
    for col in (math.floor(calib.cx), math.ceil(calib.cx)):
        floor_rows = np.nonzero(view.floor_mask[:, col])[0]
        boundary = floor_rows.min()
        assert np.all(np.diff(floor_rows) == 1)  # floor from the boundary down to the image bottom
        assert floor_rows.max() == calib.height_px - 1
        assert abs(boundary - (calib.cy + calib.fy * h / 3.0)) <= 1.0
        assert np.all(view.hit_kind[:boundary, col] == HitKind.FACE)


def test_depth_is_the_distance_along_the_optical_axis() -> None:
    """A wall 3 m ahead at tilt 0 is 3 m deep in every wall pixel, not just the centre one."""
    scene = Scene.from_world(_world())
    camera = Camera.default()
    view = _render(scene, camera, Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, 0.0), 0.40)
    cy, cx = round(camera.calibration.cy), round(camera.calibration.cx)
    assert view.hit_kind[cy, cx] == HitKind.FACE
    assert abs(float(view.depth_m[cy, cx]) - 3.0) < 0.01
    wall = view.hit_kind == HitKind.FACE
    assert np.count_nonzero(wall) > 20_000
    np.testing.assert_allclose(view.depth_m[wall], 3.0, atol=0.01)


def test_vertical_edges_appear_at_cx_minus_fx_tan_bearing() -> None:
    """[S08] II-B: theta = alpha + atan((x - cx) / fx), bearing left positive -> smaller x."""
    pillar = Obstacle("pillar", _box(3.0, 3.3, 3.4, 3.9), 2.0, _WOOD)  # front face x = 3: 2 m ahead
    scene = Scene.from_world(_world(pillar))
    camera = Camera.default()
    calib = camera.calibration
    for pan_deg in (0.0, 8.0, -6.0):
        pan = math.radians(pan_deg)
        view = _render(scene, camera, Pose2D(1.0, 3.5, 0.0), HeadAngles(pan, 0.0), 0.40)
        row = round(calib.cy)
        cols = np.nonzero(view.hit_kind[row] == HitKind.FACE)[0]
        near = cols[view.depth_m[row, cols] < 3.0]  # the pillar (about 2 m), not the far wall (5 m)
        assert near.size > 0
        assert np.all(np.diff(near) == 1)
        # the edges' bearings in the robot frame; relative to the optical axis subtract the pan
        left = math.atan2(3.9 - 3.5, 2.0) - pan
        right = math.atan2(3.3 - 3.5, 2.0) - pan
        assert abs(near.min() - (calib.cx - calib.fx * math.tan(left))) <= 1.0
        assert abs(near.max() - (calib.cx - calib.fx * math.tan(right))) <= 1.0


# --- true ranges ------------------------------------------------------------------------------


def _range_at(ranges_m: NDArray[np.float32], angles: NDArray[np.float64], bearing: float) -> float:
    k = int(np.argmin(np.abs(angles - bearing)))
    assert abs(angles[k] - bearing) < 1e-9
    return float(ranges_m[k])


def test_true_range_ahead_and_into_the_corner() -> None:
    scene = Scene.from_world(_world())
    polar = true_ranges(scene, Pose2D(3.0, 3.0, 0.0), 0.0, math.radians(90.0), 91)
    angles = polar.angles_rad
    assert polar.ranges_m.shape == (91,)
    assert abs(angles[0] + math.pi / 4) < 1e-12
    assert abs(_range_at(polar.ranges_m, angles, 0.0) - 3.0) <= 1e-6
    assert abs(_range_at(polar.ranges_m, angles, math.radians(45.0)) - 3.0 * math.sqrt(2.0)) <= 1e-6
    assert abs(_range_at(polar.ranges_m, angles, math.radians(-45.0)) - 3.0 * math.sqrt(2.0)) <= 1e-6
    # every bearing against the wall x = 6: 3 / cos(theta)
    np.testing.assert_allclose(polar.ranges_m, 3.0 / np.cos(angles), rtol=1e-6)


def test_true_range_bearings_are_left_positive_in_the_robot_frame() -> None:
    scene = Scene.from_world(_world())
    # at (2, 3) facing +x: 4 m ahead, 3 m to the left and right; look left with the pan
    polar = true_ranges(scene, Pose2D(2.0, 3.0, 0.0), math.radians(90.0), math.radians(40.0), 41)
    assert abs(_range_at(polar.ranges_m, polar.angles_rad, math.radians(90.0)) - 3.0) <= 1e-6
    polar = true_ranges(scene, Pose2D(2.0, 4.0, 0.0), math.radians(90.0), math.radians(40.0), 41)
    assert abs(_range_at(polar.ranges_m, polar.angles_rad, math.radians(90.0)) - 2.0) <= 1e-6
    polar = true_ranges(scene, Pose2D(2.0, 4.0, 0.0), math.radians(-90.0), math.radians(40.0), 41)
    assert abs(_range_at(polar.ranges_m, polar.angles_rad, math.radians(-90.0)) - 4.0) <= 1e-6


def test_obstacles_shorten_true_ranges() -> None:
    pillar = Obstacle("pillar", _box(4.0, 2.8, 4.4, 3.2), 2.0, _WOOD)
    pose = Pose2D(3.0, 3.0, 0.0)
    empty = true_ranges(Scene.from_world(_world()), pose, 0.0, math.radians(50.0), 51)
    full = true_ranges(Scene.from_world(_world(pillar)), pose, 0.0, math.radians(50.0), 51)
    angles = full.angles_rad
    assert abs(_range_at(full.ranges_m, angles, 0.0) - 1.0) <= 1e-6
    shadow = np.abs(np.tan(angles)) < 0.2 - 1e-9  # rays that meet the pillar's front face x = 4
    np.testing.assert_allclose(full.ranges_m[shadow], 1.0 / np.cos(angles[shadow]), rtol=1e-6)
    np.testing.assert_array_equal(full.ranges_m[~shadow], empty.ranges_m[~shadow])
    assert np.all(full.ranges_m <= empty.ranges_m)


def test_even_a_low_obstacle_shortens_the_floor_level_range() -> None:
    crate = Obstacle("crate", _box(4.0, 2.5, 4.5, 3.5), 0.1, _WOOD)
    polar = true_ranges(Scene.from_world(_world(crate)), Pose2D(3.0, 3.0, 0.0), 0.0, math.radians(10.0), 11)
    assert abs(_range_at(polar.ranges_m, polar.angles_rad, 0.0) - 1.0) <= 1e-6


def test_nothing_within_range_max_is_inf() -> None:
    polar = true_ranges(Scene.from_world(_world()), Pose2D(3.0, 3.0, 0.0), 0.0, 0.5, 5, range_max_m=2.0)
    assert np.all(np.isinf(polar.ranges_m))


# --- pan versus heading; lens distortion ------------------------------------------------------


@pytest.mark.parametrize(("yaw", "pan"), [(0.3, 0.8), (-1.2, 2.5), (2.9, -0.6)])
def test_pan_and_heading_compose(yaw: float, pan: float) -> None:
    scene = Scene.from_world(_world(_LOW, _TALL))
    camera = Camera.default()
    tilt = math.radians(25.0)
    a = _render(scene, camera, Pose2D(3.0, 2.5, yaw), HeadAngles(pan, tilt), 0.40)
    b = _render(scene, camera, Pose2D(3.0, 2.5, yaw + pan), HeadAngles(0.0, tilt), 0.40)
    np.testing.assert_array_equal(a.floor_mask, b.floor_mask)
    np.testing.assert_array_equal(a.depth_m, b.depth_m)
    ra = true_ranges(scene, Pose2D(3.0, 2.5, yaw), pan, math.radians(50.0), 51)
    rb = true_ranges(scene, Pose2D(3.0, 2.5, yaw + pan), 0.0, math.radians(50.0), 51)
    np.testing.assert_allclose(ra.angles_rad - pan, rb.angles_rad, atol=1e-12)
    np.testing.assert_allclose(ra.ranges_m, rb.ranges_m, rtol=1e-6)


def _calibration(distortion: tuple[float, ...]) -> CameraCalibration:
    f = 160.0 / math.tan(math.radians(25.0))
    K = np.array([[f, 0.0, 160.0], [0.0, f, 120.0], [0.0, 0.0, 1.0]])  # principal point on a pixel
    model = DistortionModel.PLUMB_BOB if distortion else DistortionModel.NONE
    return CameraCalibration(320, 240, K, np.array(distortion, dtype=np.float64), model)


def test_plumb_bob_distortion_bends_the_mask_but_not_the_centre_pixel() -> None:
    scene = Scene.from_world(_world())
    pinhole = Camera.from_calibration(_calibration(()))
    bent = Camera.from_calibration(_calibration((-0.30, 0.10, 0.0, 0.0, 0.0)))
    beta = math.radians(20.0)
    pose, head = Pose2D(3.0, 3.0, 0.0), HeadAngles(0.0, beta)
    a = _render(scene, pinhole, pose, head, 0.40)
    b = _render(scene, bent, pose, head, 0.40)
    assert np.count_nonzero(a.floor_mask != b.floor_mask) > 300
    # barrel distortion pulls the image corners in: a distorted corner pixel sees further out
    assert abs(bent.xy[0, 0]) > abs(pinhole.xy[0, 0])
    centre = 120 * 320 + 160
    np.testing.assert_allclose(bent.xy[centre], (0.0, 0.0), atol=1e-9)
    assert a.floor_mask[120, 160]
    assert b.floor_mask[120, 160]
    assert abs(float(a.depth_m[120, 160]) - float(b.depth_m[120, 160])) < 1e-6
    assert abs(float(b.depth_m[120, 160]) - 0.40 / math.sin(beta)) < 1e-4  # the axis meets the floor
