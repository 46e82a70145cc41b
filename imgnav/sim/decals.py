"""Wall decals: doors, posters, notice boards, signs and the charging-station marker.

Each decal is drawn once with OpenCV into a uint8 image (colour tuples below are written in RGB
order, so the canvas is RGB and needs no BGR swap), converted from sRGB to linear float32 and
cached; ``decal_albedo`` samples it bilinearly. The station plate carries an ArUco marker
(DICT_4X4_50) for the [M07] III-C docking target.
"""

from __future__ import annotations

from collections.abc import Callable
from functools import lru_cache

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ConfigError
from imgnav.sim.textures import points_from_args
from imgnav.sim.world import Decal, DecalKind

F32 = NDArray[np.float32]
U8 = NDArray[np.uint8]
RGB8 = tuple[int, int, int]
Painter = Callable[[int, int, np.random.Generator, str], U8]

LONG_SIDE_PX = 320  # texture resolution; a decal rarely covers more than this in a 320x240 frame
_ASPECT_STEP = 0.05  # aspect ratios are rounded to this, so near-identical decals share a texture
_MARKERS = cv2.aruco.DICT_4X4_50
_MARKER_COUNT = 50
_SIGN_WORDS = ("EXIT", "LAB 2", "ROOM 104", "OFFICE", "STAIRS", "LIFT", "WC", "MEETING 3")
_TITLES = ("SEMINAR", "ROBOTICS DAY", "SAFETY FIRST", "VISION LAB", "OPEN HOUSE", "HACKATHON")
_PAPER: tuple[RGB8, ...] = ((245, 245, 240), (250, 240, 160), (250, 200, 210), (190, 215, 245), (200, 240, 200))
_INKS: tuple[RGB8, ...] = ((200, 40, 40), (30, 90, 180), (20, 140, 70), (240, 170, 20), (120, 50, 150), (30, 30, 30))
_FONT = cv2.FONT_HERSHEY_SIMPLEX
_SMALL_FONT = cv2.FONT_HERSHEY_PLAIN


def _srgb_to_linear_lut() -> F32:
    c = np.arange(256, dtype=np.float64) / 255.0
    lin = np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)  # IEC 61966-2-1
    return lin.astype(np.float32)


_LINEAR = _srgb_to_linear_lut()


def _pick(rng: np.random.Generator, options: tuple[RGB8, ...]) -> RGB8:
    return options[int(rng.integers(len(options)))]


def _shift(color: RGB8, by: int) -> RGB8:
    r, g, b = (int(np.clip(c + by, 0, 255)) for c in color)
    return (r, g, b)


