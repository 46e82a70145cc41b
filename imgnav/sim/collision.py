"""Collisions of the simulated robot's disc with a world's faces, and the points a straight drive checks.

This module holds the collision geometry the robot body and the route executor share: the closed
outlines (obstacles and the station) among a world's faces (:func:`obstacle_polygons`), whether a
disc at each of some points touches a face or stands inside an obstacle (:func:`collides`), and the
positions along a straight drive at which the collision checks are made (:func:`path_points`).
Pure: faces and points come in, arrays go out.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from imgnav.session.model import Pose2D
from imgnav.sim.geometry import FaceKind, Faces, distance_to_faces, inside_polygon
from imgnav.sim.world import Point2


def obstacle_polygons(faces: Faces) -> list[tuple[Point2, ...]]:
    """The closed outlines (obstacles and the station) among ``faces``, one polygon each."""
    polygons: dict[tuple[int, int], list[Point2]] = {}
    for i in np.flatnonzero(faces.kind != FaceKind.WALL):
        key = (int(faces.kind[i]), int(faces.owner[i]))
        polygons.setdefault(key, []).append((float(faces.a[i, 0]), float(faces.a[i, 1])))
    return [tuple(points) for points in polygons.values()]


def collides(faces: Faces, points_xy: NDArray[np.float64], radius_m: float) -> NDArray[np.bool_]:
    """Whether a disc of ``radius_m`` centred at each point touches a face or stands in an obstacle.

    Args:
        faces: the world's faces.
        points_xy: (P, 2) float64 disc centres, metres.
        radius_m: disc radius, metres.

    Returns:
        (P,) bool, True where the disc collides.
    """
    pts = np.asarray(points_xy, dtype=np.float64).reshape(-1, 2)
    hit: NDArray[np.bool_] = distance_to_faces(faces, pts) < radius_m
    for polygon in obstacle_polygons(faces):
        hit |= inside_polygon(pts, polygon)
    return hit


def path_points(pose: Pose2D, distance_m: float, step_m: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    """Positions along a straight drive, every ``step_m`` and at its end (the start excluded).

    Returns:
        ``(along_m, points_xy)``: (N,) float64 signed distances from the start and (N, 2) float64
        positions, metres; empty when ``distance_m`` is 0.
    """
    n = math.ceil(abs(distance_m) / step_m)
    along_m = distance_m * np.arange(1, n + 1, dtype=np.float64) / n if n else np.zeros(0)
    heading = np.array([math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)])
    return along_m, np.array([pose.x_m, pose.y_m]) + along_m[:, None] * heading[None, :]


__all__ = ["collides", "obstacle_polygons", "path_points"]
