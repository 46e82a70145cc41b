"""World files (TOML) to :class:`World`: every error names the file and the field.

Layout (degrees only here, at the config edge)::

    name = "lab"                 description = "..."       ceiling_m = 2.7
    ambient = 0.45               start = [x, y, yaw_deg]
    floor = "tiles"              ceiling = "panels"        # names of [materials.*]
    [materials.NAME]             kind, color = [r, g, b], color2, scale_m, seed
    [[walls]]                    points = [[x, y], ...], material, skirting_m, skirting_color
      [[walls.decals]]           kind, at_m, width_m, height_m, bottom_m, seed, text
    [[obstacles]]                name, height_m, material, and polygon = [[x, y], ...]
                                 or box = [cx, cy, size_x, size_y, yaw_deg]
    [[floor_regions]]            polygon, material
    [[lights]]                   position = [x, y, z], intensity, falloff_per_m2
    [station]                    position = [x, y], yaw_deg, size_m, height_m, marker_id
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from dataclasses import replace
from typing import TypeVar

from imgnav.errors import ConfigError
from imgnav.session.config_values import describe, float_value, int_value, reject_unknown, str_value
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
    Station,
    Wall,
    World,
)

_T = TypeVar("_T")
_WORLD_KEYS = (
    "name", "description", "ceiling_m", "ambient", "start", "floor", "ceiling", "materials", "walls",
    "obstacles", "floor_regions", "lights", "station",
)  # fmt: skip


class _Ctx:
    """The file name and the path to the current field, for messages."""

    def __init__(self, source: str) -> None:
        self.source = source

    def fail(self, key: str, what: str) -> ConfigError:
        return ConfigError(f"{self.source}: '{key}' {what}")

    def table(self, value: object, key: str, allowed: tuple[str, ...]) -> Mapping[str, object]:
        if not isinstance(value, Mapping):
            raise self.fail(key, f"must be a table, got {describe(value)}")
        reject_unknown(value, allowed, self.source, prefix=f"{key}.", error=ConfigError)
        return value

    def num(self, data: Mapping[str, object], key: str, path: str, default: float | None = None) -> float:
        if key not in data:
            if default is None:
                raise self.fail(f"{path}.{key}", "is required")
            return default
        return float_value(data[key], f"{path}.{key}", self.source, error=ConfigError)

    def text(self, data: Mapping[str, object], key: str, path: str, default: str | None = None) -> str:
        if key not in data:
            if default is None:
                raise self.fail(f"{path}.{key}", "is required")
            return default
        return str_value(data[key], f"{path}.{key}", self.source, error=ConfigError)

    def numbers(self, value: object, key: str, count: int | None = None) -> tuple[float, ...]:
        if not isinstance(value, list | tuple) or (count is not None and len(value) != count):
            size = f"{count} numbers" if count else "a list of numbers"
            raise self.fail(key, f"must be {size}, got {describe(value)}")
        return tuple(float_value(v, f"{key}[{i}]", self.source, error=ConfigError) for i, v in enumerate(value))

    def points(self, value: object, key: str, minimum: int) -> tuple[Point2, ...]:
        if not isinstance(value, list | tuple) or len(value) < minimum:
            raise self.fail(key, f"must list at least {minimum} [x, y] points, got {describe(value)}")
        pts = [self.numbers(p, f"{key}[{i}]", 2) for i, p in enumerate(value)]
        return tuple((p[0], p[1]) for p in pts)

    def items(self, data: Mapping[str, object], key: str) -> list[object]:
        value = data.get(key, [])
        if not isinstance(value, list):
            raise self.fail(key, f"must be an array of tables, got {describe(value)}")
        return value

    def choice(self, enum: Callable[[str], _T], value: str, key: str, names: list[str]) -> _T:
        try:
            return enum(value)
        except ValueError:
            raise self.fail(key, f"is '{value}'; expected one of {', '.join(names)}") from None


def _color(ctx: _Ctx, value: object, key: str) -> Color:
    r, g, b = ctx.numbers(value, key, 3)
    if not all(0.0 <= c <= 1.0 for c in (r, g, b)):
        raise ctx.fail(key, f"components must lie in [0, 1], got {[r, g, b]}")
    return (r, g, b)


def _material(ctx: _Ctx, value: object, key: str) -> Material:
    data = ctx.table(value, key, ("kind", "color", "color2", "scale_m", "seed"))
    kind = ctx.choice(MaterialKind, ctx.text(data, "kind", key), f"{key}.kind", [k.value for k in MaterialKind])
    color2 = _color(ctx, data["color2"], f"{key}.color2") if "color2" in data else (0.2, 0.2, 0.2)
    seed = int_value(data.get("seed", 0), f"{key}.seed", ctx.source, error=ConfigError)
    scale = ctx.num(data, "scale_m", key, 0.5)
    if scale <= 0:
        raise ctx.fail(f"{key}.scale_m", f"must be positive, got {scale}")
    if "color" not in data:
        raise ctx.fail(f"{key}.color", "is required")
    return Material(kind, _color(ctx, data["color"], f"{key}.color"), color2, scale, seed)


def _ref(ctx: _Ctx, materials: Mapping[str, Material], data: Mapping[str, object], path: str) -> Material:
    name = ctx.text(data, "material", path)
    if name not in materials:
        raise ctx.fail(f"{path}.material", f"names no material '{name}'; defined: {', '.join(sorted(materials))}")
    return materials[name]


def _decal(ctx: _Ctx, value: object, key: str) -> Decal:
    data = ctx.table(value, key, ("kind", "at_m", "width_m", "height_m", "bottom_m", "seed", "text"))
    kind = ctx.choice(DecalKind, ctx.text(data, "kind", key), f"{key}.kind", [k.value for k in DecalKind])
    width, height = ctx.num(data, "width_m", key), ctx.num(data, "height_m", key)
    if width <= 0 or height <= 0:
        raise ctx.fail(key, f"width_m and height_m must be positive, got {width} x {height}")
    seed = int_value(data.get("seed", 0), f"{key}.seed", ctx.source, error=ConfigError)
    return Decal(kind, ctx.num(data, "at_m", key), width, height, ctx.num(data, "bottom_m", key, 0.0), seed,
                 ctx.text(data, "text", key, ""))  # fmt: skip


def _wall(ctx: _Ctx, materials: Mapping[str, Material], value: object, key: str) -> Wall:
    data = ctx.table(value, key, ("points", "material", "skirting_m", "skirting_color", "decals", "dado", "dado_m"))
    skirting_color = None
    if "skirting_color" in data:
        skirting_color = _color(ctx, data["skirting_color"], f"{key}.skirting_color")
    decals = tuple(_decal(ctx, d, f"{key}.decals[{i}]") for i, d in enumerate(ctx.items(data, "decals")))
    wall = Wall(ctx.points(data.get("points"), f"{key}.points", 2), _ref(ctx, materials, data, key),
                ctx.num(data, "skirting_m", key, 0.10), decals=decals)  # fmt: skip
    if skirting_color is not None:
        wall = replace(wall, skirting_color=skirting_color)
    if "dado" in data:
        dado = _ref(ctx, materials, {"material": data["dado"]}, f"{key}.dado")
        wall = replace(wall, dado=dado, dado_m=ctx.num(data, "dado_m", key, 1.2))
    return wall


def _box(ctx: _Ctx, value: object, key: str) -> tuple[Point2, ...]:
    cx, cy, sx, sy, yaw_deg = ctx.numbers(value, key, 5)
    if sx <= 0 or sy <= 0:
        raise ctx.fail(key, f"sizes must be positive, got {sx} x {sy}")
    c, s = math.cos(math.radians(yaw_deg)), math.sin(math.radians(yaw_deg))
    corners = [(sx / 2, -sy / 2), (sx / 2, sy / 2), (-sx / 2, sy / 2), (-sx / 2, -sy / 2)]
    return tuple((cx + c * x - s * y, cy + s * x + c * y) for x, y in corners)


def _obstacle(ctx: _Ctx, materials: Mapping[str, Material], value: object, key: str) -> Obstacle:
    data = ctx.table(value, key, ("name", "polygon", "box", "height_m", "material"))
    if ("polygon" in data) == ("box" in data):
        raise ctx.fail(key, "needs exactly one of 'polygon' or 'box'")
    poly = (
        ctx.points(data["polygon"], f"{key}.polygon", 3) if "polygon" in data else _box(ctx, data["box"], f"{key}.box")
    )
    height = ctx.num(data, "height_m", key)
    if height <= 0:
        raise ctx.fail(f"{key}.height_m", f"must be positive, got {height}")
    return Obstacle(ctx.text(data, "name", key, "obstacle"), poly, height, _ref(ctx, materials, data, key))


def _region(ctx: _Ctx, materials: Mapping[str, Material], value: object, key: str) -> FloorRegion:
    data = ctx.table(value, key, ("polygon", "material"))
    return FloorRegion(ctx.points(data.get("polygon"), f"{key}.polygon", 3), _ref(ctx, materials, data, key))


def _light(ctx: _Ctx, value: object, key: str) -> Light:
    data = ctx.table(value, key, ("position", "intensity", "falloff_per_m2"))
    x, y, z = ctx.numbers(data.get("position"), f"{key}.position", 3)
    return Light((x, y, z), ctx.num(data, "intensity", key, 1.0), ctx.num(data, "falloff_per_m2", key, 0.05))


def _station(ctx: _Ctx, value: object) -> Station:
    data = ctx.table(value, "station", ("position", "yaw_deg", "size_m", "height_m", "marker_id"))
    x, y = ctx.numbers(data.get("position"), "station.position", 2)
    marker = int_value(data.get("marker_id", 7), "station.marker_id", ctx.source, error=ConfigError)
    yaw = math.radians(ctx.num(data, "yaw_deg", "station", 0.0))
    size, height = ctx.num(data, "size_m", "station", 0.40), ctx.num(data, "height_m", "station", 0.35)
    return Station((x, y), yaw, size, height, marker)


def world_from_dict(data: Mapping[str, object], source: str) -> World:
    """Build a world from a parsed world file; raises ConfigError naming the field at fault."""
    ctx = _Ctx(source)
    reject_unknown(data, _WORLD_KEYS, source, error=ConfigError)
    mats = data.get("materials", {})
    if not isinstance(mats, Mapping) or not mats:
        raise ctx.fail("materials", "must be a table of named materials")
    materials = {str(k): _material(ctx, v, f"materials.{k}") for k, v in mats.items()}
    walls = tuple(_wall(ctx, materials, w, f"walls[{i}]") for i, w in enumerate(ctx.items(data, "walls")))
    if not walls:
        raise ctx.fail("walls", "must list at least one wall")
    x, y, yaw_deg = ctx.numbers(data.get("start", [0.0, 0.0, 0.0]), "start", 3)
    obstacles, regions = ctx.items(data, "obstacles"), ctx.items(data, "floor_regions")
    return World(
        name=ctx.text(data, "name", "world"),
        description=ctx.text(data, "description", "world", ""),
        walls=walls,
        floor=_ref(ctx, materials, {"material": data.get("floor")}, "floor"),
        ceiling=_ref(ctx, materials, {"material": data.get("ceiling")}, "ceiling"),
        obstacles=tuple(_obstacle(ctx, materials, o, f"obstacles[{i}]") for i, o in enumerate(obstacles)),
        floor_regions=tuple(_region(ctx, materials, r, f"floor_regions[{i}]") for i, r in enumerate(regions)),
        ceiling_m=ctx.num(data, "ceiling_m", "world", 2.6),
        lights=tuple(_light(ctx, li, f"lights[{i}]") for i, li in enumerate(ctx.items(data, "lights"))),
        ambient=ctx.num(data, "ambient", "world", 0.45),
        station=_station(ctx, data["station"]) if "station" in data else None,
        start=(x, y, math.radians(yaw_deg)),
    )
