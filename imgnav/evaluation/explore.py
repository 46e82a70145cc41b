"""Exploration scores against the simulator's ground truth: how much of the free floor was seen.

The world's free floor is rasterised on a grid (cells inside the closed wall outlines, outside
every obstacle and the station). A cell is *seen* when its centre, projected into a floor view
with the view's true pose, lands on a pixel of that view's ground-truth floor mask: the floor the
camera actually saw, with occlusion, at the same pinhole geometry as
:func:`imgnav.perception.horizon.floor_points_from_pixels` (camera centre above the robot's origin).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.control.explore import ExploreResult
from imgnav.errors import InputError
from imgnav.session import Frame
from imgnav.sim.geometry import inside_polygon, station_obstacle
from imgnav.sim.world import World

DEFAULT_CELL_M = 0.05  # coverage grid resolution


@dataclass(frozen=True, slots=True)
class FloorGrid:
    """The free floor of a world as grid cell centres.

    Attributes:
        centres_xy: (N, 2) float64 world-frame centres of the free cells, metres.
        cell_m: the cell edge, metres.
    """

    centres_xy: NDArray[np.float64]
    cell_m: float

    @property
    def area_m2(self) -> float:
        return float(len(self.centres_xy)) * self.cell_m**2


def free_floor_grid(world: World, cell_m: float = DEFAULT_CELL_M) -> FloorGrid:
    """Cells inside the world's closed wall outlines and outside every obstacle (and the station).

    Args:
        world: the world; walls whose first and last points coincide are outlines.
        cell_m: grid step, metres.

    Returns:
        The free cells' centres.

    Raises:
        InputError: ``cell_m`` is not positive, or the world has no closed wall outline.
    """
    if not (math.isfinite(cell_m) and cell_m > 0.0):
        msg = f"free_floor_grid: cell_m must be a positive number of metres, got {cell_m!r}"
        raise InputError(msg)
    outlines = [w.points for w in world.walls if len(w.points) >= 4 and w.points[0] == w.points[-1]]
    if not outlines:
        msg = f"world '{world.name}' has no closed wall outline; coverage needs a bounded floor"
        raise InputError(msg)
    x0, y0, x1, y1 = world.bounds()
    xs = np.arange(x0 + cell_m / 2.0, x1, cell_m)
    ys = np.arange(y0 + cell_m / 2.0, y1, cell_m)
    grid = np.stack(np.meshgrid(xs, ys), axis=-1).reshape(-1, 2)
    inside = np.zeros(len(grid), dtype=bool)
    for outline in outlines:
        inside |= inside_polygon(grid, outline[:-1])
    station = station_obstacle(world)
    for polygon in [o.polygon for o in world.obstacles] + ([station.polygon] if station is not None else []):
        inside &= ~inside_polygon(grid, polygon)
    return FloorGrid(grid[inside], cell_m)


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
        coverage: share of the free floor seen in some floor view, 0..1.
        coverage_per_stop: (S,) coverage after each stop.
        travelled_m: true distance driven.
        nodes: map nodes.
        collisions: bumps.
        metres_to_target: distance driven when coverage first reached ``target``; inf if never.
        target: the coverage that ``metres_to_target`` refers to.
    """

    coverage: float
    coverage_per_stop: tuple[float, ...]
    travelled_m: float
    nodes: int
    collisions: int
    metres_to_target: float
    target: float


def score_exploration(result: ExploreResult, world: World, camera_height_m: float,
                      target: float = 0.95, cell_m: float = DEFAULT_CELL_M) -> ExploreScore:  # fmt: skip
    """Coverage (after each stop and at the end), distance, nodes and collisions of a run.

    Args:
        result: the run, its floor views carrying ground truth.
        world: the world it ran in.
        camera_height_m: h of the robot's camera, metres.
        target: coverage for ``metres_to_target``.
        cell_m: coverage grid step, metres.
    """
    grid = free_floor_grid(world, cell_m)
    seen = np.zeros(len(grid.centres_xy), dtype=bool)
    per_stop, metres = [], math.inf
    for stop in result.stops:
        for frame in stop.observation.floor_views:
            seen |= seen_cells(grid, frame, camera_height_m)
        per_stop.append(float(seen.mean()) if seen.size else 0.0)
        if per_stop[-1] >= target and math.isinf(metres):
            metres = stop.travelled_m
    coverage = per_stop[-1] if per_stop else 0.0
    return ExploreScore(coverage, tuple(per_stop), result.travelled_m, len(result.graph.nodes), result.collisions,
                        metres, target)  # fmt: skip


def coverage_of_frames(frames: Sequence[Frame], world: World, camera_height_m: float,
                       cell_m: float = DEFAULT_CELL_M) -> float:  # fmt: skip
    """Share of ``world``'s free floor seen in any of ``frames`` (floor views with ground truth)."""
    grid = free_floor_grid(world, cell_m)
    seen = np.zeros(len(grid.centres_xy), dtype=bool)
    for frame in frames:
        seen |= seen_cells(grid, frame, camera_height_m)
    return float(seen.mean()) if seen.size else 0.0


__all__ = ["FloorGrid", "ExploreScore", "coverage_of_frames", "free_floor_grid", "score_exploration", "seen_cells"]
