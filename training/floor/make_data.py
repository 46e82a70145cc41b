"""Render the learned floor's training and validation sets from randomised simulator rooms.

Every sample is its own random room and camera (``imgnav.sim.randomise``), rendered at one of
several aspect ratios (landscape, wide, portrait) and resized to the network's input, so that
photos of any shape see the same squeeze at inference. Labels are the renderer's true floor masks.

    python training/floor/make_data.py --count 8000 --split train -o out/floor-data
"""

from __future__ import annotations

import argparse
import os
import time
from multiprocessing import Pool
from pathlib import Path

import cv2
import numpy as np

from imgnav.sim.randomise import random_view, random_world, render_sample

INPUT_WH = (160, 128)  # the network's input (width, height); both multiples of 32
_SHAPES = ((160, 120), (160, 120), (160, 120), (176, 99), (90, 160))  # rendered (width, height)
_SPLIT_SEED = {"train": 21_000, "val": 21_001, "tiny": 21_002}  # disjoint streams per split


def sample(args: tuple[int, int]) -> tuple[np.ndarray, np.ndarray]:
    """One (image, mask) at INPUT_WH from seed ``(split seed, index)``."""
    split_seed, index = args
    rng = np.random.default_rng([split_seed, index])
    world = random_world(rng)
    size = _SHAPES[int(rng.integers(len(_SHAPES)))]
    image, mask = render_sample(world, random_view(rng, world, size_px=size), rng)
    image = cv2.resize(image, INPUT_WH, interpolation=cv2.INTER_AREA)
    mask = cv2.resize(mask.astype(np.uint8), INPUT_WH, interpolation=cv2.INTER_NEAREST)
    return image, mask


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__)
    parser.add_argument("--count", type=int, required=True)
    parser.add_argument("--split", choices=sorted(_SPLIT_SEED), required=True)
    parser.add_argument("-o", "--out", type=Path, required=True)
    parser.add_argument("--jobs", type=int, default=os.cpu_count() or 1)
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    start = time.perf_counter()
    jobs = [(_SPLIT_SEED[args.split], i) for i in range(args.count)]
    with Pool(args.jobs) as pool:
        pairs = pool.map(sample, jobs, chunksize=16)
    images = np.stack([p[0] for p in pairs])
    masks = np.stack([p[1] for p in pairs])
    target = args.out / f"{args.split}.npz"
    tmp = target.with_suffix(".partial.npz")
    np.savez(tmp, images=images, masks=masks)
    tmp.replace(target)
    print(f"{args.split}: {args.count} samples, floor {masks.mean():.3f} of pixels, "
          f"{time.perf_counter() - start:.0f} s -> {target}")


if __name__ == "__main__":
    main()
