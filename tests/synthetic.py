"""Generated test data: small sessions with known content (no committed binaries)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from imgnav.adapters.mcap import ImageFormat, SessionWriter
from imgnav.perception.floor import FloorModel
from imgnav.session import CameraCalibration, Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.sim.world import Material, MaterialKind, Obstacle, Wall, World

SHARED_DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data"


def make_frames(n: int = 12, width: int = 64, height: int = 48, seed: int = 0) -> list[Frame]:
    """Textured frames along a known trajectory, with calibration, head angles and truth."""
    rng = np.random.default_rng(seed)
    calib = CameraCalibration(
        width,
        height,
        np.array([[60.0, 0.0, 31.5], [0.0, 61.0, 23.5], [0.0, 0.0, 1.0]]),
        np.array([-0.1, 0.01, 0.001, -0.002, 0.0]),
    )
    frames = []
    for i in range(n):
        image = rng.integers(0, 256, (height, width, 3), dtype=np.uint8)
        odom = Pose2D(0.1 * i, 0.02 * i, math.remainder(0.3 * i, 2 * math.pi))
        frames.append(
            Frame(
                frame_id=f"img_{i:04d}",
                stamp_ns=1_700_000_000_000_000_000 + i * 100_000_000,
                image=image,
                calibration=calib,
                head=HeadAngles(math.radians(-90 + 45 * (i % 5)), math.radians(30.0 if i % 2 else 0.0)),
                odom=odom,
                truth=GroundTruth(pose=Pose2D(odom.x_m + 0.01, odom.y_m, odom.yaw_rad)),
            )
        )
    return frames


def write_session(path: Path, frames: list[Frame], chunk_size_bytes: int = 1024 * 1024) -> Path:
    with SessionWriter(path, image_format=ImageFormat.PNG, chunk_size_bytes=chunk_size_bytes) as writer:
        for frame in frames:
            writer.write_frame(frame)
    return path


def shared(*parts: str) -> Path:
    """A path under ../shared/data; the test skips when it is absent (a user's fresh clone)."""
    path = SHARED_DATA.joinpath(*parts)
    if not path.exists():
        pytest.skip(f"{path} not present")
    return path


PAINT = Material(MaterialKind.PAINT, (0.8, 0.8, 0.8))


def box_world(*obstacles: Obstacle, walls: bool = True, size_m: float = 4.0) -> World:
    """A square room of painted walls (or no walls) with a tiled floor and the given obstacles."""
    s = size_m
    box = (Wall(points=((0, 0), (s, 0), (s, s), (0, s), (0, 0)), material=PAINT),) if walls else ()
    return World(
        name="box",
        walls=box,
        floor=Material(MaterialKind.TILES, (0.6, 0.6, 0.6)),
        ceiling=Material(MaterialKind.CEILING, (0.9, 0.9, 0.9)),
        obstacles=obstacles,
    )


def carried_floor_model(world: str, start: Pose2D, views: int = 4) -> FloorModel:
    """A floor model as an explorer carries it: ``views`` floor views (30 deg tilt) of open floor, 0.25 m apart
    from ``start`` in a built-in world."""
    from imgnav.adapters.world_files import load_world
    from imgnav.perception.floor import segment_floor
    from imgnav.sim.sim_robot import SimRobot

    robot = SimRobot(load_world(world), start=start, seed=0)
    model = None
    for _ in range(views):
        model = segment_floor(robot.capture(0.0, math.radians(30.0)).image, model).model
        robot.move(0.25)
    assert model is not None
    return model

