"""The map file's schema version 1: how a :class:`MapGraph` and its retrieval index lie in HDF5.

Layout: per-item fields are stacked into one dataset per field, not one group per node, so a
load is a few dozen whole-dataset reads sliced in numpy (see the README section "Map file"):

::

    /                 attrs format="imgnav-map", schema_version=1, tool_version, created_utc,
                      builder, sources (JSON list), params (JSON)
    /nodes            node_id int32 (N,), odom float64 (N, 3) x_m, y_m, yaw_rad (NaN: none),
                      stamp_ns int64, source int32, flags str (comma-separated NodeFlag values),
                      view_start int64, view_count int32
    /views            frame_id str (V,), pan_rad float64, stamp_ns int64, kp_start int64,
                      kp_count int32, jpeg vlen uint8
    /features         keypoints float32 (K, 6), descriptors uint8 (K, 128); chunked along K
    /edges            a, b int32 (E,), yaw_rad, direction_rad, distance_m float64, source str,
                      kind str, inliers int32, view_a, view_b int32, stamp_ns int64,
                      weight_s08, weight_m07 float64
    /index            (optional) centres float32, mean, components, vectors float16, keys int64;
                      attrs root_sift, descriptor ("dense" or "sift"; absent in older maps: "sift"),
                      dense_width_px, dense_step_px, dense_sizes_px, dense_query_crop, vocabularies
                      (dense only; centres then stack that many vocabularies)

Features are stored uncompressed in chunks of :data:`FEATURE_CHUNK_ROWS` rows. Measured on a
200-node map of SIFT-like features and 16 kB JPEGs (``python benchmarks/run.py map``): gzip made
the file 19 % smaller (a quarter of the feature bytes; JPEGs do not compress) for 28x the save
time and 8x the load time; lzf saved 5 % for 6.7x and 5.2x. One group per node was 3.4x slower
to save and 2.7x slower to load than these stacked datasets. Chunks of 512 to 16384 rows made
no measurable difference to a whole-map load (one-off measurement); 4096 rows (512 KiB of descriptors, under HDF5's
1 MiB chunk cache) covers one node of 8 views x 500 keypoints for later per-node reads.
Enums are stored as their string values, so a new member never renumbers old files.
"""

from __future__ import annotations

import json
import math
from datetime import UTC, datetime
from enum import StrEnum
from pathlib import Path
from typing import Any

import h5py
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import MappingError
from imgnav.graph.model import Edge, EdgeKind, Features, MapGraph, Node, NodeFlag, PoseSource, RelativePose, View
from imgnav.session import Pose2D

FORMAT = "imgnav-map"
SCHEMA_VERSION = 1
FEATURE_CHUNK_ROWS = 4096  # one node of 8 views x 500 keypoints; 512 KiB descriptor chunks
BUILD_HINT = "rebuild it with 'imgnav graph build' or restore a good copy"


class FeatureCompression(StrEnum):
    """HDF5 filter on the feature datasets (loading reads any of them)."""

    NONE = "none"  # the default: fastest to write and load
    LZF = "lzf"
    GZIP = "gzip"


# --- writing -------------------------------------------------------------------------------------------------------


def write_graph(f: h5py.File, graph: MapGraph, tool_version: str, compression: FeatureCompression) -> None:
    f.attrs.update(
        {
            "format": FORMAT,
            "schema_version": np.int64(SCHEMA_VERSION),
            "tool_version": tool_version,
            "created_utc": datetime.now(UTC).strftime("%Y-%m-%dT%H:%M:%S.%fZ"),
            "builder": graph.builder,
            "sources": json.dumps(graph.sources),
            "params": graph.params_json,
        }
    )
    views = [v for node in graph.nodes for v in node.views]
    _write_nodes(f.create_group("nodes"), graph.nodes)
    _write_views(f.create_group("views"), views)
    _write_features(f.create_group("features"), views, compression)
    _write_edges(f.create_group("edges"), list(graph.edges.values()))


def _write_nodes(g: h5py.Group, nodes: list[Node]) -> None:
    view_count = np.array([len(n.views) for n in nodes], dtype=np.int32)
    odom = np.full((len(nodes), 3), np.nan)
    for i, n in enumerate(nodes):
        if n.odom is not None:
            odom[i] = (n.odom.x_m, n.odom.y_m, n.odom.yaw_rad)
    g["node_id"] = np.array([n.node_id for n in nodes], dtype=np.int32)
    g["odom"] = odom
    g["stamp_ns"] = np.array([n.stamp_ns for n in nodes], dtype=np.int64)
    g["source"] = np.array([n.source for n in nodes], dtype=np.int32)
    _put_str(g, "flags", [",".join(sorted(n.flags)) for n in nodes])
    g["view_start"] = _starts(view_count)
    g["view_count"] = view_count


