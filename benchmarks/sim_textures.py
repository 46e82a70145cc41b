"""Speed of the simulator's texturing: milliseconds per 76,800-point call (one 320x240 frame).

Every material kind and decal kind is sampled on a 320x240 grid (a 4 m x 3 m patch of surface, or
the whole decal), the way the renderer calls them; OpenCV is held to one thread, as in a one-core
render. The best of ``REPEATS`` calls is reported, after one warm-up call that fills the caches.
Nothing here is a unit test: run ``python benchmarks/sim_textures.py``.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import cv2
import numpy as np

from imgnav.sim.decals import decal_albedo
from imgnav.sim.textures import albedo
from imgnav.sim.world import Decal, DecalKind, Material, MaterialKind

WIDTH_PX, HEIGHT_PX = 320, 240
REPEATS = 20


def _best_ms(fn: Callable[[], object]) -> float:
    fn()
    times = []
    for _ in range(REPEATS):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return 1e3 * min(times)


def main() -> None:
    cv2.setNumThreads(1)
    u, v = np.meshgrid(np.linspace(2.0, 6.0, WIDTH_PX), np.linspace(3.0, 0.0, HEIGHT_PX))
    s, t = np.meshgrid(np.linspace(0.0, 1.0, WIDTH_PX), np.linspace(1.0, 0.0, HEIGHT_PX))
    u_m, v_m, s_, t_ = (a.ravel().astype(np.float32) for a in (u, v, s, t))
    rows: list[tuple[str, float]] = []
    for kind in MaterialKind:
        material = Material(kind, (0.5, 0.45, 0.4), seed=3)
        rows.append((f"material {kind}", _best_ms(lambda m=material: albedo(m, u_m, v_m))))
    for dkind in DecalKind:
        decal = Decal(dkind, 0.0, 0.6, 0.85, seed=7)
        rows.append((f"decal {dkind}", _best_ms(lambda d=decal: decal_albedo(d, s_, t_))))
    print(f"{'kind':24s} {'ms / 76,800 points':>20s}")
    for name, ms in rows:
        print(f"{name:24s} {ms:20.2f}")


if __name__ == "__main__":
    main()
