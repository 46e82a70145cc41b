"""Render a camera view of a world with its ground truth: floor mask, depth and true ranges."""

from __future__ import annotations

from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.session import HeadAngles, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.sim.camera import Camera
from imgnav.sim.decals import decal_albedo
from imgnav.sim.geometry import FaceKind, inside_polygon
from imgnav.sim.raycast import HitKind, Hits, cast
from imgnav.sim.scene import Scene
from imgnav.sim.textures import albedo


@dataclass(frozen=True, slots=True)
class SensorEffects:
    """Camera imperfections applied after shading.

    Attributes:
        exposure: global gain (lighting change between runs).
        noise_std: Gaussian pixel noise, 8-bit units.
        blur_sigma_px: Gaussian blur (0: none).
        jpeg_quality: JPEG round trip quality (None: none).
    """

    exposure: float = 1.0
    noise_std: float = 1.5
    blur_sigma_px: float = 0.0
    jpeg_quality: int | None = None


@dataclass(frozen=True, slots=True, eq=False)
class View:
    """A rendered image and its ground truth.

    Attributes:
        image: (H, W, 3) uint8 BGR.
        floor_mask: (H, W) bool, True exactly where the pixel's ray hits the floor first.
        depth_m: (H, W) float32 distance along the optical axis, inf where nothing is hit.
        hit_kind: (H, W) int8 HitKind per pixel.
    """

    image: NDArray[np.uint8]
    floor_mask: NDArray[np.bool_]
    depth_m: NDArray[np.float32]
    hit_kind: NDArray[np.int8]


def _surface(scene: Scene, hits: Hits, cam: tuple[float, float, float]) -> tuple[NDArray[np.float64], ...]:
    """Hit points, surface coordinates (u, v) and normals for every pixel."""
    ox, oy, h = cam
    r = np.where(np.isfinite(hits.r_m), hits.r_m, 0.0)
    px, py, pz = ox + r * hits.dir_x, oy + r * hits.dir_y, h + r * hits.slope
    u, v = px.copy(), py.copy()
    nx, ny = np.zeros_like(px), np.zeros_like(px)
    nz = np.where(hits.kind == HitKind.CEILING, -1.0, 1.0)
    sel = np.nonzero(hits.kind == HitKind.FACE)[0]
    if sel.size:
        f = hits.face[sel]
        faces = scene.faces
        ab = faces.b[f] - faces.a[f]
        length = scene.face_length_m[f]
        u[sel] = faces.u0_m[f] + hits.s[sel] * length
        v[sel] = pz[sel]
        n = np.stack([ab[:, 1], -ab[:, 0]], axis=1) / length[:, None]
        toward = np.einsum("ij,ij->i", n, np.array([ox, oy]) - faces.a[f]) < 0
        n[toward] *= -1.0
        nx[sel], ny[sel], nz[sel] = n[:, 0], n[:, 1], 0.0
    return px, py, pz, u, v, nx, ny, nz


def _material_index(scene: Scene, hits: Hits, px: NDArray[np.float64], py: NDArray[np.float64]) -> NDArray[np.int32]:
    mat = np.full(hits.kind.shape, scene.floor_material, dtype=np.int32)
    mat[hits.kind == HitKind.CEILING] = scene.ceiling_material
    faces = hits.kind == HitKind.FACE
    mat[faces] = scene.face_material[hits.face[faces]]
    tops = np.nonzero(hits.kind == HitKind.TOP)[0]
    if tops.size:
        mat[tops] = np.array([m for _ob, m in scene.tops], dtype=np.int32)[hits.face[tops]]
    floor = np.nonzero(hits.kind == HitKind.FLOOR)[0]
    unassigned = np.ones(floor.size, dtype=bool)
    for region, m in zip(scene.world.floor_regions, scene.region_materials, strict=True):
        inside = unassigned & inside_polygon(np.stack([px[floor], py[floor]], axis=1), region.polygon)
        mat[floor[inside]] = m
        unassigned &= ~inside
    return mat


