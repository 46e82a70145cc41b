"""Simulated recordings: what is photographed at each stop, determinism, and the written session."""

from __future__ import annotations

import itertools
import math
from pathlib import Path

import numpy as np
import pytest
from rosbags.highlevel import AnyReader
from rosbags.typesys import Stores, get_typestore

from imgnav.adapters.mcap import open_session
from imgnav.adapters.world_files import load_world
from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.errors import InputError
from imgnav.params import CaptureParams
from imgnav.robot import RobotModel
from imgnav.session import Frame
from imgnav.sim.camera import Camera
from imgnav.sim.record import RecordParams, record
from imgnav.sim.robot import RobotParams
from imgnav.sim.scene import Scene
from imgnav.sim.world import Material, MaterialKind, Obstacle, Wall, World

_PAINT = Material(MaterialKind.PAINT, (0.8, 0.8, 0.8))
_FLOOR_VIEWS = len(RobotModel().floor_pans_rad)
_PANORAMA = RobotModel().panorama_pans
_PER_STOP = _FLOOR_VIEWS + _PANORAMA


def _world() -> World:
    return World(
        name="box",
        walls=(Wall(points=((0, 0), (6, 0), (6, 6), (0, 6), (0, 0)), material=_PAINT),),
        floor=Material(MaterialKind.TILES, (0.6, 0.6, 0.6)),
        ceiling=Material(MaterialKind.CEILING, (0.9, 0.9, 0.9)),
        ceiling_m=2.5,
        obstacles=(Obstacle("crate", ((4.0, 4.0), (4.5, 4.0), (4.5, 4.5), (4.0, 4.5)), 0.5, _PAINT),),
        start=(2.0, 2.0, 0.3),
    )


def _record(stops: int = 3, seed: int = 5) -> list[Frame]:
    camera = Camera.default(160, 120)  # small frames keep the test quick
    return list(record(Scene.from_world(_world()), camera, stops, np.random.default_rng(seed)))


@pytest.fixture(scope="module")
def frames() -> list[Frame]:
    return _record()


def test_three_stops_give_three_times_floor_views_plus_panorama(frames: list[Frame]) -> None:
    assert _PER_STOP == 3 + 8
    assert len(frames) == 3 * _PER_STOP
    ids = [f.frame_id for f in frames]
    assert ids[0] == "0000-floor0"
    assert ids[:_PER_STOP] == [f"0000-floor{k}" for k in range(3)] + [f"0000-pano{k}" for k in range(8)]
    assert ids[_PER_STOP] == "0001-floor0"
    assert ids[-1] == "0002-pano7"
    assert len(set(ids)) == len(ids)


def test_floor_views_tilt_30_deg_and_the_panorama_is_level(frames: list[Frame]) -> None:
    limits = RobotParams()
    for stop in range(3):
        block = frames[stop * _PER_STOP : (stop + 1) * _PER_STOP]
        floor, pano = block[:_FLOOR_VIEWS], block[_FLOOR_VIEWS:]
        for f in floor:
            assert f.head is not None
            assert f.head.tilt_rad == pytest.approx(math.radians(30.0))
        for f in pano:
            assert f.head is not None
            assert f.head.tilt_rad == 0.0
        pans = sorted(f.head.pan_rad for f in pano if f.head is not None)
        assert len(set(pans)) == 8
        np.testing.assert_allclose(np.diff(pans), math.radians(45.0), atol=1e-9)
        assert all(limits.body.pan_min_rad <= p <= limits.body.pan_max_rad for p in pans)


def test_stamps_increase_and_every_frame_has_truth_and_odometry(frames: list[Frame]) -> None:
    stamps = [f.stamp_ns for f in frames]
    assert all(b > a for a, b in itertools.pairwise(stamps))
    for f in frames:
        assert f.image.shape == (120, 160, 3)
        assert f.image.dtype == np.uint8
        assert f.calibration is not None
        assert f.odom is not None
        assert f.truth is not None
        assert f.truth.pose is not None
        assert f.truth.floor_mask is not None
        assert f.truth.floor_mask.shape == (120, 160)
        assert f.truth.floor_mask.dtype == np.bool_
        assert f.truth.ranges is not None
        assert len(f.truth.ranges.ranges_m) == 160
    # floor views look down: they see floor; the robot moved between stops
    assert all(np.any(f.truth.floor_mask) for f in frames if f.frame_id.split("-")[1].startswith("floor") and f.truth)
    poses = {(f.truth.pose.x_m, f.truth.pose.y_m) for f in frames if f.truth and f.truth.pose}
    assert len(poses) >= 2


