"""Horizon boundary computation: the [S08] Sect. II-B equations, floor points, masks to plots, merging."""

from __future__ import annotations

import math

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from imgnav.adapters.world_files import load_world
from imgnav.errors import ConfigError, ShapeError
from imgnav.params import HorizonParams
from imgnav.perception.horizon import (
    bearing_from_column,
    distance_from_phi,
    floor_points_from_pixels,
    grid_step_rad,
    merge_polar,
    phi_from_row,
    polar_from_mask,
)
from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, PolarRange, Pose2D
from imgnav.sim.camera import DEFAULT_HFOV_RAD, Camera
from imgnav.sim.render import SensorEffects, render_view, true_ranges
from imgnav.sim.scene import Scene

H_M = 0.4
TILT = math.radians(30.0)
CALIB = CameraCalibration.from_fov(320, 240, math.radians(50.0))  # f = 343.1, c = (159.5, 119.5)
PARAMS = HorizonParams()
STEP = grid_step_rad(PARAMS)


# --- the three equations, by hand ----------------------------------------------------------------


def test_s08_phi_hand_computed() -> None:
    # fy = 200, cy = 120, y = 220: phi = atan(100 / 200) = atan(0.5) = 0.463647609 rad (26.565 deg)
    assert phi_from_row(220.0, 120.0, 200.0) == pytest.approx(0.4636476090008061, abs=1e-12)
    assert phi_from_row(120.0, 120.0, 200.0) == 0.0


def test_s08_distance_d_equals_h_cot_beta_plus_phi() -> None:
    # h = 0.4, beta = 30 deg, phi = atan(0.5): tan(beta + phi) = (1/sqrt3 + 1/2) / (1 - 1/(2 sqrt3))
    # = 1.0773503 / 0.7113249 = 1.5145780, so d = 0.4 / 1.5145780 = 0.2641016 m
    assert distance_from_phi(math.atan(0.5), math.radians(30.0), 0.4) == pytest.approx(0.2641016151, abs=1e-9)
    # the optical axis itself (phi = 0): d = h cot(beta) = 0.4 * sqrt(3) = 0.6928203 m
    assert distance_from_phi(0.0, math.radians(30.0), 0.4) == pytest.approx(0.6928203230, abs=1e-9)


def test_s08_bearing_theta() -> None:
    # fx = 200, cx = 160, x = 210, alpha = 20 deg: [S08] (clockwise) 20 deg + atan(0.25); CCW here
    # theta = 0.3490659 - 0.2449787 = 0.1040872 rad: the pixel right of centre is right of the pan.
    assert bearing_from_column(210.0, 160.0, 200.0, math.radians(20.0)) == pytest.approx(0.1040871873, abs=1e-9)
    assert bearing_from_column(160.0, 160.0, 200.0, 0.3) == pytest.approx(0.3)


def test_distance_at_or_above_the_horizon_is_inf() -> None:
    d = distance_from_phi(np.array([-0.6, -0.5, -0.4]), 0.5, H_M)
    assert np.isinf(d[0]) and np.isinf(d[1]) and np.isfinite(d[2])


def test_equations_are_vectorised() -> None:
    rows = np.arange(12.0).reshape(3, 4)
    assert phi_from_row(rows, 5.0, 100.0).shape == (3, 4)
    assert distance_from_phi(phi_from_row(rows, 5.0, 100.0), TILT, H_M).shape == (3, 4)
    assert bearing_from_column(rows, 5.0, 100.0, 0.0).shape == (3, 4)


# --- exact floor points ----------------------------------------------------------------------------


def _project(forward_m: NDArray[np.float64], left_m: NDArray[np.float64], tilt_rad: float) -> NDArray[np.float64]:
    """Pixels of floor points (camera heading frame), written independently: camera axes x, y, z."""
    cb, sb = math.cos(tilt_rad), math.sin(tilt_rad)
    z = forward_m * cb + H_M * sb
    x = -left_m
    y = -forward_m * sb + H_M * cb
    return np.stack([CALIB.cx + CALIB.fx * x / z, CALIB.cy + CALIB.fy * y / z], axis=1)


def test_floor_points_round_trip_a_projection() -> None:
    forward = np.array([0.5, 1.0, 1.5, 2.0, 0.8])
    left = np.array([0.0, 0.3, -0.4, 0.6, -0.1])
    pan = math.radians(40.0)
    ranges, bearings = floor_points_from_pixels(_project(forward, left, TILT), CALIB, HeadAngles(pan, TILT), H_M)
    np.testing.assert_allclose(ranges, np.hypot(forward, left), rtol=1e-9)
    np.testing.assert_allclose(bearings, pan + np.arctan2(left, forward), atol=1e-9)


