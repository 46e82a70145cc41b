"""Top-down pictures of a world: walls, obstacles, floors, the station, trajectories, fields of view."""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.session import Pose2D
from imgnav.sim.geometry import station_obstacle
from imgnav.sim.world import Color, Point2, World

_MARGIN_PX = 40


@dataclass(frozen=True, slots=True)
class CellLayer:
    """Floor cells to paint (a coverage grid, say).

    Attributes:
        centres_xy: (N, 2) world-frame cell centres, metres.
        cell_m: the cell edge, metres.
        colors_bgr: (N, 3) uint8 colour of each cell.
    """

    centres_xy: NDArray[np.float64]
    cell_m: float
    colors_bgr: NDArray[np.uint8]


@dataclass(frozen=True, slots=True)
class MapLayers:
    """What to draw over the world.

    Attributes:
        truth: true trajectory (blue).
        odometry: odometry trajectory (red), drifting away from the truth.
        robot: the robot's pose to mark, with ``pan_rad`` and ``hfov_rad`` for its field of view.
        cells: floor cells painted over the floor, under the obstacles and walls.
        legend: extra (label, BGR colour) entries for the legend (what ``cells``' colours mean).
        bumps: where the bump sensor stopped a motion (true poses), each a black-edged cross.
    """

    truth: Sequence[Pose2D] = ()
    odometry: Sequence[Pose2D] = ()
    robot: Pose2D | None = None
    pan_rad: float = 0.0
    hfov_rad: float = math.radians(50.0)
    cells: CellLayer | None = None
    legend: Sequence[tuple[str, tuple[int, int, int]]] = ()
    bumps: Sequence[Pose2D] = ()


BUMP_BGR = (0, 0, 255)
def _bgr(color: Color, gain: float = 1.0) -> tuple[int, int, int]:
    r, g, b = (min(255, int(255 * c * gain)) for c in color)
    return (b, g, r)


class _Canvas:
    def __init__(self, world: World, px_per_m: float) -> None:
        x0, y0, x1, y1 = world.bounds()
        self.x0, self.y1, self.scale = x0, y1, px_per_m
        w = int((x1 - x0) * px_per_m) + 2 * _MARGIN_PX
        h = int((y1 - y0) * px_per_m) + 2 * _MARGIN_PX + 30
        self.img = np.full((h, w, 3), 255, dtype=np.uint8)

    def px(self, p: Point2) -> tuple[int, int]:
        return (round(_MARGIN_PX + (p[0] - self.x0) * self.scale),
                round(_MARGIN_PX + 30 + (self.y1 - p[1]) * self.scale))  # fmt: skip

    def poly(self, points: Sequence[Point2]) -> NDArray[np.int32]:
        return np.array([self.px(p) for p in points], dtype=np.int32)


def draw_map(world: World, layers: MapLayers | None = None, px_per_m: float = 60.0) -> NDArray[np.uint8]:
    """Draw the world from above (north up) with optional trajectories and a robot.

    Returns:
        (H, W, 3) uint8 BGR picture.
    """
    layers = layers or MapLayers()
    cv = _Canvas(world, px_per_m)
    outline = [w.points for w in world.walls]
    cv2.fillPoly(cv.img, [cv.poly(p) for p in outline], _bgr(world.floor.color, 1.3))
    for region in world.floor_regions:
        cv2.fillPoly(cv.img, [cv.poly(region.polygon)], _bgr(region.material.color, 1.3))
    if layers.cells is not None:
        _cells(cv, layers.cells)
    for ob in world.obstacles:
        cv2.fillPoly(cv.img, [cv.poly(ob.polygon)], _bgr(ob.material.color, 0.8))
        cv2.polylines(cv.img, [cv.poly(ob.polygon)], True, (40, 40, 40), 1, cv2.LINE_AA)
    station = station_obstacle(world)
    if station is not None and world.station is not None:
        cv2.fillPoly(cv.img, [cv.poly(station.polygon)], (0, 200, 255))
        st = world.station
        tip = (st.position[0] + 0.5 * math.cos(st.yaw_rad), st.position[1] + 0.5 * math.sin(st.yaw_rad))
        cv2.arrowedLine(cv.img, cv.px(st.position), cv.px(tip), (0, 120, 200), 2, cv2.LINE_AA, tipLength=0.3)
    for w in world.walls:
        cv2.polylines(cv.img, [cv.poly(w.points)], False, (30, 30, 30), 3, cv2.LINE_AA)
    for light in world.lights:
        cv2.circle(cv.img, cv.px(light.position[:2]), 4, (0, 220, 255), -1, cv2.LINE_AA)
    _trajectory(cv, layers.odometry, (40, 40, 220))
    _trajectory(cv, layers.truth, (200, 90, 20))
    if layers.robot is not None:
        _robot(cv, layers.robot, layers.pan_rad, layers.hfov_rad)
    for bump in layers.bumps:
        _cross(cv, bump)
    _legend(cv, world, layers)
    return cv.img


