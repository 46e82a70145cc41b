"""Procedural materials (imgnav.sim.textures) and decal pictures (imgnav.sim.decals)."""

from __future__ import annotations

import cv2
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from numpy.typing import NDArray

from imgnav.errors import ConfigError, ShapeError
from imgnav.sim.decals import decal_albedo, decal_texture
from imgnav.sim.textures import albedo, cell_hash, value_noise
from imgnav.sim.world import Decal, DecalKind, Material, MaterialKind

LUMA = np.array([0.2126, 0.7152, 0.0722], dtype=np.float32)  # Rec. 709 weights for linear RGB


def _material(kind: MaterialKind, seed: int = 3) -> Material:
    return Material(kind, (0.5, 0.45, 0.4), (0.2, 0.2, 0.2), scale_m=0.5, seed=seed)


def _decal(kind: DecalKind, seed: int = 7, text: str = "") -> Decal:
    sizes = {DecalKind.DOOR: (0.9, 2.1), DecalKind.NOTICE_BOARD: (1.2, 0.9), DecalKind.SIGN: (0.6, 0.2)}
    w, h = sizes.get(kind, (0.6, 0.85))
    return Decal(kind, at_m=0.0, width_m=w, height_m=h, bottom_m=1.0, seed=seed, text=text)


def _wall_grid(width_m: float = 4.0, height_m: float = 2.5, px_per_m: int = 100) -> tuple[NDArray[np.float64], ...]:
    u, v = np.meshgrid(
        np.linspace(0, width_m, int(width_m * px_per_m)), np.linspace(0, height_m, int(height_m * px_per_m))
    )
    return u.ravel(), v.ravel()


def _st_grid(w_px: int, h_px: int) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
    s, t = np.meshgrid(np.linspace(0, 1, w_px), np.linspace(1, 0, h_px))  # row 0 is the top
    return s.ravel(), t.ravel()


def _gray8(rgb_linear: NDArray[np.float32], h_px: int, w_px: int) -> NDArray[np.uint8]:
    srgb = np.clip(rgb_linear, 0, 1).reshape(h_px, w_px, 3) ** (1 / 2.2)
    return np.asarray(cv2.cvtColor((srgb * 255).astype(np.uint8), cv2.COLOR_RGB2GRAY), dtype=np.uint8)


@pytest.mark.parametrize("kind", list(MaterialKind))
def test_albedo_shape_dtype_range(kind: MaterialKind) -> None:
    u, v = np.linspace(-30, 30, 1001), np.linspace(0, 2.6, 1001)
    out = albedo(_material(kind), u, v)
    assert out.shape == (1001, 3)
    assert out.dtype == np.float32
    assert np.all(np.isfinite(out)) and out.min() >= 0.0 and out.max() <= 1.0


@pytest.mark.parametrize("kind", list(MaterialKind))
def test_albedo_accepts_float32_and_empty(kind: MaterialKind) -> None:
    u, v = _wall_grid(1.0, 1.0, 40)
    a64 = albedo(_material(kind), u, v)
    a32 = albedo(_material(kind), u.astype(np.float32), v.astype(np.float32))
    np.testing.assert_array_equal(a64, a32)
    assert albedo(_material(kind), np.zeros(0), np.zeros(0)).shape == (0, 3)


@pytest.mark.parametrize("kind", list(MaterialKind))
def test_albedo_is_deterministic_per_seed(kind: MaterialKind) -> None:
    u, v = _wall_grid(2.0, 2.0, 50)
    first = albedo(_material(kind, seed=1), u, v)
    np.testing.assert_array_equal(first, albedo(_material(kind, seed=1), u, v))
    assert not np.array_equal(first, albedo(_material(kind, seed=2), u, v))


@pytest.mark.parametrize("kind", list(MaterialKind))
def test_albedo_has_texture(kind: MaterialKind) -> None:
    lum = albedo(_material(kind), *_wall_grid()) @ LUMA
    assert float(lum.std() / lum.mean()) > 0.015


def test_paint_is_plain_between_fittings() -> None:
    m = Material(MaterialKind.PAINT, (0.8, 0.76, 0.64), scale_m=1.5, seed=3)
    u, v = _wall_grid(20.0, 2.5, 50)
    lum = albedo(m, u, v) @ LUMA
    plain = np.abs(lum / float(np.median(lum)) - 1.0) < 0.12
    assert 0.6 < float(plain.mean()) < 0.97  # mostly bare paint, but with fittings on it


def test_paint_fittings_vary_along_the_wall_and_by_seed() -> None:
    def band(seed: int, u0: float) -> NDArray[np.float32]:
        m = Material(MaterialKind.PAINT, (0.8, 0.76, 0.64), scale_m=1.5, seed=seed)
        u, v = _wall_grid(3.0, 2.4, 50)
        return albedo(m, u + u0, v)

    first = band(3, 0.0)
    assert not np.allclose(first, band(3, 3.0), atol=0.05)
    assert not np.allclose(first, band(4, 0.0), atol=0.05)


def test_albedo_rejects_mismatched_shapes() -> None:
    with pytest.raises(ShapeError, match="v_m"):
        albedo(_material(MaterialKind.TILES), np.zeros(5), np.zeros(4))
    with pytest.raises(ShapeError, match="u_m"):
        albedo(_material(MaterialKind.TILES), np.zeros((5, 2)), np.zeros((5, 2)))


