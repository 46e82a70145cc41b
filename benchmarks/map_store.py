"""Map file speed and size, as ratios against a baseline measured in the same run.

Rows:
- the shipped layout on a 1000-node map (8 views x 300 SIFT-like keypoints, 16 kB JPEGs):
  bytes per node; ``save_map`` against writing the same bytes with ``write`` + ``fsync``;
  ``load_map`` and ``map_info`` against reading the file's bytes back.
- the layout comparison on 200 nodes: stacked chunked datasets (the shipped layout, baseline)
  against lzf and gzip feature compression and against one HDF5 group per node.

Maps are generated (``tests/graph_fixtures.py``) into a temporary folder; nothing here is a test.
"""

from __future__ import annotations

import os
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import h5py
import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "tests"))
from graph_fixtures import synthetic_graph

from imgnav.adapters.map_store import FeatureCompression, load_map, map_info, save_map
from imgnav.graph.model import MapGraph

Row = tuple[str, str, float, float]
JPEG_BYTES = 16_000  # a 320x240 indoor frame at JPEG q90 is 17 kB


def _best_of(repeats: int, fn: Callable[[], object]) -> float:
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def _raw_write(path: Path, data: bytes) -> None:
    with open(path, "wb") as f:
        f.write(data)
        f.flush()
        os.fsync(f.fileno())


def _save_per_node(graph: MapGraph, path: Path, compression: str | None) -> None:
    """The rejected layout: one group per node holding its views' arrays and fields (hloc-style)."""
    with h5py.File(path, "w") as f:
        for node in graph.nodes:
            g = f.create_group(f"nodes/{node.node_id}")
            g.attrs["stamp_ns"] = node.stamp_ns
            g.attrs["odom"] = np.nan if node.odom is None else (node.odom.x_m, node.odom.y_m, node.odom.yaw_rad)
            for name in ("keypoints", "descriptors"):
                data = np.concatenate([getattr(v.features, name) for v in node.views])
                g.create_dataset(name, data=data, compression=compression)
            g["kp_count"] = [len(v.features) for v in node.views]
            g["frame_id"] = [v.frame_id for v in node.views]
            jpeg = g.create_dataset("jpeg", (len(node.views),), dtype=h5py.vlen_dtype(np.uint8))
            for i, view in enumerate(node.views):
                jpeg[i] = np.frombuffer(view.jpeg, np.uint8)


def _load_per_node(path: Path) -> list[Any]:
    out = []
    with h5py.File(path, "r") as f:
        for g in f["nodes"].values():
            out.append([g[name][()] for name in ("keypoints", "descriptors", "kp_count", "frame_id", "jpeg")])
    return out


def _headline(tmp: Path) -> list[Row]:
    n = 1000
    graph = synthetic_graph(n, 8, 300, seed=1, jpeg_bytes=JPEG_BYTES)
    path, raw = tmp / "map.h5", tmp / "raw.bin"
    t_save = _best_of(3, lambda: save_map(graph, path))
    data = path.read_bytes()
    t_raw = _best_of(3, lambda: _raw_write(raw, data))
    t_read = _best_of(3, raw.read_bytes)
    t_load = _best_of(3, lambda: load_map(path))
    t_info = _best_of(3, lambda: map_info(path))
    group = f"map {n} nodes x8x300"
    return [
        (f"{group} size", "kB per node (none; baseline)", len(data) / n / 1e3, 1.0),
        (f"{group} save", "write+fsync same bytes, s (baseline)", t_raw, 1.0),
        (f"{group} save", "save_map, s", t_save, t_save / t_raw),
        (f"{group} load", "read the file's bytes, s (baseline)", t_read, 1.0),
        (f"{group} load", "load_map, s", t_load, t_load / t_read),
        (f"{group} load", "map_info, s", t_info, t_info / t_read),
    ]


def _layouts(tmp: Path) -> list[Row]:
    n = 200
    graph = synthetic_graph(n, 8, 300, seed=2, jpeg_bytes=JPEG_BYTES)
    variants: list[tuple[str, Callable[[Path], object], Callable[[Path], object]]] = [
        ("stacked, none (baseline)", lambda p: save_map(graph, p), load_map),
        ("stacked, lzf", lambda p: save_map(graph, p, compression=FeatureCompression.LZF), load_map),
        ("stacked, gzip", lambda p: save_map(graph, p, compression=FeatureCompression.GZIP), load_map),
        ("group per node, none", lambda p: _save_per_node(graph, p, None), _load_per_node),
        ("group per node, gzip", lambda p: _save_per_node(graph, p, "gzip"), _load_per_node),
    ]
    measured = []
    for name, save, load in variants:
        path = tmp / "layout.h5"
        t_save = _best_of(2, lambda: save(path))  # noqa: B023 - called inside the iteration
        t_load = _best_of(2, lambda: load(path))  # noqa: B023
        measured.append((name, path.stat().st_size / n / 1e3, t_save, t_load))
    base = measured[0]
    rows: list[Row] = []
    for column, label, unit in ((1, "size", "kB/node"), (2, "save", "s"), (3, "load", "s")):
        for m in measured:
            rows.append((f"layout {n} nodes {label}", f"{m[0]}, {unit}", m[column], m[column] / base[column]))
    return rows


def rows() -> list[Row]:
    with tempfile.TemporaryDirectory() as tmp:
        return _headline(Path(tmp)) + _layouts(Path(tmp))
