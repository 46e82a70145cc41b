"""Domain randomisation: random rooms, materials, lights, cameras and sensor effects.

The training data of the learned floor (``training/floor``) is rendered from these: every
sample is a new room (rectangle, L shape or corridor), with random floor, wall and furniture
materials (floor-coloured walls and skirting on purpose), rugs and material changes, point
lights, and a camera at a random height (0.2-1.5 m), tilt (0-60 deg), field of view and lens
distortion. The labels are the renderer's own ground-truth floor masks. Everything is a pure
function of the ``numpy.random.Generator`` passed in, so a seed reproduces a data set.
"""

from __future__ import annotations

import itertools
import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, apply_effects, render_view
from imgnav.sim.scene import Scene
from imgnav.sim.world import (
    Color,
    Decal,
    DecalKind,
    FloorRegion,
    Light,
    Material,
    MaterialKind,
    Obstacle,
    Point2,
    Wall,
    World,
)

_FLOOR_KINDS = (MaterialKind.TILES, MaterialKind.WOOD, MaterialKind.CARPET, MaterialKind.CONCRETE,
                MaterialKind.LAMINATE, MaterialKind.PAINT)  # fmt: skip
_WALL_KINDS = (MaterialKind.PAINT, MaterialKind.PAINT, MaterialKind.CONCRETE, MaterialKind.TILES,
               MaterialKind.WOOD, MaterialKind.METAL, MaterialKind.LAMINATE)  # fmt: skip
_THING_KINDS = (MaterialKind.LAMINATE, MaterialKind.FABRIC, MaterialKind.METAL, MaterialKind.WOOD,
                MaterialKind.BOOKS, MaterialKind.PAINT, MaterialKind.CONCRETE, MaterialKind.CARPET)  # fmt: skip
_DECALS = (DecalKind.DOOR, DecalKind.POSTER, DecalKind.NOTICE_BOARD, DecalKind.SIGN)
HEIGHT_RANGE_M = (0.2, 1.5)  # camera heights of the robots imgnav is for (issue 21)
TILT_RANGE_RAD = (0.0, math.radians(60.0))  # zero-tilt panoramas to steep floor views
HFOV_RANGE_RAD = (math.radians(45.0), math.radians(100.0))  # narrow lenses to wide-angle webcams


@dataclass(frozen=True, slots=True)
class ViewSetup:
    """Where a random sample's camera is and how it sees.

    Attributes:
        pose: robot pose in the world; the camera centre is above it.
        head: pan (left +) and tilt (down +), radians.
        camera_height_m: camera centre above the floor.
        calibration: intrinsics and lens distortion.
        exposure: global gain.
        white_balance: (3,) BGR channel gains.
        noise_std: pixel noise, 8-bit units.
        blur_sigma_px: Gaussian blur (0: none).
        jpeg_quality: JPEG round trip (None: none).
        gloss: floor reflectance of the scene above it, 0 (matte) to about 0.5 (polished).
        gloss_blur_px: how rough the reflection is (Gaussian sigma, pixels).
        shading_std: std of the log gain of a smooth light field over the image (shadows, vignetting).
        sun_patches: bright window-light patches on the floor.
    """

    pose: Pose2D
    head: HeadAngles
    camera_height_m: float
    calibration: CameraCalibration
    exposure: float
    white_balance: tuple[float, float, float]
    noise_std: float
    blur_sigma_px: float
    jpeg_quality: int | None
    gloss: float = 0.0
    gloss_blur_px: float = 0.0
    shading_std: float = 0.0
    sun_patches: int = 0


def _color(rng: np.random.Generator, dark: float = 0.05, light: float = 0.9) -> Color:
    """A random albedo: a hue with random saturation, mostly muted as indoor surfaces are."""
    base = rng.uniform(dark, light)
    tint = rng.normal(0.0, rng.choice([0.03, 0.1, 0.25]), 3)
    c = np.clip(base + tint * base, 0.01, 0.98)
    return (float(c[0]), float(c[1]), float(c[2]))


def _near(rng: np.random.Generator, color: Color, spread: float) -> Color:
    c = np.clip(np.asarray(color) * (1.0 + rng.normal(0.0, spread, 3)), 0.01, 0.98)
    return (float(c[0]), float(c[1]), float(c[2]))


def random_material(rng: np.random.Generator, kinds: tuple[MaterialKind, ...], color: Color | None = None) -> Material:
    """A material of one of ``kinds`` with random colours, pattern scale and seed."""
    main = _color(rng) if color is None else color
    second = _near(rng, main, 0.4) if rng.random() < 0.6 else _color(rng)
    kind = kinds[int(rng.integers(len(kinds)))]
    scale = float(rng.uniform(0.05, 1.2)) if kind is not MaterialKind.BOOKS else float(rng.uniform(0.25, 0.45))
    return Material(kind, main, second, scale, int(rng.integers(1 << 20)))