def test_tiles_grout_uses_color2() -> None:
    m = Material(MaterialKind.TILES, (0.8, 0.8, 0.8), (0.5, 0.1, 0.1), scale_m=0.3)
    out = albedo(m, np.array([0.0, 0.15]), np.array([0.15, 0.15]))  # on a grout line, mid tile
    np.testing.assert_allclose(out[0], np.array([0.4, 0.08, 0.08]), atol=1e-6)
    assert out[1, 0] > 0.6


@settings(max_examples=50, deadline=None)
@given(st.floats(-1000, 1000), st.floats(-1000, 1000), st.sampled_from(list(MaterialKind)))
def test_albedo_in_unit_range_anywhere(u: float, v: float, kind: MaterialKind) -> None:
    out = albedo(_material(kind), np.array([u]), np.array([v]))
    assert out.min() >= 0.0 and out.max() <= 1.0


def test_value_noise_range_mean_and_continuity() -> None:
    x = np.linspace(-50, 50, 20001)
    n = value_noise(x, 0.37 * x, seed=5, octaves=3)
    assert n.dtype == np.float32 and n.shape == x.shape
    assert n.min() >= -1.0 and n.max() <= 1.0
    assert abs(float(n.mean())) < 0.1 and float(n.std()) > 0.1
    assert float(np.abs(np.diff(n)).max()) < 0.1  # steps of 0.005 lattice cells change it little
    np.testing.assert_array_equal(n, value_noise(x, 0.37 * x, seed=5, octaves=3))


def test_cell_hash_is_uniform_and_seeded() -> None:
    ix, iy = np.meshgrid(np.arange(-100, 100, dtype=np.int32), np.arange(-100, 100, dtype=np.int32))
    h = cell_hash(ix.ravel(), iy.ravel(), seed=0)
    assert h.min() >= 0.0 and h.max() < 1.0
    assert abs(float(h.mean()) - 0.5) < 0.01
    assert not np.array_equal(h, cell_hash(ix.ravel(), iy.ravel(), seed=1))


@pytest.mark.parametrize("kind", list(DecalKind))
def test_decal_albedo_shape_dtype_range(kind: DecalKind) -> None:
    s, t = _st_grid(60, 80)
    out = decal_albedo(_decal(kind), s, t)
    assert out.shape == (60 * 80, 3)
    assert out.dtype == np.float32
    assert out.min() >= 0.0 and out.max() <= 1.0
    assert float((out @ LUMA).std()) > 0.05  # a picture, not a flat colour


@pytest.mark.parametrize("kind", list(DecalKind))
def test_decal_albedo_is_deterministic_per_seed(kind: DecalKind) -> None:
    s, t = _st_grid(50, 50)
    first = decal_albedo(_decal(kind, seed=3), s, t)
    np.testing.assert_array_equal(first, decal_albedo(_decal(kind, seed=3), s, t))
    assert not np.array_equal(first, decal_albedo(_decal(kind, seed=4), s, t))


def test_decal_albedo_clips_and_orients() -> None:
    door = _decal(DecalKind.DOOR)
    inside = decal_albedo(door, np.array([0.5, 0.5]), np.array([0.0, 1.0]))
    outside = decal_albedo(door, np.array([0.5, 0.5]), np.array([-3.0, 4.0]))
    np.testing.assert_array_equal(inside, outside)
    tex = decal_texture(DecalKind.SIGN, 1, "EXIT", 3.0)
    assert tex.shape[1] > tex.shape[0] and not tex.flags.writeable


def test_sign_text_changes_picture() -> None:
    s, t = _st_grid(90, 30)
    exit_sign = decal_albedo(_decal(DecalKind.SIGN, text="EXIT"), s, t)
    assert not np.array_equal(exit_sign, decal_albedo(_decal(DecalKind.SIGN, text="LAB 2"), s, t))


def test_decal_albedo_rejects_mismatched_shapes() -> None:
    with pytest.raises(ShapeError, match="t"):
        decal_albedo(_decal(DecalKind.POSTER), np.zeros(3), np.zeros(2))
    with pytest.raises(ShapeError, match="s"):
        decal_albedo(_decal(DecalKind.POSTER), np.zeros((3, 1)), np.zeros((3, 1)))


def test_station_marker_is_detected_with_its_id() -> None:
    s, t = _st_grid(240, 210)
    gray = _gray8(decal_albedo(Decal(DecalKind.STATION, 0.0, 0.40, 0.35, seed=7), s, t), 210, 240)
    detector = cv2.aruco.ArucoDetector(cv2.aruco.getPredefinedDictionary(cv2.aruco.DICT_4X4_50))
    _corners, ids, _rejected = detector.detectMarkers(gray)
    assert ids is not None and ids.ravel().tolist() == [7]


def test_station_rejects_marker_id_outside_dictionary() -> None:
    with pytest.raises(ConfigError, match="marker id 50"):
        decal_albedo(Decal(DecalKind.STATION, 0.0, 0.4, 0.35, seed=50), np.zeros(1), np.zeros(1))


def test_rich_decals_give_sift_keypoints() -> None:
    s, t = _st_grid(107, 240)
    kinds = (DecalKind.POSTER, DecalKind.SIGN, DecalKind.NOTICE_BOARD)
    parts = [_gray8(decal_albedo(_decal(k, seed=11), s, t), 240, 107) for k in kinds]
    image = np.hstack(parts)[:, :320]
    assert image.shape == (240, 320)
    assert len(cv2.SIFT_create().detect(image, None)) >= 100
