"""Pictures for the README: views from each built-in world and its top-down map (``make pictures``).

For each world: two poses, each at zero tilt (the panorama view) and at the 30 deg floor-view
tilt, with the true floor mask outlined in green, above the world's map with those poses marked.
"""

from __future__ import annotations

import math
from pathlib import Path

import cv2
import numpy as np

from imgnav.adapters.image_files import read_image, write_image
from imgnav.adapters.mcap import open_session
from imgnav.adapters.world_files import load_world
from imgnav.session import HeadAngles, Pose2D
from imgnav.sim.camera import Camera
from imgnav.sim.render import SensorEffects, render_view
from imgnav.sim.scene import Scene
from imgnav.sim.topdown import MapLayers, draw_map

OUT = Path(__file__).resolve().parent / "images"
ROOT = Path(__file__).resolve().parents[1]
POSES = {
    "lab": [Pose2D(1.5, 1.5, math.radians(20)), Pose2D(9.3, 2.2, math.radians(150))],
    "corridor-t": [Pose2D(7.5, 3.0, math.radians(90)), Pose2D(10.0, 10.5, math.radians(180))],
    "aibo-arena": [Pose2D(1.65, 1.55, math.radians(30)), Pose2D(3.8, 2.6, math.radians(200))],
    "office": [Pose2D(4.5, 1.6, math.radians(-80)), Pose2D(7.0, 5.6, math.radians(0))],
}
# office frames for the learned-beside-classical picture (floor-dev's licence keeps its photos out),
# (pose, tilt deg): the oak floor against the oak-panelled wall, the lounge rug, the meeting room's
# grey carpet through its door (a new floor material)
COMPARE = [(Pose2D(4.5, 1.2, math.radians(-90)), 15.0), (Pose2D(4.6, 3.4, math.radians(-60)), 30.0),
           (Pose2D(6.5, 5.6, math.radians(0)), 15.0)]  # fmt: skip


def _views(world: str) -> np.ndarray:
    scene = Scene.from_world(load_world(world))
    camera = Camera.default()
    rng = np.random.default_rng(0)
    tiles = []
    for pose in POSES[world]:
        for tilt in (0.0, 30.0):
            view = render_view(scene, camera, pose, HeadAngles(0.0, math.radians(tilt)), 0.4, SensorEffects(), rng)
            img = view.image.copy()
            contours, _ = cv2.findContours(view.floor_mask.astype(np.uint8), cv2.RETR_EXTERNAL, cv2.CHAIN_APPROX_NONE)
            cv2.drawContours(img, contours, -1, (0, 255, 0), 1)
            label = f"({pose.x_m:.1f}, {pose.y_m:.1f}, {math.degrees(pose.yaw_rad):.0f} deg) tilt {tilt:.0f}"
            cv2.putText(img, label, (4, 14), cv2.FONT_HERSHEY_SIMPLEX, 0.4, (255, 255, 255), 1, cv2.LINE_AA)
            tiles.append(img)
    return np.hstack(tiles)


def _sheet(world: str) -> np.ndarray:
    views = _views(world)
    w = load_world(world)
    maps = [draw_map(w, MapLayers(robot=pose)) for pose in POSES[world][:1]]
    top_down = maps[0]
    scale = min(1.0, views.shape[1] / top_down.shape[1], 360 / top_down.shape[0])
    top_down = cv2.resize(top_down, None, fx=scale, fy=scale, interpolation=cv2.INTER_AREA)
    canvas = np.full((views.shape[0] + top_down.shape[0], views.shape[1], 3), 255, dtype=np.uint8)
    canvas[: views.shape[0]] = views
    canvas[views.shape[0] :, : top_down.shape[1]] = top_down
    return canvas


def _perception_pictures() -> None:
    """The polar plot of one lab-teach stop, and the worst simulator segmentations."""
    import tempfile

    from imgnav.api.evaluate import eval_segment_sessions
    from imgnav.api.perception import HorizonOptions, SegmentOptions, horizons_inputs

    runs = sorted((ROOT / "sample_runs").glob("*.mcap"))
    with tempfile.TemporaryDirectory() as tmp:
        report = horizons_inputs([ROOT / "sample_runs" / "lab-teach.mcap"], Path(tmp), HorizonOptions())
        stop = report.stops[12]
        print(write_image(OUT / "polar-lab-teach.png", read_image(stop.picture).image))
        worst = eval_segment_sessions(runs, SegmentOptions(floor_views_only=True), Path(tmp) / "worst", 4)
        tiles = [read_image(p).image for p in worst.worst]
        sheet = np.vstack([np.hstack(tiles[:2]), np.hstack(tiles[2:])])
        print(write_image(OUT / "sim-worst-segmentations.png", sheet))


def _learned_vs_classical() -> None:
    """Three office views: the classical floor (left) beside the learned one (right); the true boundary yellow."""
    from imgnav.params import FloorMethod
    from imgnav.perception.floor import segment_floor
    from imgnav.perception.overlay import overlay_floor

    scene, camera, rng = Scene.from_world(load_world("office")), Camera.default(), np.random.default_rng(0)
    rows = []
    for pose, tilt_deg in COMPARE:
        view = render_view(scene, camera, pose, HeadAngles(0.0, math.radians(tilt_deg)), 0.4, SensorEffects(), rng)
        truth = view.floor_mask
        tiles = []
        for method in (FloorMethod.CLASSICAL, FloorMethod.LEARNED):
            mask = segment_floor(view.image, None, method=method).mask
            iou = float((mask & truth).sum() / max((mask | truth).sum(), 1))
            tile = overlay_floor(view.image, mask, label=f"{method}: IoU {iou:.2f}")
            tile[truth ^ np.roll(truth, 1, axis=0)] = (0, 255, 255)
            tiles.append(tile)
        rows.append(np.hstack(tiles))
    print(write_image(OUT / "learned-vs-classical.png", np.vstack(rows)))


def main() -> None:
    for world in POSES:
        print(write_image(OUT / f"{world}.png", _sheet(world)))
    run = ROOT / "sample_runs" / "lab-teach.mcap"
    if run.exists():
        truth, odom = open_session(run).trajectories()
        print(write_image(OUT / "lab-teach-map.png", draw_map(load_world("lab"), MapLayers(truth, odom))))
        _perception_pictures()
    _learned_vs_classical()


if __name__ == "__main__":
    main()
