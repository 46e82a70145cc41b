"""Image files on disk: listing a folder, reading images with their bytes, writing results.

The only module that calls ``cv2.imread``-style file I/O.
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import InputError

IMAGE_SUFFIXES = frozenset({".jpg", ".jpeg", ".png", ".bmp", ".tif", ".tiff", ".webp", ".pgm", ".ppm"})
_KEEP_AS_IS = {".jpg": "jpeg", ".jpeg": "jpeg", ".png": "png"}


@dataclass(frozen=True, slots=True, eq=False)
class ImageFile:
    """One image read from disk.

    Attributes:
        path: the file.
        image: (H, W, 3) uint8 BGR.
        encoded: (format, bytes) when the file can be stored as it is (JPEG, PNG), else None.
    """

    path: Path
    image: NDArray[np.uint8]
    encoded: tuple[str, bytes] | None
    channels: int = 3  # channels in the file (1: grey, 3: colour, 4: with alpha)


def list_images(folder: Path) -> list[Path]:
    """The image files directly inside ``folder``, sorted by name."""
    folder = Path(folder)
    if not folder.is_dir():
        msg = f"{folder}: not a folder; pass a folder of images"
        raise InputError(msg)
    files = sorted(p for p in folder.iterdir() if p.is_file() and p.suffix.lower() in IMAGE_SUFFIXES)
    if not files:
        msg = f"{folder}: no images ({', '.join(sorted(IMAGE_SUFFIXES))}) found"
        raise InputError(msg)
    return files


def read_image(path: Path) -> ImageFile:
    """Read an image as BGR, keeping JPEG/PNG bytes so a session can store them unchanged."""
    try:
        data = Path(path).read_bytes()
    except OSError as err:
        msg = f"{path}: {err.strerror}"
        raise InputError(msg) from err
    # cv2.imdecode asserts on an empty buffer instead of returning None
    raw = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_UNCHANGED) if data else None
    channels = 1 if raw is None or raw.ndim == 2 else int(raw.shape[2])
    image = cv2.imdecode(np.frombuffer(data, dtype=np.uint8), cv2.IMREAD_COLOR) if raw is not None else None
    if image is None:
        msg = f"{path}: not a readable image (corrupt or unsupported format)"
        raise InputError(msg)
    fmt = _KEEP_AS_IS.get(Path(path).suffix.lower())
    return ImageFile(Path(path), image.astype(np.uint8, copy=False), (fmt, data) if fmt else None, channels)


def write_image(path: Path, image: NDArray[np.uint8]) -> Path:
    """Write an image (format from the suffix); raises InputError when it cannot."""
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    msg = f"cannot write image {path}; check the folder and the suffix"
    try:
        written = cv2.imwrite(str(path), image)
    except cv2.error as err:  # raised, not returned, for an unknown suffix
        raise InputError(msg) from err
    if not written:
        raise InputError(msg)
    return path