def _room_outline(rng: np.random.Generator) -> tuple[Point2, ...]:
    """A closed outline (first point repeated): rectangle, L shape or corridor, metres."""
    shape = rng.choice(["rect", "rect", "l", "corridor"])
    if shape == "corridor":
        w, d = float(rng.uniform(1.2, 3.0)), float(rng.uniform(6.0, 20.0))
    else:
        w, d = float(rng.uniform(2.0, 12.0)), float(rng.uniform(2.0, 10.0))
    if shape == "l":
        cx, cy = float(rng.uniform(0.35, 0.7)) * w, float(rng.uniform(0.35, 0.7)) * d
        pts: list[Point2] = [(0.0, 0.0), (w, 0.0), (w, cy), (cx, cy), (cx, d), (0.0, d)]
    else:
        pts = [(0.0, 0.0), (w, 0.0), (w, d), (0.0, d)]
    return (*pts, pts[0])


def _decals(rng: np.random.Generator, length_m: float, ceiling_m: float) -> tuple[Decal, ...]:
    out = []
    for _ in range(int(rng.integers(0, max(1, int(length_m / 2.5)) + 1))):
        kind = _DECALS[int(rng.integers(len(_DECALS)))]
        if kind is DecalKind.DOOR:
            w, h, bottom = float(rng.uniform(0.8, 1.6)), float(rng.uniform(1.9, min(2.3, ceiling_m - 0.05))), 0.0
        else:
            w, h = float(rng.uniform(0.3, 1.5)), float(rng.uniform(0.3, 1.0))
            bottom = float(rng.uniform(0.6, max(0.7, ceiling_m - h - 0.1)))
        at = float(rng.uniform(0.0, max(0.1, length_m - w)))
        seed, text = int(rng.integers(1 << 16)), "ROOM " + str(int(rng.integers(100, 999)))
        out.append(Decal(kind, at, w, h, bottom, seed, text))
    return tuple(out)


def _inside(outline: tuple[Point2, ...], x: float, y: float) -> bool:
    """Even-odd test of one point against the closed outline."""
    inside = False
    for (ax, ay), (bx, by) in itertools.pairwise(outline):
        if (ay > y) != (by > y) and x < ax + (y - ay) * (bx - ax) / (by - ay):
            inside = not inside
    return inside


def _box(cx: float, cy: float, sx: float, sy: float, yaw: float) -> tuple[Point2, ...]:
    c, s = math.cos(yaw), math.sin(yaw)
    corners = [(sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2), (-sx / 2, -sy / 2)]
    return tuple((cx + c * x - s * y, cy + s * x + c * y) for x, y in corners)


def _random_point(rng: np.random.Generator, outline: tuple[Point2, ...], margin_m: float) -> Point2:
    xs, ys = [p[0] for p in outline], [p[1] for p in outline]
    for _ in range(100):
        x = float(rng.uniform(min(xs) + margin_m, max(xs) - margin_m))
        y = float(rng.uniform(min(ys) + margin_m, max(ys) - margin_m))
        if _inside(outline, x, y):
            return (x, y)
    return (float(np.mean(xs)), float(np.mean(ys)))


def _obstacles(rng: np.random.Generator, outline: tuple[Point2, ...], area_m2: float) -> tuple[Obstacle, ...]:
    out = []
    for i in range(int(rng.integers(0, 3 + int(area_m2 / 6.0)))):
        cx, cy = _random_point(rng, outline, 0.3)
        sx, sy = float(rng.uniform(0.1, 2.0)), float(rng.uniform(0.1, 1.2))
        height = float(rng.choice([rng.uniform(0.05, 0.5), rng.uniform(0.4, 1.2), rng.uniform(1.0, 2.2)]))
        yaw = float(rng.choice([0.0, math.pi / 2, rng.uniform(0, math.pi)]))
        out.append(Obstacle(f"thing{i}", _box(cx, cy, sx, sy, yaw), height, random_material(rng, _THING_KINDS)))
    return tuple(out)


def _floor_regions(rng: np.random.Generator, outline: tuple[Point2, ...], floor: Material) -> tuple[FloorRegion, ...]:
    out = []
    for _ in range(int(rng.choice([0, 0, 1, 1, 2, 3]))):
        cx, cy = _random_point(rng, outline, 0.0)
        sx, sy = float(rng.uniform(0.6, 5.0)), float(rng.uniform(0.6, 5.0))
        color = _near(rng, floor.color, 0.3) if rng.random() < 0.3 else None
        mat = random_material(rng, _FLOOR_KINDS, color)
        out.append(FloorRegion(_box(cx, cy, sx, sy, float(rng.uniform(0, math.pi))), mat))
    return tuple(out)