def _paint_walls(scene: Scene, hits: Hits, u: NDArray[np.float64], v: NDArray[np.float64], rgb: NDArray[np.float32],
                 cam_xy: tuple[float, float]) -> None:  # fmt: skip
    """Skirting boards, then doors, posters, signs and the station marker on top."""
    faces = scene.faces
    face_px = np.nonzero(hits.kind == HitKind.FACE)[0]
    if face_px.size == 0:
        return
    f = hits.face[face_px]
    kinds, owners = faces.kind[f], faces.owner[f]
    ab = faces.b[f] - faces.a[f]
    rel = np.array(cam_xy) - faces.a[f]
    viewer_left = (ab[:, 0] * rel[:, 1] - ab[:, 1] * rel[:, 0]) > 0  # decals read left to right
    for w, wall in enumerate(scene.world.walls):
        on = (kinds == FaceKind.WALL) & (owners == w)
        if wall.dado is not None and wall.dado_m > 0:
            low = face_px[on & (v[face_px] < wall.dado_m)]
            rgb[low] = albedo(wall.dado, u[low], v[low])
        if wall.skirting_m > 0:
            low = face_px[on & (v[face_px] < wall.skirting_m)]
            rgb[low] = wall.skirting_color
        for decal in scene.decals.get(w, ()):
            uu, vv = u[face_px], v[face_px]
            sel = on & (uu >= decal.at_m) & (uu <= decal.at_m + decal.width_m)
            sel &= (vv >= decal.bottom_m) & (vv <= decal.bottom_m + decal.height_m)
            if np.any(sel):
                s = (uu[sel] - decal.at_m) / decal.width_m
                s = np.where(viewer_left[sel], 1.0 - s, s)
                t = (vv[sel] - decal.bottom_m) / decal.height_m
                rgb[face_px[sel]] = decal_albedo(decal, s, t)
    marker = scene.station_decal
    if marker is not None:
        uu, vv = u[face_px], v[face_px]
        sel = (kinds == FaceKind.STATION) & (uu <= marker.width_m)
        sel &= (vv >= marker.bottom_m) & (vv <= marker.bottom_m + marker.height_m)
        if np.any(sel):
            s = uu[sel] / marker.width_m  # the front face runs to the viewer's right: reads left to right
            rgb[face_px[sel]] = decal_albedo(marker, s, (vv[sel] - marker.bottom_m) / marker.height_m)


Vec3 = tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64]]


def _shade(scene: Scene, points: Vec3, normals: Vec3) -> NDArray[np.float64]:
    """Ambient plus point lights with distance fall-off (no shadows)."""
    px, py, pz = points
    nx, ny, nz = normals
    light = np.full(px.shape, scene.world.ambient)
    for lamp in scene.world.lights:
        lx, ly, lz = lamp.position[0] - px, lamp.position[1] - py, lamp.position[2] - pz
        d2 = lx * lx + ly * ly + lz * lz
        cos = np.maximum(0.0, (nx * lx + ny * ly + nz * lz) / np.sqrt(np.maximum(d2, 1e-12)))
        light += lamp.intensity * cos / (1.0 + lamp.falloff_per_m2 * d2)
    return light


