"""The floor an exploration is scored on: a world's free floor as grid cells, and the part a robot can reach.

This module holds the coverage grid: the world's free floor rasterised on a grid (cells inside the
closed wall outlines, :func:`closed_outlines`, outside every obstacle and the station;
:func:`free_floor_grid`), the cells a round robot's body can reach from the world's start
(:func:`reachable_cells`), and the two together as the :class:`CoverageFloor` a run's seen cells are
counted on (:func:`coverage_floor`). What a view sees of it, and the scores, are in
:mod:`imgnav.evaluation.explore`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import InputError
from imgnav.robot import RobotModel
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


__all__ = ["DEFAULT_CELL_M", "ROBOT_RADIUS_M", "CoverageFloor", "FloorGrid", "Point", "closed_outlines",
           "coverage_floor", "free_floor_grid", "reachable_cells"]  # fmt: skip
