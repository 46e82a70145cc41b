"""Exploration scores against the simulator's ground truth: how much of the free floor was seen.

This module holds what a view sees and the scores. A cell of the free floor (the grid of
:mod:`imgnav.evaluation.explore_floor`, whose names are re-exported here) is *seen* when its centre,
projected into a floor view with the view's true pose, lands on a pixel of that view's ground-truth
floor mask (:func:`seen_cells`): the floor the camera actually saw, with occlusion, at the same
pinhole geometry as :func:`imgnav.perception.horizon.floor_points_from_pixels` (camera centre above
the robot's origin). *Coverage* is the share of all free cells seen (the primary figure); *reachable
coverage* the share of the cells the robot's body can reach from the world's start
(:func:`reachable_cells`), so a strip narrower than the robot, which it can neither enter nor always
see into, is not held against the exploration. A run is scored from its :class:`ExploreResult`
(:func:`score_exploration`) or from its recorded frames (:func:`score_recording`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from imgnav.control.explore import ExploreResult
from imgnav.errors import InputError
from imgnav.evaluation.explore_floor import (
    DEFAULT_CELL_M,
    ROBOT_RADIUS_M,
    CoverageFloor,
    FloorGrid,
    Point,
    closed_outlines,
    coverage_floor,
    free_floor_grid,
    reachable_cells,
)
from imgnav.graph.stops import StopAssembler
from imgnav.params import GraphParams
from imgnav.session import Frame, Pose2D
from imgnav.sim.world import World


def seen_cells(grid: FloorGrid, frame: Frame, camera_height_m: float) -> NDArray[np.bool_]:
    """(N,) bool: the free cells whose centre a floor view's true floor mask covers.

    The cell centre (forward X, left Y of the camera heading yaw + pan, h below the camera) goes
    to camera coordinates z = X cos b + h sin b, y = h cos b - X sin b, x = -Y (tilt b down +),
    then through the intrinsics (distortion ignored: the simulator's camera has none).

    Raises:
        InputError: the frame has no ground-truth pose, floor mask, head angles or calibration.
    """
    truth, head, calib = frame.truth, frame.head, frame.calibration
    if truth is None or truth.pose is None or truth.floor_mask is None or head is None or calib is None:
        msg = f"frame {frame.frame_id}: coverage needs the simulator's true pose and floor mask, head and calibration"
        raise InputError(msg)
    pose, beta, h = truth.pose, head.tilt_rad, camera_height_m
    psi = pose.yaw_rad + head.pan_rad
    dx, dy = grid.centres_xy[:, 0] - pose.x_m, grid.centres_xy[:, 1] - pose.y_m
    forward, left = dx * math.cos(psi) + dy * math.sin(psi), -dx * math.sin(psi) + dy * math.cos(psi)
    z = forward * math.cos(beta) + h * math.sin(beta)
    ahead = z > 1e-6
    z = np.where(ahead, z, 1.0)
    col = np.rint(calib.fx * (-left) / z + calib.cx)
    row = np.rint(calib.fy * (h * math.cos(beta) - forward * math.sin(beta)) / z + calib.cy)
    mask = truth.floor_mask
    inside = ahead & (col >= 0) & (col < mask.shape[1]) & (row >= 0) & (row < mask.shape[0])
    seen = np.zeros(len(z), dtype=bool)
    seen[inside] = mask[row[inside].astype(np.int64), col[inside].astype(np.int64)]
    return seen


@dataclass(frozen=True, slots=True)
class ExploreScore:
    """How one exploration did.

    Attributes:
        coverage: share of the free floor seen in some floor view, 0..1 (the primary figure).
        coverage_reachable: share of the floor the robot's body can reach that was seen, 0..1.
        coverage_per_stop: (S,) coverage after each stop.
        travelled_m: true distance driven.
        nodes: map nodes (for a recording: its panoramas).
        collisions: bumps.
        metres_to_target: distance driven when coverage first reached ``target``; inf if never.
        target: the coverage that ``metres_to_target`` refers to.
        seen: (N,) bool, the floor cells seen (of the :class:`CoverageFloor` scored on), for pictures.
        path: the true pose at each stop, in order.
        bumps: the true poses where the bump sensor stopped a motion (a simulated run's), for pictures.
    """

    coverage: float
    coverage_reachable: float
    coverage_per_stop: tuple[float, ...]
    travelled_m: float
    nodes: int
    collisions: int
    metres_to_target: float
    target: float
    seen: NDArray[np.bool_] = field(default_factory=lambda: np.zeros(0, dtype=bool), compare=False, repr=False)
    path: tuple[Pose2D, ...] = field(default=(), compare=False, repr=False)
    bumps: tuple[Pose2D, ...] = field(default=(), compare=False, repr=False)


def score_exploration(result: ExploreResult, world: World, camera_height_m: float, target: float = 0.95,
                      cell_m: float = DEFAULT_CELL_M, robot_radius_m: float = ROBOT_RADIUS_M,
                      floor: CoverageFloor | None = None) -> ExploreScore:  # fmt: skip
    """Coverage (after each stop and at the end), distance, nodes and collisions of a run.

    Args:
        result: the run, its floor views carrying ground truth.
        world: the world it ran in.
        camera_height_m: h of the robot's camera, metres.
        target: coverage for ``metres_to_target``.
        cell_m: coverage grid step, metres.
        robot_radius_m: the body's radius, for the reachable floor.
        floor: the floor to score on, when the caller has it (else built from the three above).
    """
    floor = floor or coverage_floor(world, robot_radius_m, cell_m)
    seen = np.zeros(len(floor.grid.centres_xy), dtype=bool)
    per_stop, metres = [], math.inf
    path: list[Pose2D] = []
    for stop in result.stops:
        for frame in (*stop.looks, *stop.observation.floor_views):  # a drive check's views too: the robot saw it
            seen |= seen_cells(floor.grid, frame, camera_height_m)
        path += [v.truth.pose for v in stop.observation.floor_views[:1] if v.truth is not None and v.truth.pose]
        per_stop.append(float(seen.mean()) if seen.size else 0.0)
        if per_stop[-1] >= target and math.isinf(metres):
            metres = stop.travelled_m
    coverage, reachable = floor.coverage(seen)
    return ExploreScore(coverage, reachable, tuple(per_stop), result.travelled_m,
                        len(result.graph.nodes), result.collisions, metres, target, seen, tuple(path))  # fmt: skip


@dataclass(frozen=True, slots=True)
class RecordingScore:
    """An exploration scored from its recorded frames.

    Attributes:
        score: coverage, distance (the sum of the true pose steps between consecutive frames, so
            a bump and its back-off between two frames count as their net step), stops as
            ``nodes``, collisions.
        frames: frames read.
        floor_views: frames tilted down (head tilt above ``panorama_max_tilt_rad``) that were scored.
        stops: panoramas, grouped as ``graph build`` groups them (:class:`StopAssembler`).
    """

    score: ExploreScore
    frames: int
    floor_views: int
    stops: int


def score_recording(frames: Iterable[Frame], floor: CoverageFloor, camera_height_m: float, collisions: int,
                    graph: GraphParams | None = None, target: float = 0.95) -> RecordingScore:  # fmt: skip
    """Score a recorded exploration, streaming its frames once (images are not kept).

    Coverage is the share of ``floor`` seen in the floor views' true floor masks, as
    :func:`score_exploration` counts it; coverage after each stop is taken when the stop's
    panorama begins (its floor views come before it).

    Args:
        frames: the run's frames in capture order, with ground truth (pose, floor mask).
        floor: the world's floor (:func:`coverage_floor`).
        camera_height_m: h of the robot's camera, metres.
        collisions: bumps counted from the run's commands.
        graph: ``panorama_max_tilt_rad`` and the stop grouping (default: :class:`GraphParams`).
        target: coverage for ``metres_to_target``.

    Raises:
        InputError: a floor view without ground truth, or no floor view at all.
    """
    gp = graph or GraphParams()
    assembler, started = StopAssembler(gp), False
    seen = np.zeros(len(floor.grid.centres_xy), dtype=bool)
    n_frames, n_floor, stops, travelled, metres = 0, 0, 0, 0.0, math.inf
    per_stop: list[float] = []
    path: list[Pose2D] = []
    last: tuple[float, float] | None = None
    for frame in frames:
        n_frames += 1
        pose = frame.truth.pose if frame.truth is not None else None
        if pose is not None:
            travelled += math.hypot(pose.x_m - last[0], pose.y_m - last[1]) if last is not None else 0.0
            last = (pose.x_m, pose.y_m)
        tilt = frame.head.tilt_rad if frame.head is not None else 0.0
        if tilt > gp.panorama_max_tilt_rad:
            seen |= seen_cells(floor.grid, frame, camera_height_m)
            n_floor += 1
        elif assembler.push(frame) is not None or not started:  # a new panorama begins
            started, stops = True, stops + 1
            path += [pose] if pose is not None else []
            per_stop.append(float(seen.mean()) if seen.size else 0.0)
            metres = travelled if per_stop[-1] >= target and math.isinf(metres) else metres
    if n_floor == 0:
        msg = f"no floor views (head tilt above {math.degrees(gp.panorama_max_tilt_rad):.0f} deg) in {n_frames} frames"
        raise InputError(msg)
    coverage, reachable = floor.coverage(seen)
    score = ExploreScore(coverage, reachable, tuple(per_stop), travelled, stops, collisions, metres, target, seen,
                         tuple(path))  # fmt: skip
    return RecordingScore(score, n_frames, n_floor, stops)


def coverage_of_frames(frames: Sequence[Frame], world: World, camera_height_m: float,
                       cell_m: float = DEFAULT_CELL_M) -> float:  # fmt: skip
    """Share of ``world``'s free floor seen in any of ``frames`` (floor views with ground truth)."""
    grid = free_floor_grid(world, cell_m)
    seen = np.zeros(len(grid.centres_xy), dtype=bool)
    for frame in frames:
        seen |= seen_cells(grid, frame, camera_height_m)
    return float(seen.mean()) if seen.size else 0.0


__all__ = ["DEFAULT_CELL_M", "ROBOT_RADIUS_M", "CoverageFloor", "ExploreScore", "FloorGrid", "Point", "RecordingScore",
           "closed_outlines", "coverage_floor", "coverage_of_frames", "free_floor_grid", "reachable_cells",
           "score_exploration", "score_recording", "seen_cells"]  # fmt: skip
