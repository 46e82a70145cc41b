"""Homing success in the simulator ([M07] IV, Fig. 8): random starts, [M07] III-C homing, distance to the station.

The metric ("within 0.3 m of the station"): the *gap* is the planar distance from the robot's
centre (true pose) to the centre of the station's front face (the marked one), minus the robot's
body radius; 0 means the body touches the face centre. A run succeeds when ``gap <= 0.3 m``.
Each start is an independent trial: it homes on a fresh copy of the map's weights.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from imgnav.control.home import home
from imgnav.errors import InputError
from imgnav.graph.model import MapGraph
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session.model import Pose2D
from imgnav.sim.geometry import distance_to_faces, inside_polygon, station_obstacle
from imgnav.sim.robot import RobotParams
from imgnav.sim.scene import Scene
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.station_marker import marker_from_station
from imgnav.sim.world import Station, World

SUCCESS_GAP_M = 0.30  # "within 0.3 m of the station"
START_TRIES = 10_000  # rejection-sampling budget for collision-free starts


@dataclass(frozen=True, slots=True)
class HomeTrial:
    """One start: where it began and ended, and how."""

    start: Pose2D
    final: Pose2D
    gap_m: float  # robot centre to the station's front-face centre, minus the body radius
    success: bool
    route: tuple[int, ...]
    reached_station_node: bool
    docked: bool
    reason: str
    travelled_m: float
    collisions: int


@dataclass(frozen=True, slots=True)
class HomeEval:
    """All trials and their summary."""

    world: str
    trials: tuple[HomeTrial, ...]

    @property
    def success_rate(self) -> float:
        return sum(t.success for t in self.trials) / len(self.trials) if self.trials else 0.0

    @property
    def median_gap_m(self) -> float:
        return float(np.median([t.gap_m for t in self.trials])) if self.trials else math.nan


def front_face_centre(station: Station) -> tuple[float, float]:
    """The centre of the station's marked face, world frame (its outward normal is the station's yaw)."""
    half = station.size_m / 2.0
    x, y = station.position
    return x + half * math.cos(station.yaw_rad), y + half * math.sin(station.yaw_rad)


def station_gap_m(pose: Pose2D, station: Station, radius_m: float) -> float:
    """Robot centre to the front-face centre, minus the body radius (the documented metric)."""
    fx, fy = front_face_centre(station)
    return math.hypot(pose.x_m - fx, pose.y_m - fy) - radius_m


def sample_starts(world: World, region: tuple[float, float, float, float], count: int, rng: np.random.Generator,
                  robot: RobotParams | None = None) -> list[Pose2D]:  # fmt: skip
    """``count`` collision-free poses, uniform in the box ``(x0, y0, x1, y1)``, heading uniform.

    Raises:
        InputError: the region has too little free space.
    """
    rp = robot or RobotParams()
    scene = Scene.from_world(world)
    station = station_obstacle(world)
    solids = [*world.obstacles, *([station] if station is not None else [])]
    x0, y0, x1, y1 = region
    out: list[Pose2D] = []
    for _ in range(START_TRIES):
        if len(out) == count:
            return out
        p = np.array([[rng.uniform(x0, x1), rng.uniform(y0, y1)]])
        if distance_to_faces(scene.faces, p)[0] <= rp.body.radius_m + rp.safety_margin_m:
            continue
        if any(bool(inside_polygon(p, ob.polygon)[0]) for ob in solids):
            continue
        out.append(Pose2D(float(p[0, 0]), float(p[0, 1]), float(rng.uniform(-math.pi, math.pi))))
    msg = f"only {len(out)} of {count} collision-free starts found in {region}; widen the region"
    raise InputError(msg)


def evaluate_homing(world: World, graph: MapGraph, localiser: Localiser, starts: list[Pose2D], params: Params,
                    seed: int = 0, body: RobotModel | None = None) -> HomeEval:  # fmt: skip
    """Home from each start with a :class:`SimRobot` and score the true final pose.

    Raises:
        InputError: the world has no charging station.
    """
    if world.station is None:
        msg = f"world {world.name!r} has no [station]; homing needs one"
        raise InputError(msg)
    marker = marker_from_station(world.station)
    trials = []
    for i, start in enumerate(starts):
        robot = SimRobot(world, start=start, seed=seed * 1000 + i, model=body)
        result = home(robot, graph, localiser, marker, params, robot.model)
        gap = station_gap_m(robot.true_pose, world.station, robot.params.body.radius_m)
        trials.append(HomeTrial(start, robot.true_pose, gap, gap <= SUCCESS_GAP_M, result.route,
                                result.reached_station_node, result.docked, result.reason, robot.travelled_m,
                                robot.collisions))  # fmt: skip
    return HomeEval(world.name, tuple(trials))


__all__ = ["SUCCESS_GAP_M", "HomeEval", "HomeTrial", "evaluate_homing", "front_face_centre", "sample_starts",
           "station_gap_m"]  # fmt: skip
