"""Another day in the same world: furniture moved and the lights changed (a world variant, in code).

A place-recognition query taken on another day sees the same walls, posters and bookcases, but
chairs pushed elsewhere, a bench shifted and other lighting. :func:`move_obstacles` moves named
obstacles (a shift and a turn about the outline's centroid); :func:`relight` scales each lamp and
the ambient light. Both are pure and return a new :class:`World`; the original is unchanged.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, replace

from imgnav.errors import InputError
from imgnav.sim.world import Obstacle, Point2, World


@dataclass(frozen=True, slots=True)
class Move:
    """How one obstacle moves: a shift (metres, world frame) and a turn about its centroid (radians, CCW)."""

    dx_m: float = 0.0
    dy_m: float = 0.0
    turn_rad: float = 0.0


def _moved(obstacle: Obstacle, move: Move) -> Obstacle:
    n = len(obstacle.polygon)
    cx = sum(p[0] for p in obstacle.polygon) / n
    cy = sum(p[1] for p in obstacle.polygon) / n
    c, s = math.cos(move.turn_rad), math.sin(move.turn_rad)
    points: list[Point2] = []
    for x, y in obstacle.polygon:
        rx, ry = x - cx, y - cy
        points.append((cx + c * rx - s * ry + move.dx_m, cy + s * rx + c * ry + move.dy_m))
    return replace(obstacle, polygon=tuple(points))


def move_obstacles(world: World, moves: Mapping[str, Move]) -> World:
    """``world`` with the obstacles named in ``moves`` shifted and turned (the others as they were).

    Raises:
        InputError: a name in ``moves`` is no obstacle of the world.
    """
    names = {o.name for o in world.obstacles}
    unknown = sorted(set(moves) - names)
    if unknown:
        msg = f"world {world.name!r} has no obstacle named {', '.join(map(repr, unknown))}"
        raise InputError(msg)
    obstacles = tuple(_moved(o, moves[o.name]) if o.name in moves else o for o in world.obstacles)
    return replace(world, obstacles=obstacles)


def relight(world: World, lamp_gains: Sequence[float], ambient_gain: float = 1.0) -> World:
    """``world`` with lamp ``i``'s intensity times ``lamp_gains[i]`` and the ambient light times ``ambient_gain``.

    Raises:
        InputError: ``lamp_gains`` does not list one gain per lamp, or a gain is negative.
    """
    if len(lamp_gains) != len(world.lights):
        msg = f"world {world.name!r} has {len(world.lights)} lights, got {len(lamp_gains)} gains"
        raise InputError(msg)
    if min((*lamp_gains, ambient_gain)) < 0.0:
        msg = "light gains must not be negative"
        raise InputError(msg)
    gains = zip(world.lights, lamp_gains, strict=True)
    lights = tuple(replace(lamp, intensity=lamp.intensity * g) for lamp, g in gains)
    return replace(world, lights=lights, ambient=world.ambient * ambient_gain)


__all__ = ["Move", "move_obstacles", "relight"]
