"""Generate the bundled sample run: a short drive down a textured corridor, imported as a session.

Writes ``sample_runs/synthetic-corridor/`` (PNG frames, ``calib.yaml``, ``poses.csv``) and imports
it with ``imgnav session import`` into ``sample_runs/synthetic-corridor.mcap``. The pictures come
from a small ray caster (tiled floor, noisy painted walls, a door and posters) so that later stages
have texture to work on; the full simulator with ground truth is ``imgnav sim``.

Usage: ``python sample_runs/make_sample_runs.py [--frames N]``
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.config_files import save_calibration
from imgnav.adapters.image_files import write_image
from imgnav.api.session import import_session
from imgnav.session import CameraCalibration

HERE = Path(__file__).resolve().parent
WIDTH, HEIGHT = 320, 240
CAMERA_HEIGHT_M = 0.40
HALF_WIDTH_M = 1.0  # corridor walls at y = +-1 m
WALL_HEIGHT_M = 2.5


def _noise(rng: np.random.Generator, size: int) -> NDArray[np.float64]:
    """Low-frequency value noise on a 1-D lookup table (paint blotches along a wall)."""
    coarse = rng.random(size // 16 + 2)
    return np.interp(np.arange(size) / 16.0, np.arange(coarse.size), coarse)


def render(
    calib: CameraCalibration, x_m: float, yaw_rad: float, tilt_rad: float, rng: np.random.Generator
) -> NDArray[np.uint8]:
    """Ray-cast one BGR frame of the corridor from the robot at (x_m, 0) heading yaw_rad."""
    u, v = np.meshgrid(np.arange(WIDTH), np.arange(HEIGHT))
    rays = np.stack([(u - calib.cx) / calib.fx, (v - calib.cy) / calib.fy, np.ones_like(u, dtype=float)], -1)
    ct, st = math.cos(tilt_rad), math.sin(tilt_rad)
    fwd = rays[..., 2] * ct - rays[..., 1] * st  # camera z/y to robot x (forward) / z (up), tilted down
    up = -rays[..., 1] * ct - rays[..., 2] * st
    left = -rays[..., 0]
    cy, sy = math.cos(yaw_rad), math.sin(yaw_rad)
    dx, dy, dz = fwd * cy - left * sy, fwd * sy + left * cy, up
    with np.errstate(divide="ignore", invalid="ignore"):
        t_floor = np.where(dz < 0, CAMERA_HEIGHT_M / -dz, np.inf)
        t_ceil = np.where(dz > 0, (WALL_HEIGHT_M - CAMERA_HEIGHT_M) / dz, np.inf)
        t_wall = np.where(dy != 0, (np.sign(dy) * HALF_WIDTH_M) / dy, np.inf)
    t = np.minimum(np.minimum(t_floor, t_ceil), t_wall)
    px, pz = x_m + t * dx, CAMERA_HEIGHT_M + t * dz
    img = np.zeros((HEIGHT, WIDTH, 3))
    floor = t == t_floor
    tiles = ((np.floor(px * 2.5) + np.floor((t * dy) * 2.5)) % 2)[floor]
    img[floor] = np.where(tiles[:, None] > 0, [150, 160, 170], [95, 105, 120])
    wall = t == t_wall
    blotch = _noise(rng, 4096)[np.clip((px[wall] * 40).astype(int) % 4096, 0, 4095)]
    img[wall] = np.array([170, 200, 215]) * (0.8 + 0.25 * blotch[:, None])
    door = wall & (np.abs((px % 6.0) - 3.0) < 0.45) & (pz < 2.0)
    img[door] = [40, 70, 110]
    poster = wall & (np.abs((px % 4.0) - 1.0) < 0.3) & (np.abs(pz - 1.5) < 0.3)
    img[poster] = rng.integers(0, 256, (int(poster.sum()), 3))
    img[wall & (pz < 0.1)] = [60, 60, 60]  # skirting board
    img[t == t_ceil] = [225, 225, 225]
    shade = np.clip(1.3 - 0.06 * np.nan_to_num(t, posinf=20.0), 0.35, 1.0)
    return np.clip(img * shade[..., None] + rng.normal(0, 2.0, img.shape), 0, 255).astype(np.uint8)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--frames", type=int, default=24)
    args = parser.parse_args()
    rng = np.random.default_rng(7)
    calib = CameraCalibration.from_fov(WIDTH, HEIGHT, math.radians(50.0))
    folder = HERE / "synthetic-corridor"
    (folder / "images").mkdir(parents=True, exist_ok=True)
    save_calibration(calib, folder / "calib.yaml")
    rows = ["frame_id,x_m,y_m,yaw_rad,stamp_ns,pan_rad,tilt_rad"]
    for i in range(args.frames):
        x, yaw = 0.25 * i, 0.05 * math.sin(i / 3.0)
        tilt = math.radians(30.0) if i % 2 == 0 else 0.0  # floor view, then zero-tilt view ([S08] Fig. 3)
        name = f"frame_{i:04d}"
        write_image(folder / "images" / f"{name}.png", render(calib, x, yaw, tilt, rng))
        rows.append(f"{name},{x:.4f},0.0,{yaw:.6f},{1_700_000_000_000_000_000 + i * 250_000_000},0.0,{tilt:.6f}")
    (folder / "poses.csv").write_text("\n".join(rows) + "\n")
    report = import_session(
        folder / "images", HERE / "synthetic-corridor.mcap", folder / "calib.yaml", folder / "poses.csv"
    )
    print(f"wrote {report.frames} frames to {report.output}")


if __name__ == "__main__":
    main()