def test_floor_points_centre_column_is_the_paper_distance() -> None:
    ranges, bearings = floor_points_from_pixels(np.array([[CALIB.cx, 200.0]]), CALIB, HeadAngles(0.2, TILT), H_M)
    paper = distance_from_phi(phi_from_row(200.0, CALIB.cy, CALIB.fy), TILT, H_M)
    assert ranges[0] == pytest.approx(float(paper)) and bearings[0] == pytest.approx(0.2)


def test_floor_points_above_the_horizon_are_inf() -> None:
    ranges, _ = floor_points_from_pixels(np.array([[100.0, 0.0], [100.0, 239.0]]), CALIB, HeadAngles(0.0, 0.1), H_M)
    assert np.isinf(ranges[0]) and np.isfinite(ranges[1])


@pytest.mark.parametrize("model", [DistortionModel.PLUMB_BOB, DistortionModel.EQUIDISTANT])
def test_floor_points_undistort_first(model: DistortionModel) -> None:
    D = (
        np.array([-0.2, 0.05, 0.001, -0.001, 0.0])
        if model == DistortionModel.PLUMB_BOB
        else np.array([0.1, -0.02, 0, 0])
    )
    calib = CameraCalibration(320, 240, CALIB.K, D, model)
    forward, left = np.array([0.6, 1.2, 1.8]), np.array([0.2, -0.5, 0.4])
    ideal = (_project(forward, left, TILT) - [CALIB.cx, CALIB.cy]) / [CALIB.fx, CALIB.fy]
    pts = np.concatenate([ideal, np.ones((3, 1))], axis=1).reshape(-1, 1, 3)
    if model == DistortionModel.EQUIDISTANT:
        distorted = cv2.fisheye.distortPoints(ideal.reshape(-1, 1, 2), calib.K, D)
    else:
        distorted, _ = cv2.projectPoints(pts, np.zeros(3), np.zeros(3), calib.K, D)
    ranges, _ = floor_points_from_pixels(
        np.asarray(distorted, np.float64).reshape(-1, 2), calib, HeadAngles(0.0, TILT), H_M
    )
    np.testing.assert_allclose(ranges, np.hypot(forward, left), rtol=1e-4)


def test_floor_points_reject_bad_shape() -> None:
    with pytest.raises(ShapeError, match="xy_px"):
        floor_points_from_pixels(np.zeros((4, 3)), CALIB, HeadAngles(0.0, TILT), H_M)


# --- laws --------------------------------------------------------------------------------------------


@settings(max_examples=200, deadline=None)
@given(
    x=st.floats(0.0, 319.0),
    y=st.floats(0.0, 238.0),
    dy=st.floats(0.05, 100.0),
    tilt_deg=st.floats(5.0, 45.0),
)
def test_range_falls_as_the_boundary_moves_down(x: float, y: float, dy: float, tilt_deg: float) -> None:
    tilt = math.radians(tilt_deg)
    horizon_y = CALIB.cy - CALIB.fy * math.tan(tilt)
    y_top = max(y, horizon_y + 0.5)
    y_low = min(y_top + dy, 239.0)
    if y_low <= y_top:
        return
    ranges, _ = floor_points_from_pixels(np.array([[x, y_top], [x, y_low]]), CALIB, HeadAngles(0.0, tilt), H_M)
    assert ranges[1] < ranges[0]


@settings(max_examples=200, deadline=None)
@given(dx=st.floats(0.0, 400.0), alpha=st.floats(-3.0, 3.0), y=st.floats(150.0, 239.0))
def test_bearing_is_antisymmetric_about_cx(dx: float, alpha: float, y: float) -> None:
    right = bearing_from_column(CALIB.cx + dx, CALIB.cx, CALIB.fx, alpha) - alpha
    left = bearing_from_column(CALIB.cx - dx, CALIB.cx, CALIB.fx, alpha) - alpha
    assert float(right) == pytest.approx(-float(left), abs=1e-12)
    pix = np.array([[CALIB.cx + dx, y], [CALIB.cx - dx, y]])
    _, exact = floor_points_from_pixels(pix, CALIB, HeadAngles(alpha, TILT), H_M)
    assert exact[0] - alpha == pytest.approx(-(exact[1] - alpha), abs=1e-9)


# --- masks to plots ------------------------------------------------------------------------------------


def _mask_from_row(row: int) -> NDArray[np.bool_]:
    mask = np.zeros((240, 320), dtype=bool)
    mask[row:] = True
    return mask


