"""Per-pixel ray casting against floor, ceiling, vertical faces and obstacle tops.

Rays are cast in 2-D along their horizontal direction and climb with their slope; a vertical face
is hit when the 2-D ray crosses its footprint below its top. Only pixels inside a face's angular
span (seen from the camera) are tested against it, which keeps a frame at a few milliseconds.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from enum import IntEnum

import numpy as np
from numpy.typing import NDArray

from imgnav.sim.camera import RayFan
from imgnav.sim.geometry import inside_polygon
from imgnav.sim.scene import Scene

_EPS = 1e-9
_MARGIN_RAD = 1e-6


class HitKind(IntEnum):
    NONE = 0
    FLOOR = 1
    CEILING = 2
    FACE = 3
    TOP = 4


@dataclass(frozen=True, slots=True, eq=False)
class Hits:
    """What each pixel's ray hits first.

    Attributes:
        r_m: (P,) horizontal distance from the camera to the hit, metres (inf: nothing).
        kind: (P,) int8 HitKind.
        face: (P,) int32 face index for FACE hits, obstacle index (into ``scene.tops``) for TOP, else -1.
        s: (P,) float64 position along the face segment in [0, 1] for FACE hits.
        dir_x, dir_y: (P,) unit horizontal direction of each ray (world frame).
        slope: (P,) rise per metre of horizontal travel.
        horizontal_norm: (P,) horizontal length of the ray with camera-z = 1 (depth = r / norm).
    """

    r_m: NDArray[np.float64]
    kind: NDArray[np.int8]
    face: NDArray[np.int32]
    s: NDArray[np.float64]
    dir_x: NDArray[np.float64]
    dir_y: NDArray[np.float64]
    slope: NDArray[np.float64]
    horizontal_norm: NDArray[np.float64]


def _wrap(angle: float) -> float:
    return math.remainder(angle, 2.0 * math.pi)


def _slices(fan: RayFan, start_rel: float, width: float) -> list[tuple[int, int]]:
    """Index ranges into ``fan.order`` whose azimuth lies in [start, start + width] (wrapping)."""
    lo, hi = start_rel - _MARGIN_RAD, start_rel + width + _MARGIN_RAD
    az = fan.sorted_azimuth_rad
    out = [(int(np.searchsorted(az, lo)), int(np.searchsorted(az, min(hi, math.pi), side="right")))]
    if hi > math.pi:
        out.append((0, int(np.searchsorted(az, hi - 2.0 * math.pi, side="right"))))
    if lo < -math.pi:
        out.append((int(np.searchsorted(az, lo + 2.0 * math.pi)), az.size))
    return [(a, b) for a, b in out if b > a]


def _span_of_points(points: NDArray[np.float64], ox: float, oy: float, heading: float) -> tuple[float, float] | None:
    """(start relative to heading, width) of the angular span of points seen from (ox, oy)."""
    angles = np.arctan2(points[:, 1] - oy, points[:, 0] - ox)
    rel = np.array([_wrap(a - angles[0]) for a in angles])
    width = float(rel.max() - rel.min())
    if width >= math.pi:  # the camera is inside or on the outline: test every pixel
        return None
    return _wrap(float(angles[0] + rel.min()) - heading), width


def cast(scene: Scene, fan: RayFan, x_m: float, y_m: float, height_m: float, heading_rad: float) -> Hits:
    """Cast every pixel ray of ``fan`` from the camera at (x, y, height) facing ``heading_rad``."""
    c, s = math.cos(heading_rad), math.sin(heading_rad)
    dx = fan.forward * c - fan.left * s
    dy = fan.forward * s + fan.left * c
    hn = np.hypot(dx, dy)
    ex, ey = dx / hn, dy / hn
    slope = fan.up / hn
    ceiling = scene.world.ceiling_m
    with np.errstate(divide="ignore"):
        r_floor = np.where(slope < -_EPS, height_m / -slope, np.inf)
        r_ceil = np.where(slope > _EPS, (ceiling - height_m) / slope, np.inf)
    best = np.minimum(r_floor, r_ceil)
    kind = np.where(np.isinf(best), HitKind.NONE, np.where(r_floor <= r_ceil, HitKind.FLOOR, HitKind.CEILING))
    kind = kind.astype(np.int8)
    face = np.full(best.shape, -1, dtype=np.int32)
    along = np.zeros(best.shape)
    _cast_faces(scene, fan, (x_m, y_m, height_m, heading_rad), (ex, ey, slope), (best, kind, face, along))
    _cast_tops(scene, fan, (x_m, y_m, height_m, heading_rad), (ex, ey, slope), (best, kind, face))
    return Hits(best, kind, face, along, ex, ey, slope, hn)


def _cast_faces(
    scene: Scene,
    fan: RayFan,
    cam: tuple[float, float, float, float],
    rays: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    out: tuple[NDArray[np.float64], NDArray[np.int8], NDArray[np.int32], NDArray[np.float64]],
) -> None:
    ox, oy, h, heading = cam
    ex, ey, slope = rays
    best, kind, face, along = out
    faces = scene.faces
    for i in range(len(faces)):
        ax, ay = faces.a[i]
        abx, aby = faces.b[i] - faces.a[i]
        span = _span_of_points(np.array([faces.a[i], faces.b[i]]), ox, oy, heading)
        ranges = [(0, best.size)] if span is None else _slices(fan, *span)
        for lo, hi in ranges:
            ids = fan.order[lo:hi]
            ix, iy = ex[ids], ey[ids]
            denom = ix * aby - iy * abx
            with np.errstate(divide="ignore", invalid="ignore"):
                r = ((ax - ox) * aby - (ay - oy) * abx) / denom
                sp = ((ax - ox) * iy - (ay - oy) * ix) / denom
            z = h + r * slope[ids]
            ok = (r > 1e-6) & (sp >= 0.0) & (sp <= 1.0) & (z >= 0.0) & (z <= faces.top_m[i]) & (r < best[ids])
            hit = ids[ok]
            best[hit] = r[ok]
            kind[hit] = HitKind.FACE
            face[hit] = i
            along[hit] = sp[ok]


def _cast_tops(
    scene: Scene,
    fan: RayFan,
    cam: tuple[float, float, float, float],
    rays: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]],
    out: tuple[NDArray[np.float64], NDArray[np.int8], NDArray[np.int32]],
) -> None:
    ox, oy, h, heading = cam
    ex, ey, slope = rays
    best, kind, face = out
    for j, (ob, _material) in enumerate(scene.tops):
        if ob.height_m >= h:
            continue  # the camera cannot see the top of what is taller than it
        poly = np.asarray(ob.polygon, dtype=np.float64)
        span = _span_of_points(poly, ox, oy, heading)
        ranges = [(0, best.size)] if span is None else _slices(fan, *span)
        for lo, hi in ranges:
            ids = fan.order[lo:hi]
            down = slope[ids] < -_EPS
            ids = ids[down]
            r = (h - ob.height_m) / -slope[ids]
            closer = r < best[ids]
            ids, r = ids[closer], r[closer]
            pts = np.stack([ox + r * ex[ids], oy + r * ey[ids]], axis=1)
            inside = inside_polygon(pts, ob.polygon)
            hit = ids[inside]
            best[hit] = r[inside]
            kind[hit] = HitKind.TOP
            face[hit] = j