def _write_views(g: h5py.Group, views: list[View]) -> None:
    kp_count = np.array([len(v.features) for v in views], dtype=np.int32)
    _put_str(g, "frame_id", [v.frame_id for v in views])
    g["pan_rad"] = np.array([v.pan_rad for v in views], dtype=np.float64)
    g["stamp_ns"] = np.array([v.stamp_ns for v in views], dtype=np.int64)
    g["kp_start"] = _starts(kp_count)
    g["kp_count"] = kp_count
    jpeg = np.empty(len(views), dtype=object)
    for i, v in enumerate(views):  # one by one: equal lengths would otherwise broadcast as 2-D
        jpeg[i] = np.frombuffer(v.jpeg, dtype=np.uint8)
    g.create_dataset("jpeg", data=jpeg, dtype=h5py.vlen_dtype(np.uint8))


def _write_features(g: h5py.Group, views: list[View], compression: FeatureCompression) -> None:
    filters: dict[str, Any] = {} if compression == FeatureCompression.NONE else {"compression": str(compression)}
    for name, width, dtype in (("keypoints", 6, np.float32), ("descriptors", 128, np.uint8)):
        parts = [getattr(v.features, name) for v in views]
        data = np.concatenate(parts) if parts else np.empty((0, width), dtype=dtype)
        rows = min(FEATURE_CHUNK_ROWS, max(1, len(data)))  # a chunk is allocated whole: no bigger than the data
        g.create_dataset(
            name, data=data.astype(dtype, copy=False), chunks=(rows, width), maxshape=(None, width),
            **filters,
        )  # fmt: skip


def _write_edges(g: h5py.Group, edges: list[Edge]) -> None:
    for name in ("a", "b", "inliers", "view_a", "view_b"):
        g[name] = np.array([getattr(e, name) for e in edges], dtype=np.int32)
    for name in ("yaw_rad", "direction_rad", "distance_m"):
        g[name] = np.array([getattr(e.pose, name) for e in edges], dtype=np.float64)
    g["stamp_ns"] = np.array([e.stamp_ns for e in edges], dtype=np.int64)
    g["weight_s08"] = np.array([e.weight_s08 for e in edges], dtype=np.float64)
    g["weight_m07"] = np.array([e.weight_m07 for e in edges], dtype=np.float64)
    _put_str(g, "source", [str(e.source) for e in edges])
    _put_str(g, "kind", [str(e.kind) for e in edges])


def _put_str(g: h5py.Group, name: str, values: list[str]) -> None:
    g.create_dataset(name, data=np.array(values, dtype=object), dtype=h5py.string_dtype(), shape=(len(values),))


def _starts(counts: NDArray[np.int32]) -> NDArray[np.int64]:
    return np.cumsum(counts, dtype=np.int64) - counts


# --- reading -------------------------------------------------------------------------------------------------------


def check_header(f: h5py.File, path: Path) -> None:
    fmt = f.attrs.get("format")
    fmt = fmt.decode() if isinstance(fmt, bytes) else fmt
    if fmt != FORMAT:
        found = "no 'format' attribute" if fmt is None else f"format {fmt!r}"
        msg = f"{path} is an HDF5 file but not an imgnav map ({found}); pass a map written by 'imgnav graph build'"
        raise MappingError(msg)
    version = f.attrs.get("schema_version")
    if not isinstance(version, int | np.integer):
        msg = f"map {path} has no integer schema_version attribute; {BUILD_HINT}"
        raise MappingError(msg)
    if int(version) != SCHEMA_VERSION:
        msg = (f"map {path} has schema version {int(version)}, this imgnav reads version {SCHEMA_VERSION}; "
               "rebuild it with 'imgnav graph build' or upgrade imgnav")  # fmt: skip
        raise MappingError(msg)


def read_graph(f: h5py.File, path: Path) -> MapGraph:
    nodes, views, feats, edges = (_read_group(f[name]) for name in ("nodes", "views", "features", "edges"))
    n, v, k = len(nodes["node_id"]), len(views["frame_id"]), len(feats["descriptors"])
    _check_lengths(path, "nodes", nodes, n)
    _check_lengths(path, "views", views, v)
    _check_lengths(path, "features", feats, k)
    _check_lengths(path, "edges", edges, len(edges["a"]))
    _check_offsets(path, "view", nodes["view_start"], nodes["view_count"], v)
    _check_offsets(path, "keypoint", views["kp_start"], views["kp_count"], k)
    if not np.array_equal(nodes["node_id"], np.arange(n)):
        msg = f"map {path} has node ids that are not 0..{n - 1} in order; {BUILD_HINT}"
        raise MappingError(msg)
    graph = MapGraph(builder=str_attr(f.attrs, "builder"), sources=read_sources(f.attrs))
    graph.params_json = str_attr(f.attrs, "params")
    graph.nodes = _nodes(nodes, _views(views, feats))
    for edge in _edges(edges, path):
        graph.add_edge(edge)
    return graph


