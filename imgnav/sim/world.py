"""The world model: walls, obstacles, floors, materials, decorations, lights, a charging station.

Coordinates: world frame, x east, y north, z up, metres; angles in radians (CCW from +x).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from enum import StrEnum

Point2 = tuple[float, float]
Color = tuple[float, float, float]  # linear RGB albedo in [0, 1]


class MaterialKind(StrEnum):
    """Procedural surface patterns (see ``imgnav.sim.textures``)."""

    TILES = "tiles"  # square floor tiles with grout lines, per-tile tint
    WOOD = "wood"  # planks with grain
    CARPET = "carpet"  # fine fibre noise with low-frequency tint
    PAINT = "paint"  # painted plaster: low-frequency blotches (texture-poor walls)
    CONCRETE = "concrete"  # speckled grey
    CEILING = "ceiling"  # suspended ceiling panels
    LAMINATE = "laminate"  # desk/cabinet tops and sides: faint streaks
    FABRIC = "fabric"  # chair upholstery: woven pattern
    METAL = "metal"  # brushed metal cabinets with panel seams
    BOOKS = "books"  # a bookcase face: shelves scale_m apart, full of spines


class DecalKind(StrEnum):
    """Things hung on or set into a wall."""

    DOOR = "door"
    POSTER = "poster"
    NOTICE_BOARD = "notice_board"
    SIGN = "sign"  # text and a shape
    STATION = "station"  # the charging-station marker


@dataclass(frozen=True, slots=True)
class Material:
    """A surface pattern.

    Attributes:
        kind: which pattern.
        color: main albedo (linear RGB, 0..1).
        color2: secondary albedo (grout, grain, second tile colour...).
        scale_m: the pattern's size (tile edge, plank width, blotch size).
        seed: varies the pattern between surfaces of one kind.
    """

    kind: MaterialKind
    color: Color
    color2: Color = (0.2, 0.2, 0.2)
    scale_m: float = 0.5
    seed: int = 0


@dataclass(frozen=True, slots=True)
class Decal:
    """A rectangle on a wall polyline: a door, poster, notice board, sign or station marker.

    Attributes:
        kind: what it is.
        at_m: distance along the wall polyline where its left edge starts (seen from the room).
        width_m, height_m: its size.
        bottom_m: height of its lower edge above the floor.
        seed: varies posters and notice boards.
        text: the words on a sign or poster.
    """

    kind: DecalKind
    at_m: float
    width_m: float
    height_m: float
    bottom_m: float = 0.0
    seed: int = 0
    text: str = ""


@dataclass(frozen=True, slots=True)
class Wall:
    """A wall polyline from floor to ceiling.

    Attributes:
        points: (x, y) vertices, metres; consecutive pairs are segments.
        material: the wall's paint or panelling.
        skirting_m: height of the skirting board (0 for none).
        skirting_color: its albedo.
        decals: doors, posters, signs along it.
        dado: material of the wall's lower part (tiles or panelling in corridors), or None.
        dado_m: height of that lower part.
    """

    points: tuple[Point2, ...]
    material: Material
    skirting_m: float = 0.10
    skirting_color: Color = (0.25, 0.22, 0.2)
    decals: tuple[Decal, ...] = ()
    dado: Material | None = None
    dado_m: float = 0.0


@dataclass(frozen=True, slots=True)
class Obstacle:
    """An extruded polygon standing on the floor (desk, chair, cabinet, pillar).

    Attributes:
        name: what it is, for maps and messages.
        polygon: (x, y) vertices, counter-clockwise or clockwise, metres.
        height_m: its height.
        material: its sides' and top's pattern.
    """

    name: str
    polygon: tuple[Point2, ...]
    height_m: float
    material: Material


@dataclass(frozen=True, slots=True)
class FloorRegion:
    """A polygon of floor with its own material (a room whose floor differs)."""

    polygon: tuple[Point2, ...]
    material: Material


@dataclass(frozen=True, slots=True)
class Light:
    """A point light: position (m), intensity (albedo-scaled), distance fall-off."""

    position: tuple[float, float, float]
    intensity: float = 1.0
    falloff_per_m2: float = 0.05  # I / (1 + k d^2)


@dataclass(frozen=True, slots=True)
class Station:
    """The charging station: a marked box on the floor, facing ``yaw_rad`` ([M07] III-C)."""

    position: Point2
    yaw_rad: float
    size_m: float = 0.40
    height_m: float = 0.35
    marker_id: int = 7


@dataclass(frozen=True, slots=True)
class World:
    """One indoor environment.

    Attributes:
        name: short name (``lab``).
        description: one line for ``imgnav sim worlds``.
        walls: wall polylines.
        obstacles: obstacles on the floor.
        floor: the default floor material.
        floor_regions: polygons with another floor material (checked in order; first wins).
        ceiling_m: ceiling height.
        ceiling: the ceiling material.
        lights: point lights.
        ambient: ambient light level.
        station: the charging station, if any.
        start: (x, y, yaw) where recordings start.
    """

    name: str
    walls: tuple[Wall, ...]
    floor: Material
    ceiling: Material
    description: str = ""
    obstacles: tuple[Obstacle, ...] = ()
    floor_regions: tuple[FloorRegion, ...] = ()
    ceiling_m: float = 2.6
    lights: tuple[Light, ...] = field(default=())
    ambient: float = 0.45
    station: Station | None = None
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)

    def bounds(self) -> tuple[float, float, float, float]:
        """(min x, min y, max x, max y) of every wall vertex, metres."""
        xs = [p[0] for w in self.walls for p in w.points]
        ys = [p[1] for w in self.walls for p in w.points]
        return (min(xs), min(ys), max(xs), max(ys))
