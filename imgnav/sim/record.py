"""Drive the simulated robot and photograph every stop, as the papers' robots did.

At each stop: floor-view images tilted down at the pans that cover the front ([S08] Fig. 3),
then a zero-tilt panorama of 8 x 45 deg ([S08] Sect. II-C), each with odometry, head angles,
calibration and ground truth (true pose, floor mask, true ranges).
"""

from __future__ import annotations

import math
from collections.abc import Iterator, Sequence
from dataclasses import dataclass, field

import numpy as np

from imgnav.params import CaptureParams, RandomWalkParams
from imgnav.session import Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view, true_ranges
from imgnav.sim.robot import RobotParams, RobotState, point_head, spawn
from imgnav.sim.route import CommandKind, execute, random_walk, route_commands
from imgnav.sim.scene import Scene
from imgnav.sim.world import Point2

START_NS = 1_700_000_000_000_000_000  # a fixed epoch: recordings are reproducible bit for bit


@dataclass(frozen=True, slots=True)
class RecordParams:
    """How a recording is made.

    Attributes:
        capture: what is photographed at each stop.
        walk: the [M07] random-walk policy (for ``waypoints=None``).
        robot: the robot model (camera height, floor and panorama pans, body, head limits) and encoder noise.
        effects: exposure, noise, blur, JPEG of the camera.
        capture_s: time one capture takes (head move and exposure).
        speed_mps: driving speed, for stamps.
    """

    capture: CaptureParams = field(default_factory=CaptureParams)
    walk: RandomWalkParams = field(default_factory=RandomWalkParams)
    robot: RobotParams = field(default_factory=RobotParams)
    effects: SensorEffects = field(default_factory=SensorEffects)
    capture_s: float = 0.1
    speed_mps: float = 0.3


@dataclass
class _Clock:
    t_ns: int = START_NS

    def advance(self, seconds: float) -> int:
        self.t_ns += round(seconds * 1e9)
        return self.t_ns


def _capture(
    scene: Scene, camera: Camera, state: RobotState, pans_tilt: tuple[Sequence[float], float],
    names: tuple[int, str], params: RecordParams, clock: _Clock, rng: np.random.Generator,
) -> Iterator[Frame]:  # fmt: skip
    pans, tilt = pans_tilt
    stop, label = names
    hfov = 2.0 * math.atan(camera.calibration.width_px / 2.0 / camera.calibration.fx)
    for k, pan in enumerate(pans):
        state = point_head(state, pan, tilt, params.robot)
        height_m = params.robot.body.camera_height_m
        view = render_view(scene, camera, state.pose, state.head, height_m, params.effects, rng)
        ranges = true_ranges(scene, state.pose, pan, hfov, camera.calibration.width_px)
        truth = GroundTruth(pose=state.pose, floor_mask=view.floor_mask, ranges=ranges)
        frame = Frame(f"{stop:04d}-{label}{k}", clock.advance(params.capture_s), view.image,
                      camera.calibration, HeadAngles(pan, tilt), state.odom, truth)  # fmt: skip
        yield frame


def _stops(
    scene: Scene, state: RobotState, waypoints: Sequence[Point2] | None, p: RecordParams, clock: _Clock,
    rng: np.random.Generator,
) -> Iterator[RobotState]:  # fmt: skip
    """The robot's state at each stop: the start, then after each random-walk command or route move."""
    yield state
    faces = scene.faces
    if waypoints:
        for cmd in route_commands(state.pose, waypoints, p.capture.stop_spacing_m):
            state = execute(state, cmd, faces, p.robot, rng)
            clock.advance(abs(cmd.amount) / (p.speed_mps if cmd.kind is CommandKind.MOVE else 1.0))
            if cmd.kind is CommandKind.MOVE:
                yield state
        return
    while True:
        cmd = random_walk(state, faces, p.walk, p.robot, rng)
        state = execute(state, cmd, faces, p.robot, rng)
        clock.advance(abs(cmd.amount) / (p.speed_mps if cmd.kind is CommandKind.MOVE else 1.0))
        yield state


def record(
    scene: Scene,
    camera: Camera,
    stops: int,
    rng: np.random.Generator,
    waypoints: Sequence[Point2] | None = None,
    params: RecordParams | None = None,
) -> Iterator[Frame]:
    """Yield the frames of a recording of ``stops`` stops, starting at the world's start pose.

    Args:
        scene: the prepared world.
        camera: the robot's camera.
        stops: number of stops photographed (the start counts); a route may end sooner.
        rng: all randomness (encoder noise, the random walk, pixel noise).
        waypoints: drive through these (stopping every ``capture.stop_spacing_m``), or None for
            [M07]'s random walk.
        params: recording parameters.
    """
    p = params or RecordParams()
    x, y, yaw = scene.world.start
    clock = _Clock()
    body = p.robot.body
    floor = (body.floor_pans_rad, body.floor_tilt_rad)
    pano = (body.panorama_pans_rad, 0.0)
    states = _stops(scene, spawn(Pose2D(x, y, yaw), p.robot, rng), waypoints, p, clock, rng)
    for stop, state in zip(range(stops), states, strict=False):
        for pans_tilt, label in ((floor, "floor"), (pano, "pano")):
            yield from _capture(scene, camera, state, pans_tilt, (stop, label), p, clock, rng)
