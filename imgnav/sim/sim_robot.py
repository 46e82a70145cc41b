"""The simulated robot in process: the simulator's motion, encoders and renderer behind :class:`imgnav.robot.Robot`."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from imgnav.robot import Motion, RobotModel
from imgnav.session import CameraCalibration, Frame, GroundTruth, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view, true_ranges
from imgnav.sim.robot import RobotParams, RobotState, move, point_head, spawn, turn
from imgnav.sim.scene import Scene
from imgnav.sim.world import World


class SimRobot:
    """The simulated robot in process: the simulator's motion, encoders and renderer behind :class:`Robot`.

    Ground truth (pose, floor mask, ranges) rides on every frame's ``truth`` for evaluation; a
    control loop must not read it.
    """

    def __init__(self, world: World, start: Pose2D | None = None, seed: int = 0, camera: Camera | None = None,
                 model: RobotModel | None = None, params: RobotParams | None = None,
                 effects: SensorEffects | None = None, speed_mps: float = 0.3, turn_rps: float = math.radians(60.0)
                 ) -> None:  # fmt: skip
        self.world = world
        self.scene = Scene.from_world(world)
        self.camera = camera or Camera.default()
        self.params = params or RobotParams()
        if model is not None:
            self.params = replace(self.params, body=model)
        self.effects = effects or SensorEffects()
        self.speed_mps, self.turn_rps = speed_mps, turn_rps
        self.rng = np.random.default_rng(seed)
        pose = start if start is not None else Pose2D(world.start[0], world.start[1], world.start[2])
        self.state: RobotState = spawn(pose, self.params, self.rng)
        self.clock_ns = 1_700_000_000_000_000_000
        self.collisions = 0  # bumps so far
        self.bumps: list[Pose2D] = []  # where they stopped the body (true poses), for evaluation
        self.frames = 0

    @property
    def calibration(self) -> CameraCalibration:
        return self.camera.calibration

    @property
    def model(self) -> RobotModel:
        """The robot model the simulated body is built from."""
        return self.params.body

    @property
    def travelled_m(self) -> float:
        return self.state.travelled_m

    @property
    def true_pose(self) -> Pose2D:
        """For evaluation only."""
        return self.state.pose

    def capture(self, pan_rad: float, tilt_rad: float) -> Frame:
        self.state = point_head(self.state, pan_rad, tilt_rad, self.params)
        view = render_view(self.scene, self.camera, self.state.pose, self.state.head, self.model.camera_height_m,
                           self.effects, self.rng)  # fmt: skip
        hfov = 2.0 * math.atan(self.calibration.width_px / 2.0 / self.calibration.fx)
        ranges = true_ranges(self.scene, self.state.pose, pan_rad, hfov, self.calibration.width_px)
        self.clock_ns += 100_000_000
        self.frames += 1
        truth = GroundTruth(pose=self.state.pose, floor_mask=view.floor_mask, ranges=ranges)
        return Frame(f"{self.frames:06d}", self.clock_ns, view.image, self.calibration, HeadAngles(pan_rad, tilt_rad),
                     self.state.odom, truth)  # fmt: skip

    def move(self, distance_m: float) -> Motion:
        self.state = move(self.state, distance_m, self.scene.faces, self.params, self.rng)
        self.clock_ns += round(abs(distance_m) / self.speed_mps * 1e9)
        if self.state.bumped:
            self.collisions += 1
            self.bumps.append(self.state.pose)
        return Motion(self.state.odom, self.state.bumped)

    def turn(self, angle_rad: float) -> Motion:
        self.state = turn(self.state, angle_rad, self.scene.faces, self.params, self.rng)
        self.clock_ns += round(abs(angle_rad) / self.turn_rps * 1e9)
        return Motion(self.state.odom, False)

    def odometry(self) -> Pose2D:
        return self.state.odom

    def stop(self) -> None:
        """The simulated robot moves only inside a command: nothing to stop between commands."""


__all__ = ["SimRobot"]