def random_world(rng: np.random.Generator) -> World:
    """One random room with its furniture, materials and lights (see the module docstring)."""
    outline = _room_outline(rng)
    xs, ys = [p[0] for p in outline], [p[1] for p in outline]
    area = (max(xs) - min(xs)) * (max(ys) - min(ys))
    ceiling = float(rng.uniform(2.3, 4.0))
    floor = random_material(rng, _FLOOR_KINDS)
    floor_like = rng.random() < 0.25  # walls the floor's colour: the case colour models get wrong
    wall_color = _near(rng, floor.color, 0.08) if floor_like else None
    wall_mat = random_material(rng, _WALL_KINDS, wall_color)
    skirting = floor.color if rng.random() < 0.2 else _color(rng)
    walls = []
    for a, b in itertools.pairwise(outline):
        mat = wall_mat if rng.random() < 0.8 else random_material(rng, _WALL_KINDS)
        length = math.dist(a, b)
        dado = random_material(rng, _WALL_KINDS) if rng.random() < 0.15 else None
        skirting_m = float(rng.choice([0.0, rng.uniform(0.03, 0.2)]))
        decals = _decals(rng, length, ceiling)
        dado_m = float(rng.uniform(0.8, 1.4)) if dado else 0.0
        walls.append(Wall((a, b), mat, skirting_m, skirting, decals, dado, dado_m))
    lights = tuple(
        Light((*_random_point(rng, outline, 0.2), ceiling - 0.05), float(rng.uniform(0.3, 1.6)),
              float(rng.uniform(0.02, 0.3)))
        for _ in range(int(rng.integers(0, 5)))
    )
    return World(
        name="random",
        walls=tuple(walls),
        floor=floor,
        ceiling=random_material(rng, (MaterialKind.CEILING, MaterialKind.PAINT, MaterialKind.CONCRETE)),
        obstacles=_obstacles(rng, outline, area),
        floor_regions=_floor_regions(rng, outline, floor),
        ceiling_m=ceiling,
        lights=lights,
        ambient=float(rng.uniform(0.15, 0.8)),
    )


def _calibration(rng: np.random.Generator, width_px: int, height_px: int) -> CameraCalibration:
    hfov = float(rng.uniform(*HFOV_RANGE_RAD))
    calib = CameraCalibration.from_fov(width_px, height_px, hfov)
    if rng.random() < 0.5:
        return calib
    k1 = float(rng.uniform(-0.35, 0.1)) * (hfov / HFOV_RANGE_RAD[1]) ** 2
    D = np.array([k1, 0.3 * k1 * k1, 0.0, 0.0, 0.0])
    return CameraCalibration(width_px, height_px, calib.K, D, DistortionModel.PLUMB_BOB)


def random_view(rng: np.random.Generator, world: World, obstacles_free: NDArray[np.bool_] | None = None,
                size_px: tuple[int, int] = (320, 240)) -> ViewSetup:  # fmt: skip
    """A random camera in ``world``: position inside the room (away from walls), height, tilt, lens, effects.

    Args:
        rng: randomness.
        world: the room (from :func:`random_world`).
        obstacles_free: unused placeholder for callers that pre-filter; pass None.
        size_px: (width, height) of the image.
    """
    del obstacles_free
    outline = world.walls[0].points[:1] + tuple(w.points[1] for w in world.walls)
    x, y = _random_point(rng, outline, 0.25)
    for ob in world.obstacles:  # step out of furniture: try a few other points
        if _inside((*ob.polygon, ob.polygon[0]), x, y):
            x, y = _random_point(rng, outline, 0.25)
    tilt = float(rng.uniform(*TILT_RANGE_RAD)) if rng.random() < 0.8 else float(rng.uniform(0.35, 0.7))
    return ViewSetup(
        pose=Pose2D(x, y, float(rng.uniform(-math.pi, math.pi))),
        head=HeadAngles(0.0, tilt),
        camera_height_m=float(rng.uniform(*HEIGHT_RANGE_M)),
        calibration=_calibration(rng, *size_px),
        exposure=float(np.exp(rng.normal(0.1, 0.35))),
        white_balance=(float(np.exp(rng.normal(0, 0.1))), 1.0, float(np.exp(rng.normal(0, 0.1)))),
        noise_std=float(rng.uniform(0.0, 6.0)),
        blur_sigma_px=float(rng.choice([0.0, 0.0, rng.uniform(0.3, 1.5)])),
        jpeg_quality=int(rng.integers(35, 95)) if rng.random() < 0.6 else None,
        gloss=float(rng.uniform(0.1, 0.55)) if rng.random() < 0.4 else 0.0,  # polished floors reflect the room
        gloss_blur_px=float(rng.uniform(0.0, 4.0)),
        shading_std=float(rng.uniform(0.0, 0.35)),
        sun_patches=int(rng.choice([0, 0, 0, 1, 2, 3])),
    )


