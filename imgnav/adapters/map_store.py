"""The map file: save and open a :class:`MapGraph` (and its retrieval index) as HDF5, atomically.

The layout, schema version 1, is :mod:`imgnav.adapters.map_schema` (and the README section
"Map file"); this module owns the file's life: the atomic write, opening, the header check and
the one-line errors.

``save_map`` writes ``.NAME.tmp-PID`` next to the target, fsyncs it, renames it over the target
and fsyncs the folder: a crash or SIGKILL leaves either the old map or the new one, never a torn
file (a killed writer may leave its hidden temporary file behind; it is never read).
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from dataclasses import dataclass
from pathlib import Path

import h5py

from imgnav import __version__
from imgnav.adapters.map_index import read_index, write_index
from imgnav.adapters.map_schema import (
    BUILD_HINT,
    SCHEMA_VERSION,
    FeatureCompression,
    check_header,
    read_graph,
    read_sources,
    str_attr,
    write_graph,
)
from imgnav.errors import MappingError
from imgnav.graph.model import MapGraph
from imgnav.localise.index import RetrievalIndex


@dataclass(frozen=True, slots=True)
class MapFileInfo:
    """What ``imgnav graph info`` shows, read from attributes and dataset shapes only."""

    path: Path
    schema_version: int
    tool_version: str
    created_utc: str
    builder: str
    sources: list[str]
    node_count: int
    view_count: int
    keypoint_count: int
    edge_count: int
    file_size_bytes: int


def save_map(
    graph: MapGraph,
    path: Path,
    tool_version: str | None = None,
    *,
    compression: FeatureCompression = FeatureCompression.NONE,
    index: RetrievalIndex | None = None,
) -> Path:
    """Write ``graph`` to ``path`` atomically (temporary file, fsync, rename, fsync the folder).

    Args:
        graph: the map.
        path: the map file; an existing one is replaced only once the new one is complete.
        tool_version: recorded in the file (default: this imgnav's version).
        compression: filter on the feature datasets (default none; see the module docstring).
        index: the retrieval index to store with the map (the optional ``/index`` group).

    Returns:
        ``path``.

    Raises:
        MappingError: the file cannot be written (the old map, if any, is untouched).
    """
    path = Path(path)
    tmp = path.with_name(f".{path.name}.tmp-{os.getpid()}")
    try:
        with h5py.File(tmp, "w") as f:
            write_graph(f, graph, tool_version or __version__, compression)
            if index is not None:
                write_index(f.create_group("index"), index)
            f.flush()
        fd = os.open(tmp, os.O_RDONLY)
        try:
            os.fsync(fd)
        finally:
            os.close(fd)
        tmp.replace(path)  # atomic on POSIX: readers see the old map or the new one
    except BaseException as err:
        tmp.unlink(missing_ok=True)
        if isinstance(err, OSError):
            msg = f"cannot write map {path}: {_one_line(err)}; check the folder exists and is writable"
            raise MappingError(msg) from err
        raise
    with contextlib.suppress(OSError):  # some filesystems refuse to fsync a folder; the rename is done
        dir_fd = os.open(path.parent, os.O_RDONLY)
        try:
            os.fsync(dir_fd)
        finally:
            os.close(dir_fd)
    return path


def load_map(path: Path) -> MapGraph:
    """Read a map written by :func:`save_map`; every field round-trips exactly.

    Feature arrays of the views are slices of two whole-file arrays (no per-node reads).

    Raises:
        MappingError: the file is missing, not HDF5, not an imgnav map, of another schema
            version, or truncated/corrupt.
    """
    path = Path(path)
    with _open(path) as f:
        try:
            return read_graph(f, path)
        except (OSError, KeyError, ValueError, TypeError) as err:
            raise _corrupt(path, err) from err


def load_index(path: Path) -> RetrievalIndex:
    """The retrieval index stored with a map.

    Raises:
        MappingError: as :func:`load_map`, or the map has no index.
    """
    path = Path(path)
    with _open(path) as f:
        if "index" not in f:
            msg = (f"{path.name} has no retrieval index (written without one, or by an older imgnav); "
                   f"rebuild it with 'imgnav graph build'")  # fmt: skip
            raise MappingError(msg)
        try:
            return read_index(f["index"], path)
        except (OSError, KeyError, ValueError, TypeError) as err:
            raise _corrupt(path, err) from err


def map_info(path: Path) -> MapFileInfo:
    """Counts and provenance of a map file from its attributes and shapes (no array data read).

    Raises:
        MappingError: as :func:`load_map`.
    """
    path = Path(path)
    with _open(path) as f:
        try:
            attrs = f.attrs
            return MapFileInfo(
                path=path,
                schema_version=SCHEMA_VERSION,
                tool_version=str_attr(attrs, "tool_version"),
                created_utc=str_attr(attrs, "created_utc"),
                builder=str_attr(attrs, "builder"),
                sources=read_sources(attrs),
                node_count=int(f["nodes/node_id"].shape[0]),
                view_count=int(f["views/frame_id"].shape[0]),
                keypoint_count=int(f["features/descriptors"].shape[0]),
                edge_count=int(f["edges/a"].shape[0]),
                file_size_bytes=path.stat().st_size,
            )
        except (OSError, KeyError, ValueError, TypeError) as err:
            raise _corrupt(path, err) from err


@contextlib.contextmanager
def _open(path: Path) -> Iterator[h5py.File]:
    if not path.is_file():
        what = "is a folder, not a map file" if path.is_dir() else "does not exist"
        msg = f"map file {path} {what}; check the path or build one with 'imgnav graph build'"
        raise MappingError(msg)
    if not h5py.is_hdf5(path):
        msg = f"{path} is not an HDF5 file; pass a map written by 'imgnav graph build'"
        raise MappingError(msg)
    try:
        f = h5py.File(path, "r")
    except OSError as err:
        raise _corrupt(path, err) from err
    with f:
        check_header(f, path)
        yield f


def _corrupt(path: Path, err: BaseException) -> MappingError:
    return MappingError(f"map {path} is truncated or corrupt ({_one_line(err)}); {BUILD_HINT}")


def _one_line(err: BaseException) -> str:
    return " ".join(str(err).split()) or type(err).__name__


__all__ = ["FeatureCompression", "MapFileInfo", "load_index", "load_map", "map_info", "save_map"]