def test_one_stop_keeps_its_pose_and_the_truth_is_within_the_room(frames: list[Frame]) -> None:
    for stop in range(3):
        block = frames[stop * _PER_STOP : (stop + 1) * _PER_STOP]
        assert (
            len({(f.truth.pose.x_m, f.truth.pose.y_m, f.truth.pose.yaw_rad) for f in block if f.truth and f.truth.pose})
            == 1
        )
        assert len({(f.odom.x_m, f.odom.y_m) for f in block if f.odom}) == 1
        pose = block[0].truth.pose if block[0].truth else None
        assert pose is not None
        assert 0.0 < pose.x_m < 6.0
        assert 0.0 < pose.y_m < 6.0


def test_a_recording_is_deterministic_given_the_seed(frames: list[Frame]) -> None:
    again = _record()
    assert [f.frame_id for f in again] == [f.frame_id for f in frames]
    assert [f.stamp_ns for f in again] == [f.stamp_ns for f in frames]
    for a, b in zip(frames, again, strict=True):
        np.testing.assert_array_equal(a.image, b.image)
        assert a.odom == b.odom
    other = _record(seed=6)
    assert any(not np.array_equal(a.image, b.image) for a, b in zip(frames, other, strict=True))


def test_a_route_shorter_than_the_stops_ends_the_recording() -> None:
    camera = Camera.default(80, 60)
    params = RecordParams(capture=CaptureParams(stop_spacing_m=0.5))
    out = list(record(Scene.from_world(_world()), camera, 10, np.random.default_rng(1), [(3.0, 2.3)], params))
    assert 0 < len(out) < 10 * _PER_STOP
    assert len(out) % _PER_STOP == 0


# --- record_to_file: the written session ------------------------------------------------------


@pytest.fixture(scope="module")
def recorded(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, list[Frame]]:
    path = tmp_path_factory.mktemp("rec") / "run.mcap"
    request = RecordRequest("aibo-arena", stops=2, seed=3)
    report = record_to_file(request, path)
    assert report.output == path
    assert report.frames == 2 * _PER_STOP
    assert report.stops == 2
    scene = Scene.from_world(load_world("aibo-arena"))
    expected = list(record(scene, Camera.default(), 2, np.random.default_rng(3), None, RecordParams()))
    return path, expected


def test_the_session_reads_back_with_its_ground_truth(recorded: tuple[Path, list[Frame]]) -> None:
    path, expected = recorded
    session = open_session(path)
    info = session.info()
    assert info.has_ground_truth
    assert info.has_odometry
    assert info.has_head_angles
    assert info.has_calibration
    back = list(session.frames())
    assert len(back) == len(expected) == 2 * _PER_STOP
    for got, want in zip(back, expected, strict=True):
        assert got.frame_id == want.frame_id
        assert got.stamp_ns == want.stamp_ns
        assert got.truth is not None
        assert want.truth is not None
        assert got.truth.floor_mask is not None
        np.testing.assert_array_equal(got.truth.floor_mask, want.truth.floor_mask)
        assert got.truth.ranges is not None
        assert want.truth.ranges is not None
        np.testing.assert_allclose(got.truth.ranges.ranges_m, want.truth.ranges.ranges_m, rtol=1e-6)
        assert got.truth.pose is not None
        assert want.truth.pose is not None
        assert got.truth.pose.x_m == pytest.approx(want.truth.pose.x_m, abs=1e-9)
        assert got.head is not None
        assert want.head is not None
        assert got.head.pan_rad == pytest.approx(want.head.pan_rad, abs=1e-9)
        assert got.odom is not None
        assert got.image.shape == want.image.shape
        # JPEG at quality 90: close to what was rendered, not equal
        assert np.mean(np.abs(got.image.astype(np.int16) - want.image.astype(np.int16))) < 6.0


def test_rosbags_opens_the_session(recorded: tuple[Path, list[Frame]]) -> None:
    path, _expected = recorded
    with AnyReader([path], default_typestore=get_typestore(Stores.ROS2_HUMBLE)) as reader:
        topics = reader.topics
        for name in ("/ground_truth/floor_mask", "/ground_truth/range", "/ground_truth/pose",
                     "/camera/image/compressed", "/odom"):  # fmt: skip
            assert name in topics, sorted(topics)
            assert topics[name].msgcount == 2 * _PER_STOP
        scans = [c for c in reader.connections if c.topic == "/ground_truth/range"]
        _conn, _stamp, raw = next(reader.messages(connections=scans))
        scan = reader.deserialize(raw, scans[0].msgtype)
        assert len(scan.ranges) == 320


def test_zero_stops_is_refused(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="--steps"):
        record_to_file(RecordRequest("aibo-arena", stops=0), tmp_path / "r.mcap")
    assert not (tmp_path / "r.mcap").exists()