def test_straight_boundary_gives_the_expected_ranges() -> None:
    plot = polar_from_mask(_mask_from_row(150), CALIB, HeadAngles(0.0, TILT), H_M, PARAMS)
    assert plot.ranges_m.dtype == np.float32 and plot.angle_increment_rad == pytest.approx(STEP)
    centre = distance_from_phi(phi_from_row(149.5, CALIB.cy, CALIB.fy), TILT, H_M)  # the pixel's upper edge
    assert float(np.min(plot.ranges_m)) == pytest.approx(float(centre), rel=1e-5)
    np.testing.assert_allclose(plot.ranges_m, plot.ranges_m[::-1], rtol=1e-6)  # symmetric about the pan
    corner, corner_bearing = floor_points_from_pixels(np.array([[0.0, 149.5]]), CALIB, HeadAngles(0.0, TILT), H_M)
    assert 0.99 * corner[0] <= float(np.max(plot.ranges_m)) <= corner[0]  # the edge bin's nearest column
    assert plot.angle_max_rad == pytest.approx(float(corner_bearing[0]), abs=STEP / 2 + 1e-9)
    assert np.all(np.diff(plot.ranges_m[plot.angles_rad >= 0]) >= 0)  # farther towards the edge


def test_floor_to_the_top_is_free_and_no_floor_is_blocked() -> None:
    head = HeadAngles(0.0, TILT)
    assert np.all(np.isposinf(polar_from_mask(np.ones((240, 320), bool), CALIB, head, H_M, PARAMS).ranges_m))
    assert np.all(polar_from_mask(np.zeros((240, 320), bool), CALIB, head, H_M, PARAMS).ranges_m == 0.0)
    half = np.zeros((240, 320), dtype=bool)
    half[:, :100] = True  # the image's left: bearings left of the pan
    plot = polar_from_mask(half, CALIB, head, H_M, PARAMS)
    # tilted, a column is no constant bearing: column 100's bottom pixel (blocked) lies at 14.0 deg,
    # column 99's top (free) at 9.6 deg; the overlap is blocked (an obstacle in either is there)
    assert np.all(np.isposinf(plot.ranges_m[plot.angles_rad > math.radians(14.1)]))
    assert np.all(plot.ranges_m[plot.angles_rad < 0.0] == 0.0)


def test_boundary_above_the_horizon_or_past_range_max_is_free() -> None:
    head = HeadAngles(0.0, math.radians(5.0))  # horizon near row 89.5
    assert np.all(np.isposinf(polar_from_mask(_mask_from_row(50), CALIB, head, H_M, PARAMS).ranges_m))
    near = polar_from_mask(_mask_from_row(100), CALIB, head, H_M, PARAMS)  # 0.4 cot(5 - 3.2 deg) = 12.6 m
    assert np.all(np.isposinf(near.ranges_m)) and near.range_max_m == PARAMS.range_max_m


def test_only_floor_connected_to_the_bottom_counts() -> None:
    mask = _mask_from_row(200)
    mask[20:120] = True  # floor seen beyond an obstacle band: not reachable
    plot = polar_from_mask(mask, CALIB, HeadAngles(0.0, TILT), H_M, PARAMS)
    expected = distance_from_phi(phi_from_row(199.5, CALIB.cy, CALIB.fy), TILT, H_M)
    assert float(np.min(plot.ranges_m)) == pytest.approx(float(expected), rel=1e-5)


def test_polar_from_mask_rejects_a_wrong_size() -> None:
    with pytest.raises(ShapeError, match="mask"):
        polar_from_mask(np.ones((120, 160), bool), CALIB, HeadAngles(0.0, TILT), H_M, PARAMS)
    with pytest.raises(ConfigError, match="bearing_step_rad"):
        polar_from_mask(np.ones((240, 320), bool), CALIB, HeadAngles(0.0, TILT), H_M, HorizonParams(-1.0))


# --- against the simulator's ground truth ----------------------------------------------------------------

_POSES = [
    Pose2D(3.0, 2.4, 0.0),
    Pose2D(1.5, 1.5, math.pi),
    Pose2D(3.0, 1.2, -math.pi / 2),
    Pose2D(5.0, 4.2, math.pi / 2),
]


@pytest.fixture(scope="module")
def lab() -> Scene:
    return Scene.from_world(load_world("lab"))