def render_view(
    scene: Scene,
    camera: Camera,
    pose: Pose2D,
    head: HeadAngles,
    camera_height_m: float,
    effects: SensorEffects,
    rng: np.random.Generator,
) -> View:
    """Render what the camera sees from ``pose`` with the head at ``head``.

    Args:
        scene: the prepared world.
        camera: intrinsics and ray cache.
        pose: true robot pose ``T_world_robot``; the camera centre is above its origin.
        head: pan alpha (left +) and tilt beta (down +), radians.
        camera_height_m: h, the camera centre's height above the floor.
        effects: exposure, noise, blur, JPEG.
        rng: pixel noise.
    """
    heading = pose.yaw_rad + head.pan_rad
    hits = cast(scene, camera.fan(head.tilt_rad), pose.x_m, pose.y_m, camera_height_m, heading)
    px, py, pz, u, v, nx, ny, nz = _surface(scene, hits, (pose.x_m, pose.y_m, camera_height_m))
    mat = _material_index(scene, hits, px, py)
    rgb = np.zeros((mat.size, 3), dtype=np.float32)
    for m in np.unique(mat):
        sel = np.nonzero(mat == m)[0]
        rgb[sel] = albedo(scene.materials[m], u[sel], v[sel])
    _paint_walls(scene, hits, u, v, rgb, (pose.x_m, pose.y_m))
    light = _shade(scene, (px, py, pz), (nx, ny, nz)) * effects.exposure
    linear = np.clip(rgb * light[:, None], 0.0, 1.0)
    srgb = np.power(linear, 1.0 / 2.2) * 255.0
    if effects.noise_std > 0:
        srgb += rng.normal(0.0, effects.noise_std, srgb.shape)
    h, w = camera.shape
    image = np.clip(srgb, 0, 255).astype(np.uint8).reshape(h, w, 3)[:, :, ::-1].copy()
    image = apply_effects(image, effects)
    depth = (hits.r_m / hits.horizontal_norm).astype(np.float32).reshape(h, w)
    return View(image, (hits.kind == HitKind.FLOOR).reshape(h, w), depth, hits.kind.reshape(h, w))


def apply_effects(image: NDArray[np.uint8], effects: SensorEffects) -> NDArray[np.uint8]:
    """``image`` with the blur and JPEG round trip of ``effects`` (exposure and noise are applied in shading)."""
    out = image
    if effects.blur_sigma_px > 0:
        out = np.asarray(cv2.GaussianBlur(out, (0, 0), effects.blur_sigma_px), dtype=np.uint8)
    if effects.jpeg_quality is not None:
        ok, buf = cv2.imencode(".jpg", out, [cv2.IMWRITE_JPEG_QUALITY, effects.jpeg_quality])
        if ok:
            out = np.asarray(cv2.imdecode(buf, cv2.IMREAD_COLOR), dtype=np.uint8)
    return out


def true_ranges(scene: Scene, pose: Pose2D, pan_rad: float, hfov_rad: float, count: int,
                range_max_m: float = 20.0) -> PolarRange:  # fmt: skip
    """The true polar range d(theta) over the camera's field of view, at floor level.

    Bearings are in the robot frame (CCW from its heading), from pan - hfov/2 to pan + hfov/2;
    a range is the horizontal distance to the first wall or obstacle, inf beyond ``range_max_m``.
    """
    angles = pan_rad - hfov_rad / 2.0 + np.arange(count) * (hfov_rad / max(count - 1, 1))
    world = pose.yaw_rad + angles
    ex, ey = np.cos(world), np.sin(world)
    best = np.full(count, np.inf)
    faces = scene.faces
    for i in range(len(faces)):
        (ax, ay), (bx, by) = faces.a[i], faces.b[i]
        abx, aby = bx - ax, by - ay
        denom = ex * aby - ey * abx
        with np.errstate(divide="ignore", invalid="ignore"):
            r = ((ax - pose.x_m) * aby - (ay - pose.y_m) * abx) / denom
            sp = ((ax - pose.x_m) * ey - (ay - pose.y_m) * ex) / denom
        ok = (r > 0) & (sp >= 0) & (sp <= 1)
        best = np.where(ok & (r < best), r, best)
    ranges = np.where(best <= range_max_m, best, np.inf).astype(np.float32)
    return PolarRange(float(angles[0]), float(hfov_rad / max(count - 1, 1)), ranges, range_max_m)


__all__ = ["SensorEffects", "View", "apply_effects", "render_view", "true_ranges"]
