"""Image folders: listing, reading with the original bytes, writing."""

from __future__ import annotations

from pathlib import Path

import cv2
import numpy as np
import pytest

from imgnav.adapters.image_files import list_images, read_image, write_image
from imgnav.errors import InputError


def _image(seed: int = 0, height: int = 24, width: int = 32) -> np.ndarray:
    return np.random.default_rng(seed).integers(0, 256, (height, width, 3), dtype=np.uint8)


def _encoded(image: np.ndarray, suffix: str) -> bytes:
    ok, buf = cv2.imencode(suffix, image)
    assert ok
    return buf.tobytes()


def test_list_images_sorted_by_name_ignoring_other_files(tmp_path: Path) -> None:
    for name in ("c.png", "a.jpg", "b.JPEG", "d.bmp"):
        (tmp_path / name).write_bytes(_encoded(_image(), ".png"))
    (tmp_path / "notes.txt").write_text("not an image")
    (tmp_path / "poses.csv").write_text("frame_id\n")
    (tmp_path / "sub.png").mkdir()  # a folder named like an image
    (tmp_path / "sub.png" / "e.png").write_bytes(_encoded(_image(), ".png"))
    assert [p.name for p in list_images(tmp_path)] == ["a.jpg", "b.JPEG", "c.png", "d.bmp"]


def test_list_images_empty_folder(tmp_path: Path) -> None:
    (tmp_path / "readme.md").write_text("hi")
    with pytest.raises(InputError, match="no images") as info:
        list_images(tmp_path)
    assert str(tmp_path) in str(info.value)


def test_list_images_missing_folder(tmp_path: Path) -> None:
    missing = tmp_path / "nowhere"
    with pytest.raises(InputError, match="not a folder") as info:
        list_images(missing)
    assert str(missing) in str(info.value)


def test_list_images_of_a_file_is_not_a_folder(tmp_path: Path) -> None:
    path = tmp_path / "a.png"
    path.write_bytes(_encoded(_image(), ".png"))
    with pytest.raises(InputError, match="not a folder"):
        list_images(path)


@pytest.mark.parametrize(("suffix", "fmt"), [(".jpg", "jpeg"), (".jpeg", "jpeg"), (".JPG", "jpeg"), (".png", "png")])
def test_read_image_keeps_jpeg_and_png_bytes_verbatim(tmp_path: Path, suffix: str, fmt: str) -> None:
    image = _image(1)
    data = _encoded(image, ".png" if fmt == "png" else ".jpg")
    path = tmp_path / f"frame{suffix}"
    path.write_bytes(data)
    loaded = read_image(path)
    assert loaded.path == path
    assert loaded.encoded == (fmt, data)
    assert loaded.image.shape == (24, 32, 3) and loaded.image.dtype == np.uint8
    np.testing.assert_array_equal(loaded.image, cv2.imdecode(np.frombuffer(data, np.uint8), cv2.IMREAD_COLOR))
    if fmt == "png":
        np.testing.assert_array_equal(loaded.image, image)  # lossless


def test_read_image_bmp_has_no_encoded_bytes(tmp_path: Path) -> None:
    image = _image(2)
    path = tmp_path / "frame.bmp"
    path.write_bytes(_encoded(image, ".bmp"))
    loaded = read_image(path)
    assert loaded.encoded is None
    np.testing.assert_array_equal(loaded.image, image)


def test_read_image_grey_png_becomes_bgr(tmp_path: Path) -> None:
    grey = _image(3)[:, :, 0]
    path = tmp_path / "grey.png"
    path.write_bytes(_encoded(grey, ".png"))
    loaded = read_image(path)
    assert loaded.image.shape == (24, 32, 3)
    np.testing.assert_array_equal(loaded.image[:, :, 1], grey)


@pytest.mark.parametrize("content", [b"\x89PNG\r\n\x1a\n garbage", b"hello", b""], ids=["bad-png", "text", "empty"])
def test_read_image_corrupt_file(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "broken.png"
    path.write_bytes(content)
    with pytest.raises(InputError, match="not a readable image") as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_read_image_missing_file(tmp_path: Path) -> None:
    path = tmp_path / "gone.jpg"
    with pytest.raises(InputError) as info:
        read_image(path)
    assert str(path) in str(info.value)


def test_write_image_round_trip(tmp_path: Path) -> None:
    image = _image(4)
    path = write_image(tmp_path / "out" / "x.png", image)
    assert path == tmp_path / "out" / "x.png"
    np.testing.assert_array_equal(read_image(path).image, image)


def test_write_image_unknown_suffix(tmp_path: Path) -> None:
    with pytest.raises(InputError, match="cannot write image") as info:
        write_image(tmp_path / "x.nope", _image())
    assert "x.nope" in str(info.value)