@pytest.mark.parametrize("pose", _POSES)
@pytest.mark.parametrize("pan_deg", [-50.0, 0.0, 50.0])
def test_ranges_match_the_simulator(lab: Scene, pose: Pose2D, pan_deg: float) -> None:
    camera = Camera.default()
    head = HeadAngles(math.radians(pan_deg), TILT)
    view = render_view(lab, camera, pose, head, H_M, SensorEffects(noise_std=0.0), np.random.default_rng(0))
    plot = polar_from_mask(view.floor_mask, camera.calibration, head, H_M, PARAMS)
    truth = true_ranges(lab, pose, head.pan_rad, DEFAULT_HFOV_RAD, camera.calibration.width_px)
    index = np.rint((plot.angles_rad - truth.angle_min_rad) / truth.angle_increment_rad).astype(int)
    inside = (index >= 0) & (index < truth.ranges_m.size)
    true_m = truth.ranges_m[np.clip(index, 0, truth.ranges_m.size - 1)]
    near = inside & (true_m <= 3.0) & np.isfinite(plot.ranges_m)
    if near.sum() >= 10:  # some views see nothing within the floor they show
        rel = np.abs(plot.ranges_m[near] - true_m[near]) / true_m[near]
        assert float(np.median(rel)) <= 0.05
    # "free as far as seen" only where the true obstacle is beyond the floor the image shows
    top, _ = floor_points_from_pixels(np.array([[camera.calibration.cx, -0.5]]), camera.calibration, head, H_M)
    free = inside & np.isposinf(plot.ranges_m)
    assert np.all(true_m[free] >= 0.95 * top[0])


# --- merging the pans of one stop -----------------------------------------------------------------------


def _arc(start_deg: float, stop_deg: float, range_m: float, step_deg: float = 0.5) -> PolarRange:
    n = round((stop_deg - start_deg) / step_deg) + 1
    return PolarRange(math.radians(start_deg), math.radians(step_deg), np.full(n, range_m, np.float32), 10.0)


def test_merge_two_overlapping_pans_takes_the_minimum() -> None:
    merged = merge_polar([_arc(-30.0, 10.0, 2.0), _arc(-10.0, 30.0, 1.0)], PARAMS)
    deg = np.degrees(merged.angles_rad)
    assert deg[0] == pytest.approx(-30.0) and deg[-1] == pytest.approx(30.0)
    np.testing.assert_allclose(merged.ranges_m[deg < -10.2], 2.0)
    np.testing.assert_allclose(merged.ranges_m[deg > -10.2], 1.0)


def test_merge_leaves_unseen_bearings_unknown() -> None:
    merged = merge_polar([_arc(-30.0, 0.0, 2.0), _arc(40.0, 60.0, 1.0)], PARAMS)
    deg = np.degrees(merged.angles_rad)
    gap = (deg > 0.2) & (deg < 39.8)
    assert np.all(np.isnan(merged.ranges_m[gap])) and not np.any(np.isnan(merged.ranges_m[~gap]))


def test_merge_wraps_around_the_back() -> None:
    merged = merge_polar([_arc(160.0, 179.5, 1.5), _arc(-180.0, -160.0, 2.5)], PARAMS)
    assert math.degrees(merged.angle_min_rad) == pytest.approx(160.0)
    assert math.degrees(merged.angle_max_rad) == pytest.approx(200.0)
    assert merged.ranges_m.size == 81 and not np.any(np.isnan(merged.ranges_m))


def test_merge_a_full_panorama_runs_from_minus_pi() -> None:
    arcs = [_arc(a - 25.0, a + 25.0, 1.0 + a / 1000.0) for a in range(-180, 180, 45)]
    merged = merge_polar(arcs, PARAMS)
    assert merged.ranges_m.size == 720 and merged.angle_min_rad == pytest.approx(-math.pi)
    assert not np.any(np.isnan(merged.ranges_m))


def test_merge_needs_a_seen_plot() -> None:
    with pytest.raises(ShapeError, match="merge_polar"):
        merge_polar([], PARAMS)
    with pytest.raises(ShapeError, match="merge_polar"):
        merge_polar([_arc(0.0, 10.0, math.nan)], PARAMS)


def test_merge_closes_a_narrow_seam_between_abutting_pans_but_not_a_wide_gap() -> None:
    from imgnav.params import HorizonParams
    from imgnav.perception.horizon import merge_polar
    from imgnav.session import PolarRange

    step = math.radians(0.5)
    left = PolarRange(math.radians(0.5), step, np.full(40, 2.0, np.float32), 10.0)  # 0.5 .. 20 deg
    right = PolarRange(math.radians(21.5), step, np.full(40, 3.0, np.float32), 10.0)  # one bin (21 deg) unseen
    far = PolarRange(math.radians(45.0), step, np.full(10, 3.0, np.float32), 10.0)  # a 4 deg gap (41-45) before it
    merged = merge_polar([left, right, far], HorizonParams())
    angles = np.degrees(merged.angles_rad)
    seam = merged.ranges_m[np.argmin(np.abs(angles - 21.0))]
    assert seam == pytest.approx(2.0)  # the nearer neighbour's range closes the seam
    assert np.isnan(merged.ranges_m[np.argmin(np.abs(angles - 43.0))])  # a wider gap stays unknown
