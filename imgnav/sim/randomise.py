"""Domain randomisation: random rooms, materials, lights, cameras and sensor effects.

The training data of the learned floor (``training/floor``) is rendered from these: every
sample is a new room (rectangle, L shape or corridor), with random floor, wall and furniture
materials (floor-coloured walls and skirting on purpose), rugs and material changes, point
lights, and a camera at a random height (0.2-1.5 m), tilt (0-60 deg), field of view and lens
distortion. The labels are the renderer's own ground-truth floor masks. Everything is a pure
function of the ``numpy.random.Generator`` passed in, so a seed reproduces a data set. This module
holds the camera and the sample (:class:`ViewSetup`, :func:`random_view`, :func:`render_sample` with
its gloss, sun patches and shading); the rooms are in :mod:`imgnav.sim.randomise_world`, re-exported here.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.randomise_world import _inside, _random_point, random_material, random_world
from imgnav.sim.render import SensorEffects, apply_effects, render_view
from imgnav.sim.scene import Scene
from imgnav.sim.world import World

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
