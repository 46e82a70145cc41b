"""Vertical faces of a world as flat arrays, for ray casting and collision tests."""

from __future__ import annotations

import itertools
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from imgnav.sim.world import Material, MaterialKind, Obstacle, Point2, World


class FaceKind(IntEnum):
    WALL = 0
    OBSTACLE = 1
    STATION = 2


@dataclass(frozen=True, slots=True, eq=False)
class Faces:
    """Every vertical face of a world: one row per segment.

    Attributes:
        a, b: (S, 2) float64 segment end points, metres.
        top_m: (S,) float64 height of each face's upper edge.
        kind: (S,) int8 FaceKind.
        owner: (S,) int32 index of the wall, obstacle (or 0 for the station) it belongs to.
        u0_m: (S,) float64 distance along the owner's outline where the segment starts.
        materials: (S,) material of each face.
    """

    a: NDArray[np.float64]
    b: NDArray[np.float64]
    top_m: NDArray[np.float64]
    kind: NDArray[np.int8]
    owner: NDArray[np.int32]
    u0_m: NDArray[np.float64]
    materials: tuple[Material, ...]

    def __len__(self) -> int:
        return int(self.a.shape[0])


def station_obstacle(world: World) -> Obstacle | None:
    """The charging station as a square box, or None.

    Its outline is counter-clockwise and starts with the front face (outward normal along the
    station's yaw), so that face spans u in [0, size_m] along the outline and carries the marker.
    """
    st = world.station
    if st is None:
        return None
    c, s = np.cos(st.yaw_rad), np.sin(st.yaw_rad)
    half = st.size_m / 2.0
    local = [(half, -half), (half, half), (-half, half), (-half, -half)]
    poly = tuple((st.position[0] + c * x - s * y, st.position[1] + s * x + c * y) for x, y in local)
    return Obstacle("station", poly, st.height_m, Material(MaterialKind.METAL, (0.9, 0.75, 0.1), seed=st.marker_id))


def _outline(points: tuple[Point2, ...], closed: bool) -> list[tuple[Point2, Point2, float]]:
    pts = list(points) + ([points[0]] if closed else [])
    out, u = [], 0.0
    for p, q in itertools.pairwise(pts):
        out.append((p, q, u))
        u += float(np.hypot(q[0] - p[0], q[1] - p[1]))
    return out


def faces_from_world(world: World) -> Faces:
    """Flatten walls, obstacles and the station into segment arrays."""
    rows: list[tuple[Point2, Point2, float, int, int, float, Material]] = []
    for i, wall in enumerate(world.walls):
        for p, q, u in _outline(wall.points, closed=False):
            rows.append((p, q, world.ceiling_m, FaceKind.WALL, i, u, wall.material))
    for i, ob in enumerate(world.obstacles):
        for p, q, u in _outline(ob.polygon, closed=True):
            rows.append((p, q, ob.height_m, FaceKind.OBSTACLE, i, u, ob.material))
    station = station_obstacle(world)
    if station is not None:
        for p, q, u in _outline(station.polygon, closed=True):
            rows.append((p, q, station.height_m, FaceKind.STATION, 0, u, station.material))
    return Faces(
        a=np.array([r[0] for r in rows], dtype=np.float64).reshape(-1, 2),
        b=np.array([r[1] for r in rows], dtype=np.float64).reshape(-1, 2),
        top_m=np.array([r[2] for r in rows], dtype=np.float64),
        kind=np.array([r[3] for r in rows], dtype=np.int8),
        owner=np.array([r[4] for r in rows], dtype=np.int32),
        u0_m=np.array([r[5] for r in rows], dtype=np.float64),
        materials=tuple(r[6] for r in rows),
    )


def distance_to_faces(faces: Faces, points: NDArray[np.float64]) -> NDArray[np.float64]:
    """Shortest distance from each point to any face (its footprint segment).

    Args:
        faces: the world's faces.
        points: (P, 2) float64 positions, metres.

    Returns:
        (P,) float64 distances, metres; inf when the world has no faces.
    """
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    if len(faces) == 0:
        return np.full(pts.shape[0], np.inf)
    ab = faces.b - faces.a  # (S, 2)
    ap = pts[:, None, :] - faces.a[None, :, :]  # (P, S, 2)
    denom = np.maximum(np.einsum("sk,sk->s", ab, ab), 1e-18)
    t = np.clip(np.einsum("psk,sk->ps", ap, ab) / denom, 0.0, 1.0)
    nearest = faces.a[None] + t[..., None] * ab[None]
    d: NDArray[np.float64] = np.linalg.norm(pts[:, None, :] - nearest, axis=2).min(axis=1)
    return d


def inside_polygon(points: NDArray[np.float64], polygon: tuple[Point2, ...]) -> NDArray[np.bool_]:
    """Even-odd test of (P, 2) points against a polygon; (P,) bool."""
    pts = np.asarray(points, dtype=np.float64).reshape(-1, 2)
    poly = np.asarray(polygon, dtype=np.float64)
    x, y = pts[:, 0:1], pts[:, 1:2]
    x1, y1 = poly[:, 0], poly[:, 1]
    x2, y2 = np.roll(x1, -1), np.roll(y1, -1)
    crosses = (y1 > y) != (y2 > y)
    with np.errstate(divide="ignore", invalid="ignore"):
        x_at = x1 + (y - y1) * (x2 - x1) / (y2 - y1)
    inside: NDArray[np.bool_] = (np.count_nonzero(crosses & (x < x_at), axis=1) % 2) == 1
    return inside
