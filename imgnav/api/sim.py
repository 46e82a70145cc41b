"""Simulator tools: list worlds, render a view, draw a map, record a session."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from imgnav.adapters.image_files import write_image
from imgnav.adapters.mcap import ImageFormat, SessionWriter, open_session
from imgnav.adapters.pose_table import read_waypoints
from imgnav.adapters.world_files import builtin_worlds, load_world
from imgnav.api.session import Progress
from imgnav.errors import InputError
from imgnav.session import CameraCalibration, DistortionModel, HeadAngles, Pose2D
from imgnav.sim.camera import DEFAULT_HFOV_RAD, Camera
from imgnav.sim.record import RecordParams, record
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene
from imgnav.sim.topdown import MapLayers, draw_map


@dataclass(frozen=True, slots=True)
class WorldSummary:
    """One line of ``imgnav sim worlds``."""

    name: str
    width_m: float
    depth_m: float
    obstacles: int
    has_station: bool
    description: str


def _camera(width_px: int, height_px: int, radial_k1: float) -> Camera:
    """The default 50 deg camera, with radial distortion k1 (plumb_bob) when non-zero."""
    calib = CameraCalibration.from_fov(width_px, height_px, DEFAULT_HFOV_RAD)
    if radial_k1 != 0.0:
        calib = CameraCalibration(width_px, height_px, calib.K, np.array([radial_k1, 0.0, 0.0, 0.0, 0.0]),
                                  DistortionModel.PLUMB_BOB)  # fmt: skip
    return Camera.from_calibration(calib)


def list_worlds() -> list[WorldSummary]:
    """The built-in worlds with their size."""
    rows = []
    for name in builtin_worlds():
        w = load_world(name)
        x0, y0, x1, y1 = w.bounds()
        rows.append(WorldSummary(name, x1 - x0, y1 - y0, len(w.obstacles), w.station is not None, w.description))
    return rows


@dataclass(frozen=True, slots=True)
class RenderRequest:
    """A view to render: world, robot pose, head angles (degrees at this edge), image size."""

    world: str
    pose: Pose2D
    pan_deg: float = 0.0
    tilt_deg: float = 0.0
    width_px: int = 320
    height_px: int = 240
    camera_height_m: float = 0.40
    effects: SensorEffects = field(default_factory=SensorEffects)
    radial_k1: float = 0.0
    seed: int = 0


def render_to_file(request: RenderRequest, output: Path, mask_output: Path | None = None) -> Path:
    """Render one view to an image file (and its ground-truth floor mask, if asked)."""
    scene = Scene.from_world(load_world(request.world))
    camera = _camera(request.width_px, request.height_px, request.radial_k1)
    head = HeadAngles(math.radians(request.pan_deg), math.radians(request.tilt_deg))
    view = render_view(scene, camera, request.pose, head, request.camera_height_m,
                       request.effects, np.random.default_rng(request.seed))  # fmt: skip
    if mask_output is not None:
        write_image(mask_output, (view.floor_mask.astype(np.uint8) * 255))
    return write_image(output, view.image)


def map_to_file(world: str, output: Path, run: Path | None = None) -> Path:
    """Draw the world from above, with a recorded run's true and odometry paths if given."""
    w = load_world(world)
    layers = MapLayers()
    if run is not None:
        truth, odom = open_session(run).trajectories()
        layers = MapLayers(truth=truth, odometry=odom, robot=truth[-1] if truth else None)
    return write_image(output, draw_map(w, layers))


@dataclass(frozen=True, slots=True)
class RecordRequest:
    """A recording to make (``imgnav sim record``)."""

    world: str
    stops: int = 20
    seed: int = 0
    route: Path | None = None  # None: [M07]'s random walk
    effects: SensorEffects = field(default_factory=SensorEffects)
    radial_k1: float = 0.0
    jpeg_quality: int = 85
    params: RecordParams = field(default_factory=RecordParams)


@dataclass(frozen=True, slots=True)
class RecordReport:
    output: Path
    frames: int
    stops: int


def record_to_file(request: RecordRequest, output: Path, on_progress: Progress | None = None) -> RecordReport:
    """Record a session in the topic convention, ground truth on /ground_truth/..."""
    if request.stops < 1:
        msg = f"--steps must be at least 1, got {request.stops}"
        raise InputError(msg)
    scene = Scene.from_world(load_world(request.world))
    waypoints = read_waypoints(request.route) if request.route is not None else None
    params = replace(request.params, effects=request.effects)
    body = params.robot.body
    per_stop = len(body.floor_pans_rad) + body.panorama_pans
    total = per_stop * request.stops
    meta = {"command": "sim record", "world": request.world, "seed": str(request.seed),
            "route": str(request.route or "random"), "stops": str(request.stops)}  # fmt: skip
    frames = 0
    rng = np.random.default_rng(request.seed)
    with SessionWriter(output, ImageFormat.JPEG, request.jpeg_quality, metadata=meta) as writer:
        camera = _camera(320, 240, request.radial_k1)
        for frame in record(scene, camera, request.stops, rng, waypoints, params):
            writer.write_frame(frame)
            frames += 1
            if on_progress is not None:
                on_progress(frames, total)
    return RecordReport(Path(output), frames, frames // per_stop)