def render_sample(world: World, setup: ViewSetup,
                  rng: np.random.Generator) -> tuple[NDArray[np.uint8], NDArray[np.bool_]]:  # fmt: skip
    """Render one training sample: the (H, W, 3) uint8 BGR image and its (H, W) bool true floor mask."""
    effects = SensorEffects(setup.exposure, 0.0, setup.blur_sigma_px, None)
    scene, camera = Scene.from_world(world), Camera.from_calibration(setup.calibration)
    view = render_view(scene, camera, setup.pose, setup.head, setup.camera_height_m, effects, rng)
    image = view.image.astype(np.float32)
    floor = view.floor_mask
    if setup.gloss > 0.0 and floor.any():
        image = _reflect(image, floor, scene, camera, setup, effects, rng)
    if setup.sun_patches:
        image = _sun_patches(image, floor, setup.sun_patches, rng)
    if setup.shading_std > 0.0:
        image *= _light_field(image.shape[:2], setup.shading_std, rng)[:, :, None]
    image *= np.asarray(setup.white_balance, dtype=np.float32)
    if setup.noise_std > 0:
        image += rng.normal(0.0, setup.noise_std, image.shape).astype(np.float32)
    out = np.clip(image, 0, 255).astype(np.uint8)
    if setup.jpeg_quality is not None:
        out = apply_effects(out, SensorEffects(1.0, 0.0, 0.0, setup.jpeg_quality))
    return out, view.floor_mask


def _reflect(image: NDArray[np.float32], floor: NDArray[np.bool_], scene: Scene, camera: Camera, setup: ViewSetup,
             effects: SensorEffects, rng: np.random.Generator) -> NDArray[np.float32]:  # fmt: skip
    """Blend a mirror image of the room into the floor: the view tilted up by as much, flipped top to bottom.

    An approximation of the true mirror camera (below the floor): exact for far walls, off by about
    2h/d radians for a wall d metres away, which the roughness blur hides.
    """
    up = render_view(scene, camera, setup.pose, HeadAngles(setup.head.pan_rad, -setup.head.tilt_rad),
                     setup.camera_height_m, effects, rng)  # fmt: skip
    mirror = up.image[::-1].astype(np.float32)
    if setup.gloss_blur_px > 0.3:
        mirror = np.asarray(cv2.GaussianBlur(mirror, (0, 0), setup.gloss_blur_px), dtype=np.float32)
    g = setup.gloss * floor[:, :, None].astype(np.float32)
    return (1.0 - g) * image + g * mirror


def _sun_patches(image: NDArray[np.float32], floor: NDArray[np.bool_], count: int,
                 rng: np.random.Generator) -> NDArray[np.float32]:  # fmt: skip
    """Brighten a few slanted quadrilaterals of floor, as light through a window falls on it."""
    h, w = floor.shape
    patch = np.zeros((h, w), np.uint8)
    for _ in range(count):
        cx, cy = rng.uniform(0, w), rng.uniform(h * 0.4, h)
        sx, sy, skew = rng.uniform(0.05, 0.3) * w, rng.uniform(0.05, 0.2) * h, rng.uniform(-0.5, 0.5) * w
        pts = np.array([[cx - sx, cy + sy], [cx + sx, cy + sy], [cx + sx + skew, cy - sy], [cx - sx + skew, cy - sy]])
        cv2.fillConvexPoly(patch, pts.astype(np.int32), 1)
    gain = 1.0 + float(rng.uniform(0.4, 1.5)) * (patch.astype(bool) & floor).astype(np.float32)
    return image * np.asarray(cv2.GaussianBlur(gain, (0, 0), 1.0), dtype=np.float32)[:, :, None]


def _light_field(shape_hw: tuple[int, int], std: float, rng: np.random.Generator) -> NDArray[np.float32]:
    """A smooth (H, W) gain: exp of coarse Gaussian noise, bicubic up-sampled."""
    coarse = rng.normal(0.0, std, (int(rng.integers(2, 6)), int(rng.integers(2, 7)))).astype(np.float32)
    return np.exp(np.asarray(cv2.resize(coarse, shape_hw[::-1], interpolation=cv2.INTER_CUBIC), dtype=np.float32))


__all__ = ["HEIGHT_RANGE_M", "HFOV_RANGE_RAD", "TILT_RANGE_RAD", "ViewSetup", "random_material", "random_view",
           "random_world", "render_sample"]  # fmt: skip
