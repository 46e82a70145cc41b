"""A world prepared for rendering: face arrays, materials by index, tops, decals by wall."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.sim.geometry import FaceKind, Faces, faces_from_world, station_obstacle
from imgnav.sim.world import Decal, DecalKind, Material, Obstacle, World


@dataclass(frozen=True, slots=True, eq=False)
class Scene:
    """Precomputed, read-only view of a world for the ray caster.

    Attributes:
        world: the world.
        faces: every vertical face.
        materials: distinct materials; ``face_material[i]`` indexes it.
        face_material: (S,) int32.
        face_length_m: (S,) float64 segment lengths.
        tops: obstacles lower than a camera could look down on (with the station), with
            material indices.
        decals: per wall index, its decals; the station's marker is ``station_decal``.
    """

    world: World
    faces: Faces
    materials: tuple[Material, ...]
    face_material: NDArray[np.int32]
    face_length_m: NDArray[np.float64]
    tops: tuple[tuple[Obstacle, int], ...]
    decals: dict[int, tuple[Decal, ...]]
    station_decal: Decal | None
    floor_material: int
    ceiling_material: int
    region_materials: tuple[int, ...]

    @staticmethod
    def from_world(world: World) -> Scene:
        faces = faces_from_world(world)
        index: dict[Material, int] = {}

        def idx(m: Material) -> int:
            return index.setdefault(m, len(index))

        face_material = np.array([idx(m) for m in faces.materials], dtype=np.int32)
        floor, ceiling = idx(world.floor), idx(world.ceiling)
        regions = tuple(idx(r.material) for r in world.floor_regions)
        obstacles = list(world.obstacles)
        station = station_obstacle(world)
        if station is not None:
            obstacles.append(station)
        tops = tuple((ob, idx(ob.material)) for ob in obstacles)
        decals = {i: w.decals for i, w in enumerate(world.walls) if w.decals}
        st = world.station
        marker = None
        if st is not None:
            marker = Decal(DecalKind.STATION, 0.0, st.size_m, st.height_m * 0.9, st.height_m * 0.05, st.marker_id)
        return Scene(
            world=world,
            faces=faces,
            materials=tuple(index),
            face_material=face_material,
            face_length_m=np.hypot(*(faces.b - faces.a).T) if len(faces) else np.zeros(0),
            tops=tops,
            decals=decals,
            station_decal=marker,
            floor_material=floor,
            ceiling_material=ceiling,
            region_materials=regions,
        )

    def is_station_face(self, face: int) -> bool:
        return int(self.faces.kind[face]) == FaceKind.STATION