def _text_fit(img: U8, text: str, box: tuple[int, int, int, int], color: RGB8, thickness: int = 2) -> None:
    """Draw ``text`` centred in box (x0, y0, x1, y1), as large as fits."""
    x0, y0, x1, y1 = box
    (tw, th), _ = cv2.getTextSize(text, _FONT, 1.0, thickness)
    scale = max(0.2, min((x1 - x0) * 0.9 / max(tw, 1), (y1 - y0) * 0.7 / max(th, 1)))
    (tw, th), _ = cv2.getTextSize(text, _FONT, scale, thickness)
    org = (x0 + (x1 - x0 - tw) // 2, y0 + (y1 - y0 + th) // 2)
    cv2.putText(img, text, org, _FONT, scale, color, thickness, cv2.LINE_AA)


def _words(rng: np.random.Generator, n: int) -> str:
    letters = "abcdefghijklmnopqrstuvwxyz"
    return " ".join("".join(rng.choice(list(letters), int(rng.integers(2, 8)))) for _ in range(n))


def _text_lines(img: U8, box: tuple[int, int, int, int], rng: np.random.Generator, color: RGB8, pitch: int) -> None:
    """Fill box with rows of small random words, like body text."""
    x0, y0, x1, y1 = box
    for y in range(y0 + pitch, y1, pitch):
        line = _words(rng, 8)
        (tw, _), _ = cv2.getTextSize(line, _SMALL_FONT, pitch / 14.0, 1)
        keep = max(1, int(len(line) * min(1.0, (x1 - x0) * rng.uniform(0.6, 1.0) / max(tw, 1))))
        cv2.putText(img, line[:keep], (x0, y), _SMALL_FONT, pitch / 14.0, color, 1, cv2.LINE_AA)


def _paint_door(w: int, h: int, rng: np.random.Generator, text: str) -> U8:
    leaf = _pick(rng, ((150, 100, 60), (120, 80, 50), (185, 140, 95), (205, 205, 198), (95, 115, 145)))
    frame = _pick(rng, ((90, 85, 80), (230, 230, 225), (60, 60, 65)))
    img = np.full((h, w, 3), frame, dtype=np.uint8)
    f = max(3, int(0.07 * w))
    x0, x1, y0 = f, w - 1 - f, f
    cv2.rectangle(img, (x0, y0), (x1, h - 1), leaf, -1)
    for _ in range(w // 3):  # grain or brush marks
        x = int(rng.integers(x0, x1 + 1))
        cv2.line(img, (x, y0), (x + int(rng.integers(-3, 4)), h - 1), _shift(leaf, int(rng.integers(-14, 15))), 1)
    lw, lh = x1 - x0, h - y0
    glass = rng.random() < 0.4
    for k, (t0, t1) in enumerate(((0.06, 0.45), (0.52, 0.88))):
        p0 = (x0 + int(0.15 * lw), y0 + int(t0 * lh))
        p1 = (x1 - int(0.15 * lw), y0 + int(t1 * lh))
        if glass and k == 0:
            cv2.rectangle(img, p0, p1, (70, 85, 95), -1)
            cv2.line(img, (p0[0], p1[1] - lh // 12), (p1[0] - lw // 4, p0[1]), (130, 145, 155), 3)
        cv2.rectangle(img, p0, p1, _shift(leaf, -45), 2)
        cv2.rectangle(img, (p0[0] + 3, p0[1] + 3), (p1[0] + 3, p1[1] + 3), _shift(leaf, 30), 1)
    latch = x1 - int(0.12 * lw) if rng.random() < 0.5 else x0 + int(0.12 * lw)
    toward = -1 if latch > w // 2 else 1
    hy = int(h * (1.0 - 1.0 / 2.1))  # handle 1.0 m above the floor on a 2.1 m door
    r = max(2, int(0.035 * lw))
    cv2.circle(img, (latch, hy), r, (175, 175, 180), -1)
    cv2.rectangle(img, (latch, hy - r // 2), (latch + toward * 4 * r, hy + r // 2), (195, 195, 200), -1)
    cv2.circle(img, (latch, hy + 3 * r), max(1, r // 2), (30, 30, 30), -1)
    cv2.rectangle(img, (x0, h - 1 - int(0.08 * h)), (x1, h - 1), (160, 160, 165), -1)
    for ty in (0.15, 0.5, 0.85):  # hinges on the other side
        hx = x0 if toward == -1 else x1 - 2
        cv2.rectangle(img, (hx, int(ty * h)), (hx + 2, int(ty * h) + max(4, h // 25)), (110, 110, 115), -1)
    return img


def _fake_photo(img: U8, box: tuple[int, int, int, int], rng: np.random.Generator) -> None:
    x0, y0, x1, y1 = box
    top, bottom = np.array(_pick(rng, _PAPER)) * 0.6, np.array(_pick(rng, _INKS), dtype=np.float64)
    ramp = np.linspace(0.0, 1.0, y1 - y0)[:, None, None]
    img[y0:y1, x0:x1] = (top + (bottom - top) * ramp).astype(np.uint8)
    cv2.circle(img, (int(rng.integers(x0, x1)), y0 + (y1 - y0) // 4), max(3, (x1 - x0) // 8), (250, 220, 90), -1)
    xs = np.linspace(x0, x1, 7).astype(np.int32)
    ys = rng.integers(y0 + (y1 - y0) // 3, y1, 7).astype(np.int32)
    hills = np.array([[x0, y1], *zip(xs.tolist(), ys.tolist(), strict=True), [x1, y1]], dtype=np.int32)
    cv2.fillPoly(img, [hills], _shift(_pick(rng, _INKS), -40))
    cv2.rectangle(img, (x0, y0), (x1 - 1, y1 - 1), (40, 40, 40), 1)


def _paint_poster(w: int, h: int, rng: np.random.Generator, text: str) -> U8:
    bg = _pick(rng, _PAPER)
    img = np.full((h, w, 3), bg, dtype=np.uint8)
    band = _pick(rng, _INKS)
    cv2.rectangle(img, (0, 0), (w - 1, int(0.16 * h)), band, -1)
    _text_fit(img, text or _TITLES[int(rng.integers(len(_TITLES)))], (4, 2, w - 4, int(0.16 * h)), (250, 250, 250))
    photo = (int(0.06 * w), int(0.2 * h), int(rng.uniform(0.55, 0.94) * w), int(0.55 * h))
    _fake_photo(img, photo, rng)
    for _ in range(int(rng.integers(2, 5))):  # coloured blocks and circles in the free space
        bx, by = int(rng.integers(photo[2], w)), int(rng.integers(int(0.2 * h), int(0.9 * h)))
        size = int(rng.integers(6, max(7, w // 6)))
        if rng.random() < 0.5:
            cv2.rectangle(img, (bx, by), (bx + size, by + size // 2), _pick(rng, _INKS), -1)
        else:
            cv2.circle(img, (bx, by), size // 2, _pick(rng, _INKS), -1)
    _text_lines(img, (int(0.06 * w), int(0.57 * h), int(0.94 * w), int(0.95 * h)), rng, (40, 40, 40), max(6, h // 28))
    cv2.rectangle(img, (0, 0), (w - 1, h - 1), (60, 60, 60), 2)
    return img


def _sheet(rng: np.random.Generator, sw: int, sh: int) -> U8:
    sheet = np.full((sh, sw, 3), _pick(rng, _PAPER), dtype=np.uint8)
    cv2.putText(sheet, _words(rng, 2).upper(), (3, max(8, sh // 7)), _FONT, sw / 260.0, _pick(rng, _INKS), 1)
    _text_lines(sheet, (3, sh // 6, sw - 3, sh - 3), rng, (50, 50, 60), max(5, sh // 14))
    return sheet


def _pin_sheet(img: U8, sheet: U8, at: tuple[int, int], angle_deg: float, pin: RGB8) -> None:
    """Paste a sheet rotated about its centre at ``at``, with a drop shadow and a pin."""
    sh, sw = sheet.shape[:2]
    M = cv2.getRotationMatrix2D((sw / 2.0, sh / 2.0), angle_deg, 1.0)
    M[:, 2] += np.array(at, dtype=np.float64) - (sw / 2.0, sh / 2.0)
    size = (img.shape[1], img.shape[0])
    warped = cv2.warpAffine(sheet, M, size, flags=cv2.INTER_LINEAR)
    mask = cv2.warpAffine(np.full((sh, sw), 255, np.uint8), M, size, flags=cv2.INTER_NEAREST) > 0
    shadow = np.roll(mask, (2, 2), axis=(0, 1)) & ~mask
    img[shadow] = (img[shadow] * 0.6).astype(np.uint8)
    img[mask] = warped[mask]
    pin_at = (int(at[0]), int(at[1] - sh * 0.42))
    cv2.circle(img, pin_at, 4, _shift(pin, -60), -1)
    cv2.circle(img, pin_at, 3, pin, -1)
    cv2.circle(img, (pin_at[0] - 1, pin_at[1] - 1), 1, (255, 255, 255), -1)


def _paint_notice_board(w: int, h: int, rng: np.random.Generator, text: str) -> U8:
    grain = (
        rng.normal(0.0, 16.0, (h, w, 1))
        + cv2.resize(rng.normal(0.0, 10.0, (h // 8 + 1, w // 8 + 1)), (w, h))[..., None]
    )
    cork = np.clip(np.array((172, 128, 82), dtype=np.float64) + grain, 0, 255).astype(np.uint8)
    img = np.ascontiguousarray(cv2.GaussianBlur(cork, (3, 3), 0), dtype=np.uint8)
    for _ in range(int(rng.integers(5, 9))):
        sw = int(rng.uniform(0.16, 0.28) * w)
        sh = int(sw * (1.41 if rng.random() < 0.7 else 0.71))
        at = (int(rng.uniform(0.12, 0.88) * w), int(rng.uniform(0.2, 0.8) * h))
        _pin_sheet(img, _sheet(rng, max(12, sw), max(12, sh)), at, float(rng.uniform(-6.0, 6.0)), _pick(rng, _INKS))
    f = max(3, int(0.025 * min(w, h)))
    cv2.rectangle(img, (0, 0), (w - 1, h - 1), (175, 175, 180), f)
    cv2.rectangle(img, (f // 2, f // 2), (w - 1 - f // 2, h - 1 - f // 2), (120, 120, 125), 1)
    return img


def _arrow(img: U8, box: tuple[int, int, int, int], color: RGB8, leftward: bool) -> None:
    x0, y0, x1, y1 = box
    cx, cy, r = (x0 + x1) / 2, (y0 + y1) / 2, 0.4 * min(x1 - x0, y1 - y0)
    shape = np.array([(-1, -0.25), (0.1, -0.25), (0.1, -0.7), (1, 0), (0.1, 0.7), (0.1, 0.25), (-1, 0.25)])
    shape[:, 0] *= -1.0 if leftward else 1.0
    cv2.fillPoly(img, [np.round(shape * r + (cx, cy)).astype(np.int32)], color, cv2.LINE_AA)


def _paint_sign(w: int, h: int, rng: np.random.Generator, text: str) -> U8:
    word = text or _SIGN_WORDS[int(rng.integers(len(_SIGN_WORDS)))]
    exit_style = word.upper().startswith("EXIT")
    plate, ink = ((20, 140, 70), (250, 250, 250)) if exit_style else _pick_plate(rng)
    img = np.full((h, w, 3), plate, dtype=np.uint8)
    b = max(2, min(w, h) // 16)
    cv2.rectangle(img, (b, b), (w - 1 - b, h - 1 - b), ink, max(1, b // 2))
    side = min(w, h) - 4 * b
    if w >= h:  # landscape: pictogram left, text right
        icon, words = (2 * b, 2 * b, 2 * b + side, h - 2 * b), (3 * b + side, 2 * b, w - 2 * b, h - 2 * b)
    else:
        icon, words = (2 * b, 2 * b, w - 2 * b, 2 * b + side), (2 * b, 3 * b + side, w - 2 * b, h - 2 * b)
    _arrow(img, icon, ink, leftward=bool(rng.random() < 0.5))
    _text_fit(img, word, words, ink, thickness=max(1, min(w, h) // 30))
    return img


def _pick_plate(rng: np.random.Generator) -> tuple[RGB8, RGB8]:
    plates: tuple[tuple[RGB8, RGB8], ...] = (((240, 240, 235), (30, 40, 90)), ((30, 70, 150), (250, 250, 250)))
    return plates[int(rng.integers(len(plates)))]


def _paint_station(w: int, h: int, marker_id: int) -> U8:
    img = np.full((h, w, 3), (245, 200, 0), dtype=np.uint8)
    band = max(4, min(w, h) // 8)
    for x in range(-h, w + h, 2 * band):  # 45-degree hazard stripes
        cv2.fillPoly(img, [np.array([(x, h), (x + band, h), (x + band + h, 0), (x + h, 0)], np.int32)], (20, 20, 20))
    side = int(0.8 * min(w, h))
    marker_px = int(0.75 * side)
    x0, y0 = (w - side) // 2, (h - side) // 2
    img[y0 : y0 + side, x0 : x0 + side] = 255
    marker = cv2.aruco.generateImageMarker(cv2.aruco.getPredefinedDictionary(_MARKERS), marker_id, marker_px)
    mx, my = (w - marker_px) // 2, (h - marker_px) // 2
    img[my : my + marker_px, mx : mx + marker_px] = np.asarray(marker, dtype=np.uint8)[..., None]
    return img


_PAINTERS: dict[DecalKind, Painter] = {
    DecalKind.DOOR: _paint_door,
    DecalKind.POSTER: _paint_poster,
    DecalKind.NOTICE_BOARD: _paint_notice_board,
    DecalKind.SIGN: _paint_sign,
}


@lru_cache(maxsize=128)
def decal_texture(kind: DecalKind, seed: int, text: str, aspect: float) -> F32:
    """The decal's picture, (H, W, 3) float32 linear RGB, row 0 at the top; cached and read-only.

    Args:
        kind: what to draw.
        seed: varies layout and colours; for ``STATION`` it is the ArUco id (DICT_4X4_50, 0..49).
        text: words for a sign or a poster title ("" picks seeded words).
        aspect: width / height; the long side gets ``LONG_SIDE_PX`` pixels.

    Raises:
        ConfigError: if a station's marker id is outside 0..49.
    """
    w = LONG_SIDE_PX if aspect >= 1.0 else max(8, round(LONG_SIDE_PX * aspect))
    h = LONG_SIDE_PX if aspect < 1.0 else max(8, round(LONG_SIDE_PX / aspect))
    if kind is DecalKind.STATION:
        if not 0 <= seed < _MARKER_COUNT:
            msg = f"station marker id {seed} is outside DICT_4X4_50 (0..{_MARKER_COUNT - 1}); set marker_id in 0..49"
            raise ConfigError(msg)
        img = _paint_station(w, h, seed)
    else:
        img = _PAINTERS[kind](w, h, np.random.default_rng([seed, list(DecalKind).index(kind)]), text)
    tex = _LINEAR[img]
    tex.setflags(write=False)
    return tex


def decal_albedo(decal: Decal, s: NDArray[np.floating], t: NDArray[np.floating]) -> F32:
    """Albedo of a decal at points given in decal coordinates.

    Args:
        decal: the door, poster, notice board, sign or station marker.
        s: (N,) horizontal position in [0, 1], left to right as seen from the room (clipped).
        t: (N,) vertical position in [0, 1], bottom to top (clipped).

    Returns:
        (N, 3) float32 linear RGB in [0, 1], bilinearly sampled from ``decal_texture``.

    Raises:
        ShapeError: if ``s`` is not 1-D or ``t`` differs from it in shape.
        ConfigError: if a station's marker id is outside 0..49.
    """
    s32, t32 = points_from_args(s, t, ("s", "t"))
    aspect = decal.width_m / max(decal.height_m, 1e-6)
    aspect = max(_ASPECT_STEP, round(aspect / _ASPECT_STEP) * _ASPECT_STEP)
    tex = decal_texture(decal.kind, decal.seed, decal.text, aspect)
    h, w = tex.shape[:2]
    n, cols = s32.shape[0], 256
    rows = max(1, -(-n // cols))  # remap maps are 2-D with sides below 32767
    maps = np.zeros((2, rows * cols), dtype=np.float32)
    maps[0, :n] = np.clip(s32, 0.0, 1.0) * np.float32(w) - np.float32(0.5)
    maps[1, :n] = (np.float32(1.0) - np.clip(t32, 0.0, 1.0)) * np.float32(h) - np.float32(0.5)
    out = cv2.remap(tex, maps[0].reshape(rows, cols), maps[1].reshape(rows, cols), cv2.INTER_LINEAR,
                    borderMode=cv2.BORDER_REPLICATE)  # fmt: skip
    return np.asarray(out, dtype=np.float32).reshape(-1, 3)[:n]
