"""Exploration scores against the simulator's ground truth: how much of the free floor was seen.

The world's free floor is rasterised on a grid (cells inside the closed wall outlines, outside
every obstacle and the station). A cell is *seen* when its centre, projected into a floor view
with the view's true pose, lands on a pixel of that view's ground-truth floor mask: the floor the
camera actually saw, with occlusion, at the same pinhole geometry as
:func:`imgnav.perception.horizon.floor_points_from_pixels` (camera centre above the robot's origin).

*Coverage* is the share of all free cells seen (the primary figure); *reachable coverage* the share
of the cells the robot's body can reach from the world's start (:func:`reachable_cells`), so a
strip narrower than the robot, which it can neither enter nor always see into, is not held
against the exploration. A run is scored from its :class:`ExploreResult`
(:func:`score_exploration`) or from its recorded frames (:func:`score_recording`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.control.explore import ExploreResult
from imgnav.errors import InputError
from imgnav.graph.build import StopAssembler
from imgnav.params import GraphParams
from imgnav.robot import RobotModel
from imgnav.session import Frame, Pose2D
from imgnav.sim.geometry import inside_polygon, station_obstacle
from imgnav.sim.world import World

DEFAULT_CELL_M = 0.05  # coverage grid resolution
ROBOT_RADIUS_M = RobotModel().radius_m  # the body that must fit to reach a cell (the default robot model's)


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


Point = tuple[float, float]


def closed_outlines(polylines: list[tuple[Point, ...]]) -> list[tuple[Point, ...]]:
    """The closed outlines among wall polylines, open ones chained end to end where their ends meet.

    A room whose walls differ in material is drawn as several polylines (the office's panelled south
    wall and the painted rest): chained, they bound its floor like one closed wall.
    """
    closed = [tuple(p) for p in polylines if len(p) >= 4 and p[0] == p[-1]]
    open_ = [list(p) for p in polylines if len(p) >= 2 and p[0] != p[-1]]
    while open_:
        chain = open_.pop()
        grown = True
        while grown and chain[0] != chain[-1]:
            grown = False
            for i, other in enumerate(open_):
                if other[0] == chain[-1] or other[-1] == chain[-1]:
                    chain += (other if other[0] == chain[-1] else other[::-1])[1:]
                    open_.pop(i)
                    grown = True
                    break
        if len(chain) >= 4 and chain[0] == chain[-1]:
            closed.append(tuple(chain))
    return closed


def _free_raster(world: World, cell_m: float) -> tuple[NDArray[np.bool_], NDArray[np.float64]]:
    """(H, W) bool raster of the free floor (row: y, column: x) and its (H * W, 2) cell centres, row-major."""
    if not (math.isfinite(cell_m) and cell_m > 0.0):
        msg = f"free_floor_grid: cell_m must be a positive number of metres, got {cell_m!r}"
        raise InputError(msg)
    outlines = closed_outlines([w.points for w in world.walls])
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
    return inside.reshape(len(ys), len(xs)), grid


def free_floor_grid(world: World, cell_m: float = DEFAULT_CELL_M) -> FloorGrid:
    """Cells inside the world's closed wall outlines and outside every obstacle (and the station).

    Args:
        world: the world; walls whose first and last points coincide are outlines.
        cell_m: grid step, metres.

    Returns:
        The free cells' centres (row-major: y, then x).

    Raises:
        InputError: ``cell_m`` is not positive, or the world has no closed wall outline.
    """
    free, grid = _free_raster(world, cell_m)
    return FloorGrid(grid[free.ravel()], cell_m)


def reachable_cells(world: World, robot_radius_m: float = ROBOT_RADIUS_M,
                    cell_m: float = DEFAULT_CELL_M) -> NDArray[np.bool_]:  # fmt: skip
    """(N,) bool over :func:`free_floor_grid`'s cells: the floor a round robot's body can cover.

    The configuration space is the free cells whose centre is at least ``robot_radius_m`` from
    every blocked cell (``cv2.distanceTransform`` of the free raster; a blocked cell's centre lies
    half a cell inside the obstacle, hence the half-cell correction; open wall polylines are drawn
    in as blocked). Its connected component (8-neighbour) holding ``world.start`` (or the
    configuration cell nearest it), dilated back by the radius (and half a cell, where the sampled
    component's true edge lies on average), is the reachable floor: a strip narrower than the
    robot, behind desks, is not in it.

    Args:
        world: the world.
        robot_radius_m: the body's footprint radius, metres.
        cell_m: grid step, metres.

    Raises:
        InputError: a bad ``cell_m`` or radius, or the world has no closed wall outline.
    """
    if not (math.isfinite(robot_radius_m) and robot_radius_m >= 0.0):
        msg = f"reachable_cells: robot_radius_m must be a non-negative number of metres, got {robot_radius_m!r}"
        raise InputError(msg)
    free, _grid = _free_raster(world, cell_m)
    blocked = np.pad(~free, 1, constant_values=True).astype(np.uint8)
    x0, y0, _x1, _y1 = world.bounds()
    for wall in world.walls:
        if wall.points[0] != wall.points[-1]:  # an open polyline has no area: draw it in
            px = [(round((x - x0) / cell_m + 0.5), round((y - y0) / cell_m + 0.5)) for x, y in wall.points]
            cv2.polylines(blocked, [np.array(px, dtype=np.int32)], isClosed=False, color=1, thickness=1)
    clearance_m = _distance_m(blocked.astype(bool), cell_m) - cell_m / 2.0
    config = (blocked == 0) & (clearance_m >= robot_radius_m)
    if not config.any():
        return np.zeros(int(free.sum()), dtype=bool)
    _n, labels = cv2.connectedComponents(config.astype(np.uint8), connectivity=8)
    rows, cols = np.nonzero(config)
    start_col, start_row = (world.start[0] - x0) / cell_m + 0.5, (world.start[1] - y0) / cell_m + 0.5
    nearest = int(np.argmin((cols - start_col) ** 2 + (rows - start_row) ** 2))
    component = labels == labels[rows[nearest], cols[nearest]]
    # the component's true edge lies between its outermost centres and the next ones: half a cell on average
    body = _distance_m(component, cell_m) <= robot_radius_m + cell_m / 2.0 + 1e-9
    reach: NDArray[np.bool_] = body[1:-1, 1:-1][free]
    return reach


def _distance_m(zero: NDArray[np.bool_], cell_m: float) -> NDArray[np.float64]:
    """Distance of every raster cell centre to the nearest ``zero`` cell centre, metres."""
    source = np.where(zero, 0, 255).astype(np.uint8)
    return cv2.distanceTransform(source, cv2.DIST_L2, cv2.DIST_MASK_PRECISE).astype(np.float64) * cell_m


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
class CoverageFloor:
    """The floor a run is scored on: the world's free cells, and which of them the robot can reach.

    Attributes:
        grid: the free cells (:func:`free_floor_grid`).
        reachable: (N,) bool, the cells :func:`reachable_cells` says the body can cover.
    """

    grid: FloorGrid
    reachable: NDArray[np.bool_]

    def coverage(self, seen: NDArray[np.bool_]) -> tuple[float, float]:
        """(share of all free cells, share of the reachable cells) that ``seen`` (N,) marks, 0..1."""
        everything = float(seen.mean()) if seen.size else 0.0
        n_reach = int(self.reachable.sum())
        return everything, (float((seen & self.reachable).sum()) / n_reach if n_reach else 0.0)


def coverage_floor(world: World, robot_radius_m: float = ROBOT_RADIUS_M,
                   cell_m: float = DEFAULT_CELL_M) -> CoverageFloor:  # fmt: skip
    """The free floor of ``world`` and its reachable part at ``cell_m`` (see :func:`reachable_cells`)."""
    return CoverageFloor(free_floor_grid(world, cell_m), reachable_cells(world, robot_radius_m, cell_m))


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


__all__ = ["ROBOT_RADIUS_M", "CoverageFloor", "ExploreScore", "FloorGrid", "RecordingScore", "coverage_floor",
           "coverage_of_frames", "free_floor_grid", "reachable_cells", "score_exploration", "score_recording",
           "seen_cells"]  # fmt: skip