def _read_group(g: h5py.Group) -> dict[str, NDArray[Any]]:
    out: dict[str, NDArray[Any]] = {}
    for name, ds in g.items():
        is_str = h5py.check_string_dtype(ds.dtype) is not None
        out[name] = np.asarray(ds.asstr()[()] if is_str else ds[()])
    return out


def _check_lengths(path: Path, group: str, data: dict[str, NDArray[Any]], n: int) -> None:
    bad = {name: len(a) for name, a in data.items() if len(a) != n}
    if bad:
        msg = f"map {path} is truncated or corrupt: /{group} datasets disagree in length ({bad} vs {n}); {BUILD_HINT}"
        raise MappingError(msg)


def _check_offsets(path: Path, what: str, start: NDArray[Any], count: NDArray[Any], total: int) -> None:
    if np.any(count < 0) or not np.array_equal(start, _starts(count)) or int(count.sum()) != total:
        msg = f"map {path} is truncated or corrupt: {what} offsets do not cover the {total} stored; {BUILD_HINT}"
        raise MappingError(msg)


def _views(views: dict[str, NDArray[Any]], feats: dict[str, NDArray[Any]]) -> list[View]:
    keypoints, descriptors = feats["keypoints"], feats["descriptors"]
    bounds = np.stack([views["kp_start"], views["kp_start"] + views["kp_count"]], axis=1).tolist()
    return [
        View(str(frame_id), pan, stamp, jpeg.tobytes(), Features(keypoints[lo:hi], descriptors[lo:hi]))
        for frame_id, pan, stamp, jpeg, (lo, hi) in zip(
            views["frame_id"], views["pan_rad"].tolist(), views["stamp_ns"].tolist(), views["jpeg"], bounds, strict=True
        )
    ]


def _nodes(nodes: dict[str, NDArray[Any]], views: list[View]) -> list[Node]:
    flag_sets = {text: {NodeFlag(f) for f in text.split(",")} if text else set() for text in set(nodes["flags"])}
    odom_rows = nodes["odom"].tolist()
    out = []
    for i, (start, count, stamp, source, flags) in enumerate(
        zip(nodes["view_start"].tolist(), nodes["view_count"].tolist(), nodes["stamp_ns"].tolist(),
            nodes["source"].tolist(), nodes["flags"], strict=True)
    ):  # fmt: skip
        x, y, yaw = odom_rows[i]
        odom = None if math.isnan(x) else Pose2D(x, y, yaw)
        out.append(Node(i, tuple(views[start : start + count]), odom, stamp, source, set(flag_sets[flags])))
    return out


def _edges(edges: dict[str, NDArray[Any]], path: Path) -> list[Edge]:
    cols = {name: a.tolist() for name, a in edges.items()}
    try:
        kinds, sources = [EdgeKind(k) for k in cols["kind"]], [PoseSource(s) for s in cols["source"]]
    except ValueError as err:
        msg = f"map {path} has an edge kind or pose source this imgnav does not know ({err}); upgrade imgnav"
        raise MappingError(msg) from err
    return [
        Edge(a, b, RelativePose(yaw, d, dist), src, inl, va, vb, kind, stamp, w8, w7)
        for a, b, yaw, d, dist, src, inl, va, vb, kind, stamp, w8, w7 in zip(
            cols["a"], cols["b"], cols["yaw_rad"], cols["direction_rad"], cols["distance_m"], sources,
            cols["inliers"], cols["view_a"], cols["view_b"], kinds, cols["stamp_ns"], cols["weight_s08"],
            cols["weight_m07"], strict=True,
        )
    ]  # fmt: skip


def str_attr(attrs: h5py.AttributeManager, name: str) -> str:
    value = attrs[name]
    return value.decode() if isinstance(value, bytes) else str(value)


def read_sources(attrs: h5py.AttributeManager) -> list[str]:
    sources = json.loads(str_attr(attrs, "sources"))
    if not isinstance(sources, list) or not all(isinstance(s, str) for s in sources):
        msg = f"the 'sources' attribute is not a JSON list of strings: {sources!r}"
        raise ValueError(msg)
    return sources


__all__ = ["BUILD_HINT", "FEATURE_CHUNK_ROWS", "FORMAT", "SCHEMA_VERSION", "FeatureCompression", "check_header",
           "read_graph", "read_sources", "str_attr", "write_graph"]  # fmt: skip
