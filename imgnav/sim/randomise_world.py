"""Domain randomisation's rooms: random outlines, materials, decals, furniture, floor changes and lights.

Holds :func:`random_world` (one random room: a rectangle, L shape or corridor with its walls,
skirting, dados and decals, furniture boxes, rugs and material changes on the floor, and point
lights) and :func:`random_material`, with the outline helpers the camera placement in
:mod:`imgnav.sim.randomise` shares (``_random_point``, ``_inside``). Walls take the floor's colour
on purpose now and then: the case colour models get wrong. Everything is a pure function of the
``numpy.random.Generator`` passed in.
"""

from __future__ import annotations

import itertools
import math

import numpy as np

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


__all__ = ["random_material", "random_world"]