def _cells(cv: _Canvas, cells: CellLayer) -> None:
    """Each cell as a filled square, half blended with the floor under it."""
    paint = cv.img.copy()
    half = cells.cell_m / 2.0
    for (x, y), color in zip(cells.centres_xy, cells.colors_bgr, strict=True):
        cv2.rectangle(paint, cv.px((x - half, y + half)), cv.px((x + half, y - half)), tuple(int(c) for c in color), -1)
    cv2.addWeighted(paint, 0.6, cv.img, 0.4, 0.0, dst=cv.img)


def _trajectory(cv: _Canvas, poses: Sequence[Pose2D], color: tuple[int, int, int]) -> None:
    if len(poses) >= 2:
        pts = cv.poly([(p.x_m, p.y_m) for p in poses])
        cv2.polylines(cv.img, [pts], False, color, 2, cv2.LINE_AA)
    for p in poses:
        cv2.circle(cv.img, cv.px((p.x_m, p.y_m)), 2, color, -1, cv2.LINE_AA)


def _cross(cv: _Canvas, pose: Pose2D) -> None:
    """A bump: a cross over the body's front edge (radius 0.2 m ahead of the centre)."""
    x, y = cv.px((pose.x_m + 0.2 * math.cos(pose.yaw_rad), pose.y_m + 0.2 * math.sin(pose.yaw_rad)))
    for width, color in ((5, (0, 0, 0)), (2, BUMP_BGR)):
        cv2.line(cv.img, (x - 7, y - 7), (x + 7, y + 7), color, width, cv2.LINE_AA)
        cv2.line(cv.img, (x - 7, y + 7), (x + 7, y - 7), color, width, cv2.LINE_AA)


def _robot(cv: _Canvas, pose: Pose2D, pan_rad: float, hfov_rad: float) -> None:
    centre = cv.px((pose.x_m, pose.y_m))
    heading = pose.yaw_rad + pan_rad
    for side in (-1.0, 1.0):
        a = heading + side * hfov_rad / 2.0
        edge = (pose.x_m + 2.0 * math.cos(a), pose.y_m + 2.0 * math.sin(a))
        cv2.line(cv.img, centre, cv.px(edge), (0, 160, 0), 1, cv2.LINE_AA)
    cv2.circle(cv.img, centre, int(0.2 * cv.scale), (0, 140, 0), 2, cv2.LINE_AA)
    nose = (pose.x_m + 0.3 * math.cos(pose.yaw_rad), pose.y_m + 0.3 * math.sin(pose.yaw_rad))
    cv2.line(cv.img, centre, cv.px(nose), (0, 140, 0), 2, cv2.LINE_AA)


def _legend(cv: _Canvas, world: World, layers: MapLayers) -> None:
    x0, y0, x1, y1 = world.bounds()
    title = f"{world.name}: {x1 - x0:.1f} m x {y1 - y0:.1f} m"
    cv2.putText(cv.img, title, (_MARGIN_PX, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (0, 0, 0), 1, cv2.LINE_AA)
    bar = (x0, y0 - 0.4)
    cv2.line(cv.img, cv.px(bar), cv.px((bar[0] + 1.0, bar[1])), (0, 0, 0), 2)
    cv2.putText(cv.img, "1 m", cv.px((bar[0] + 1.1, bar[1] - 0.05)), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (0, 0, 0), 1)
    x = cv.img.shape[1] - 260
    for i, (label, color, shown) in enumerate(
        (("true path", (200, 90, 20), layers.truth), ("odometry", (40, 40, 220), layers.odometry))
    ):
        if shown:
            cv2.line(cv.img, (x + 130 * i, 18), (x + 130 * i + 20, 18), color, 2)
            cv2.putText(cv.img, label, (x + 130 * i + 25, 22), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1)
    x = _MARGIN_PX
    for label, color in layers.legend:  # one row under the title
        cv2.rectangle(cv.img, (x, 36), (x + 12, 48), color, -1)
        cv2.putText(cv.img, label, (x + 17, 47), cv2.FONT_HERSHEY_SIMPLEX, 0.45, (0, 0, 0), 1, cv2.LINE_AA)
        x += 30 + 9 * len(label)
