"""Procedural surface albedo: hash-based value noise and one pattern per ``MaterialKind``.

Surface coordinates are metres: floors, ceilings and obstacle tops use (u, v) = (world x, world y);
walls and obstacle sides use u = distance along the outline and v = height z. Every pattern is a
pure function of (material, u, v): no state, no caches, deterministic given ``material.seed``.

Detail finer than about 1 cm is avoided on purpose: at 320x240 it would only alias into per-pixel
noise. Decals (doors, posters, signs) live in ``imgnav.sim.decals``.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError
from imgnav.sim.fixtures.books import books
from imgnav.sim.fixtures.furniture import fabric_fixtures, laminate_fixtures, metal_fixtures
from imgnav.sim.fixtures.walls import paint_fixtures
from imgnav.sim.world import Color, Material, MaterialKind

F32 = NDArray[np.float32]

_HASH_X = np.uint32(0x8DA6B343)  # odd multipliers with good bit mixing (xxHash / Murmur family)
_HASH_Y = np.uint32(0xD8163841)
_HASH_MIX = np.uint32(0x85EBCA6B)
_SEED_MIX = 0x9E3779B9


def _seed_offset(seed: int) -> np.uint32:
    return np.uint32((seed * _SEED_MIX + 0x632BE5AB) & 0xFFFFFFFF)


def _finalise(h: NDArray[np.uint32]) -> F32:
    h = h ^ (h >> np.uint32(15))
    h *= _HASH_MIX
    h ^= h >> np.uint32(13)
    h *= _HASH_X
    h ^= h >> np.uint32(16)
    return (h >> np.uint32(8)).astype(np.float32) * np.float32(1.0 / (1 << 24))


def cell_hash(ix: NDArray[np.int32], iy: NDArray[np.int32], seed: int) -> F32:
    """A uniform pseudo-random number per integer lattice cell.

    Args:
        ix, iy: (N,) int32 cell indices.
        seed: varies the numbers.

    Returns:
        (N,) float32 in [0, 1), a pure function of (ix, iy, seed).
    """
    hx = ix.astype(np.int32).view(np.uint32) * _HASH_X + _seed_offset(seed)
    return _finalise(hx ^ (iy.astype(np.int32).view(np.uint32) * _HASH_Y))


_LATTICE = 256  # lattice cells per noise period; octave k of a pattern repeats every 256 / f / 2**k metres


@lru_cache(maxsize=64)
def _lattice(seed: int) -> F32:
    """One noise period of ``cell_hash`` values, wrap-padded by 1 before and 3 after, read-only.

    The padding lets bicubic lookups at wrapped coordinates in [1, 257) skip OpenCV's slow border path.
    """
    iy, ix = np.mgrid[0:_LATTICE, 0:_LATTICE].astype(np.int32)
    table = cell_hash(ix.ravel(), iy.ravel(), seed).reshape(_LATTICE, _LATTICE)
    padded = np.ascontiguousarray(np.pad(table, (1, 3), mode="wrap"))
    padded.setflags(write=False)
    return padded


def _wrapped(x: F32) -> F32:
    period = np.float32(_LATTICE)
    out: F32 = x - period * np.floor(x * np.float32(1.0 / _LATTICE)) + np.float32(1.0)
    return out


def _noise_octave(x: F32, y: F32, seed: int) -> F32:
    """Bicubic interpolation of the hashed lattice at (x, y); cv2.remap does it in one C++ pass."""
    n = x.shape[0]
    rows = max(1, -(-n // _LATTICE))  # remap maps are 2-D with sides below 32767
    maps = np.zeros((2, rows * _LATTICE), dtype=np.float32)
    maps[0, :n] = _wrapped(x)
    maps[1, :n] = _wrapped(y)
    mx, my = maps[0].reshape(rows, _LATTICE), maps[1].reshape(rows, _LATTICE)
    out = cv2.remap(_lattice(seed), mx, my, cv2.INTER_CUBIC, borderMode=cv2.BORDER_REPLICATE)
    return np.asarray(out, dtype=np.float32).ravel()[:n]


def value_noise(x: NDArray[np.floating], y: NDArray[np.floating], seed: int, octaves: int = 1) -> F32:
    """Fractal value noise: a hashed integer lattice, smoothstep-interpolated, summed over octaves.

    Octave k samples the lattice at ``2**k`` times the input frequency with weight ``0.5**k``; the
    sum is normalised so the result stays in [-1, 1] with mean about 0.

    Args:
        x, y: (N,) lattice coordinates (a position in metres times a frequency in 1/m).
        seed: varies the pattern; octave k uses ``seed + k``.
        octaves: number of octaves, >= 1.

    Returns:
        (N,) float32 in [-1, 1].
    """
    xf, yf = np.asarray(x, dtype=np.float32), np.asarray(y, dtype=np.float32)
    total = np.zeros(xf.shape, dtype=np.float32)
    weight_sum = 0.0
    for k in range(max(1, octaves)):
        scale, weight = np.float32(2.0**k), np.float32(0.5**k)
        total += weight * _noise_octave(xf * scale + np.float32(17.3 * k), yf * scale, seed + k)
        weight_sum += float(weight)
    out: F32 = np.clip(total * np.float32(2.0 / weight_sum) - np.float32(1.0), -1.0, 1.0)
    return out


def _rgb(color: Color) -> F32:
    return np.asarray(color, dtype=np.float32)[None, :]


def _shade(color: Color, shade: F32) -> F32:
    return _rgb(color) * shade[:, None]


def _mix(color: Color, color2: Color, w: F32) -> F32:
    a, b = _rgb(color), _rgb(color2)
    return a + (b - a) * w[:, None]


def _fract(x: F32) -> tuple[NDArray[np.int32], F32]:
    cell = np.floor(x)
    return cell.astype(np.int32), x - cell


def _lines(f: F32, half_width: float) -> NDArray[np.bool_]:
    """True near the integer edges of a cell coordinate ``f`` in [0, 1)."""
    return (f < half_width) | (f > 1.0 - half_width)


def _tiles(m: Material, u: F32, v: F32) -> F32:
    ix, fx = _fract(u / np.float32(m.scale_m))
    iy, fy = _fract(v / np.float32(m.scale_m))
    half = max(0.005, 0.015 * m.scale_m) / m.scale_m  # grout 1 cm or more, so it survives 320x240
    jitter = 0.92 + 0.16 * cell_hash(ix, iy, m.seed)  # per-tile brightness, +-8 %
    glaze = 1.0 + 0.04 * value_noise(u * 6.0, v * 6.0, m.seed + 11, 2)
    out = _shade(m.color, jitter * glaze)
    grout = _lines(fx, half) | _lines(fy, half)
    out[grout] = _rgb(m.color2) * np.float32(0.8)
    return out


def _wood(m: Material, u: F32, v: F32) -> F32:
    plank, fu = _fract(u / np.float32(m.scale_m))
    length_m = max(0.9, 6.0 * m.scale_m)
    offset: F32 = cell_hash(plank, np.zeros_like(plank), m.seed + 1) * np.float32(length_m)
    board, fv = _fract((v + offset) / np.float32(length_m))
    tone = 0.82 + 0.36 * cell_hash(plank, board, m.seed + 2)
    warp = value_noise(u * 4.0, v * 0.8, m.seed + 3)
    rings = 0.5 + 0.5 * np.sin(np.float32(2 * np.pi) * (u * np.float32(28.0) + 1.5 * warp))
    grain = (rings**4 * (0.75 + 0.25 * value_noise(u * 50.0, v * 2.0, m.seed + 4))).astype(np.float32)
    out = _mix(m.color, m.color2, np.float32(0.45) * grain) * tone[:, None]
    joint = _lines(fu, 0.006 / m.scale_m) | _lines(fv, 0.004 / length_m)
    out[joint] *= np.float32(0.55)
    return out


def _carpet(m: Material, u: F32, v: F32) -> F32:
    fibre = 0.10 * value_noise(u * 70.0, v * 70.0, m.seed, 2)
    tint = 0.5 + 0.5 * value_noise(u / np.float32(m.scale_m), v / np.float32(m.scale_m), m.seed + 1, 2)
    return _mix(m.color, m.color2, np.float32(0.25) * tint) * (1.0 + fibre)[:, None]


def _paint(m: Material, u: F32, v: F32) -> F32:
    blotch = value_noise(u / np.float32(m.scale_m), v / np.float32(m.scale_m), m.seed, 3)
    out = _shade(m.color, 1.0 + 0.10 * blotch)
    paint_fixtures(out, u, v, m.seed)
    return out


def _concrete(m: Material, u: F32, v: F32) -> F32:
    mottle = 0.10 * value_noise(u / np.float32(m.scale_m), v / np.float32(m.scale_m), m.seed, 3)
    grit = 0.07 * value_noise(u * 40.0, v * 40.0, m.seed + 1, 2)
    iu, _ = _fract(u * np.float32(60.0))
    iv, _ = _fract(v * np.float32(60.0))
    speck = cell_hash(iu, iv, m.seed + 2)
    shade = 1.0 + mottle + grit
    shade = np.where(speck < 0.05, shade * 0.6, np.where(speck > 0.97, shade * 1.25, shade))
    return _shade(m.color, shade.astype(np.float32))


def _ceiling(m: Material, u: F32, v: F32) -> F32:
    ix, fx = _fract(u / np.float32(m.scale_m))
    iy, fy = _fract(v / np.float32(m.scale_m))
    fissure = np.minimum(value_noise(u * 45.0, v * 45.0, m.seed + 1), np.float32(0.2)) - np.float32(0.2)  # pits
    shade: F32 = 0.96 + 0.08 * cell_hash(ix, iy, m.seed) + 0.35 * fissure
    out = _shade(m.color, shade)
    out[_lines(fx, 0.012 / m.scale_m) | _lines(fy, 0.012 / m.scale_m)] = _rgb(m.color2)
    return out


def _laminate(m: Material, u: F32, v: F32) -> F32:
    streak = value_noise(u * 3.0, v * 70.0, m.seed, 1)
    cloud = value_noise(u * 1.5, v * 1.5, m.seed + 1, 1)
    warp = value_noise(u * 2.0, v * 6.0, m.seed + 2)
    rings: F32 = np.float32(0.5) + np.float32(0.5) * np.sin(np.float32(2 * np.pi) * (v * np.float32(22.0) + 2.0 * warp))
    out: F32 = _mix(m.color, m.color2, np.float32(0.35) * rings**3) * (1.0 + 0.12 * streak + 0.06 * cloud)[:, None]
    laminate_fixtures(out, u, v, m.seed, m.scale_m)
    return out


def _fabric(m: Material, u: F32, v: F32) -> F32:
    period = np.float32(0.02)  # one weave cell: two threads over, two under
    iu, fu = _fract(u / period)
    iv, fv = _fract(v / period)
    along_u = ((iu + iv) & 1) == 0
    ridge = np.where(along_u, np.sin(np.float32(2 * np.pi) * fv), np.sin(np.float32(2 * np.pi) * fu)) ** 2
    heather = 0.06 * value_noise(u * 25.0, v * 25.0, m.seed, 2)
    out: F32 = _mix(m.color, m.color2, np.float32(0.2) * ridge) * (0.8 + 0.25 * ridge + heather)[:, None]
    fabric_fixtures(out, u, v, m.seed)
    return out


def _metal(m: Material, u: F32, v: F32) -> F32:
    iu, fu = _fract(u / np.float32(m.scale_m))
    iv, fv = _fract(v / np.float32(m.scale_m))
    brushed = 0.05 * value_noise(u * 4.0, v * 250.0, m.seed, 2)
    shade = 0.95 + 0.06 * cell_hash(iu, iv, m.seed + 1) + brushed
    out = _shade(m.color, shade)
    half = 0.003 / m.scale_m
    bevel = ((fu > half) & (fu < 2.5 * half)) | ((fv > half) & (fv < 2.5 * half))
    out[bevel] *= np.float32(1.2)
    out[_lines(fu, half)] = _rgb(m.color2) * np.float32(0.6)
    metal_fixtures(out, u, v, m.seed, m.scale_m)
    return out


_PATTERNS: dict[MaterialKind, Callable[[Material, F32, F32], F32]] = {
    MaterialKind.TILES: _tiles,
    MaterialKind.WOOD: _wood,
    MaterialKind.CARPET: _carpet,
    MaterialKind.PAINT: _paint,
    MaterialKind.CONCRETE: _concrete,
    MaterialKind.CEILING: _ceiling,
    MaterialKind.LAMINATE: _laminate,
    MaterialKind.FABRIC: _fabric,
    MaterialKind.METAL: _metal,
    MaterialKind.BOOKS: lambda m, u, v: books(m.color, u, v, m.seed, m.scale_m),
}


def points_from_args(a: NDArray[np.floating], b: NDArray[np.floating], names: tuple[str, str]) -> tuple[F32, F32]:
    """Check two coordinate arrays are 1-D and the same length; return them as float32.

    Raises:
        ShapeError: naming the argument that is wrong.
    """
    a32, b32 = np.asarray(a, dtype=np.float32), np.asarray(b, dtype=np.float32)
    if a32.ndim != 1:
        msg = f"{names[0]} has shape {a32.shape}; expected (N,): pass one coordinate per point"
        raise ShapeError(msg)
    if b32.shape != a32.shape:
        msg = f"{names[1]} has shape {b32.shape}; expected {a32.shape} like {names[0]}: one value per point"
        raise ShapeError(msg)
    return a32, b32


def albedo(material: Material, u_m: NDArray[np.floating], v_m: NDArray[np.floating]) -> F32:
    """Albedo of a material at surface points.

    Args:
        material: the surface pattern; ``scale_m`` sets its main size (tile edge, plank width,
            blotch size, ceiling panel, metal panel) and ``seed`` varies it.
        u_m: (N,) float32/float64 first surface coordinate, metres.
        v_m: (N,) second surface coordinate, metres.

    Returns:
        (N, 3) float32 linear RGB in [0, 1].

    Raises:
        ShapeError: if ``u_m`` is not 1-D or ``v_m`` differs from it in shape.
    """
    u, v = points_from_args(u_m, v_m, ("u_m", "v_m"))
    out = _PATTERNS[material.kind](material, u, v)
    return np.clip(out, 0.0, 1.0).astype(np.float32, copy=False)
