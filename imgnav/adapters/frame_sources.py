"""Frames from what a user passes on the command line: image files, folders of images, MCAP sessions.

A bad input does not stop the others: each yields either frames or one :class:`InputFailure`.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters.image_files import IMAGE_SUFFIXES, list_images, read_image
from imgnav.adapters.mcap import TopicSelection, open_session
from imgnav.errors import ImgnavError, InputError
from imgnav.session import CameraCalibration, Frame


@dataclass(frozen=True, slots=True)
class InputFailure:
    """An input (or one frame of it) that could not be used, and why, in one line."""

    source: str
    message: str


@dataclass(frozen=True, slots=True, eq=False)
class SourcedFrame:
    """A frame and the input it came from (a session or folder groups frames into one sequence)."""

    source: str
    frame: Frame
    is_session: bool


def _image_frame(path: Path, index: int, calibration: CameraCalibration | None, require_colour: bool) -> Frame:
    loaded = read_image(path)
    if require_colour and loaded.channels < 3:
        msg = f"{path}: a one-channel (grey) image; floor segmentation needs colour: pass a colour image"
        raise InputError(msg)
    return Frame(path.stem, index, loaded.image, calibration)


def _from_images(files: list[Path], source: str, calib: CameraCalibration | None,
                 require_colour: bool) -> Iterator[SourcedFrame | InputFailure]:  # fmt: skip
    for i, path in enumerate(files):
        try:
            yield SourcedFrame(source, _image_frame(path, i, calib, require_colour), False)
        except ImgnavError as err:
            yield InputFailure(str(path), str(err))


def iter_inputs(
    inputs: list[Path],
    selection: TopicSelection | None = None,
    calibration: CameraCalibration | None = None,
    require_colour: bool = True,
) -> Iterator[SourcedFrame | InputFailure]:
    """Frames of every input in order; each unusable input or frame yields one InputFailure.

    Args:
        inputs: image files, folders of images (taken in name order) and ``.mcap`` sessions.
        selection: topics of the sessions.
        calibration: intrinsics for image inputs (sessions carry their own).
        require_colour: reject one-channel images.
    """
    for path in inputs:
        path = Path(path)
        try:
            if path.is_dir():
                yield from _from_images(list_images(path), str(path), calibration, require_colour)
            elif path.suffix.lower() == ".mcap":
                session = open_session(path, selection)
                if session.image_topic is None:
                    listing = ", ".join(sorted(session.topic_types)) or "none"
                    msg = f"{path}: no image topic (topics: {listing}); pass --image-topic"
                    raise InputError(msg)
                for frame in session.frames():
                    yield SourcedFrame(str(path), frame, True)
            elif path.suffix.lower() in IMAGE_SUFFIXES or path.is_file():
                yield from _from_images([path], str(path), calibration, require_colour)
            else:
                msg = f"{path}: no such file or folder"
                raise InputError(msg)
        except ImgnavError as err:
            yield InputFailure(str(path), str(err))


__all__ = ["InputFailure", "SourcedFrame", "iter_inputs"]
