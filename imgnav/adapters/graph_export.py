"""The map in other tools' formats: GraphML (networkx, Gephi, yEd), JSON, and an MCAP scene for Foxglove.

Exports carry the graph's structure, poses and statistics, never images or descriptors (the map
file keeps those). Files appear under their name only once complete (``NAME.partial``, fsync,
rename), so an existing file is never replaced by a half-written one.
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Callable
from pathlib import Path
from typing import IO, Any

import networkx as nx

from imgnav import __version__
from imgnav.adapters.mcap import SessionWriter
from imgnav.errors import InputError, MappingError
from imgnav.graph.layout import layout_nodes
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, NodeFlag
from imgnav.graph.summary import graph_stats, to_networkx

GRAPH_TOPIC = "/imgnav/graph"
GRAPH_FRAME = "map"
JSON_FORMAT = "imgnav-graph"
JSON_FORMAT_VERSION = 1
_RGBA = dict[str, float]
_NODE_RGBA: _RGBA = {"r": 0.45, "g": 0.45, "b": 0.45, "a": 1.0}  # the colours of imgnav.graph.draw
_STATION_RGBA: _RGBA = {"r": 1.0, "g": 0.0, "b": 0.0, "a": 1.0}
_EDGE_RGBA: dict[EdgeKind, _RGBA] = {
    EdgeKind.ROUTE: {"r": 0.6, "g": 0.6, "b": 0.6, "a": 1.0},
    EdgeKind.LOOP: {"r": 1.0, "g": 0.55, "b": 0.0, "a": 1.0},
    EdgeKind.RECOGNISED: {"r": 0.0, "g": 0.43, "b": 0.78, "a": 1.0},
}
_NODE_DIAMETER_M = 0.15
_IDENTITY = {"x": 0.0, "y": 0.0, "z": 0.0, "w": 1.0}


def _write_atomic(path: Path, write: Callable[[IO[bytes]], object]) -> Path:
    path = Path(path)
    partial = path.with_name(path.name + ".partial")
    try:
        with open(partial, "wb") as file:
            write(file)
            file.flush()
            os.fsync(file.fileno())
        partial.replace(path)
    except OSError as err:
        partial.unlink(missing_ok=True)
        msg = f"cannot write {path}: {err.strerror}; check that its folder exists and is writable"
        raise InputError(msg) from err
    return path


def export_graphml(graph: MapGraph, path: Path) -> Path:
    """Write the map as GraphML (the attributes of :func:`imgnav.graph.draw.to_networkx`).

    Raises:
        InputError: the file cannot be written.
    """
    g = to_networkx(graph)
    return _write_atomic(path, lambda file: nx.write_graphml(g, file))


def _finite(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None  # JSON has no inf or NaN


def _node_json(node: Node) -> dict[str, Any]:
    odom = None if node.odom is None else {"x_m": node.odom.x_m, "y_m": node.odom.y_m, "yaw_rad": node.odom.yaw_rad}
    views = [{"frame_id": v.frame_id, "pan_rad": v.pan_rad, "stamp_ns": v.stamp_ns, "keypoints": len(v.features),
              "jpeg_bytes": len(v.jpeg)} for v in node.views]  # fmt: skip
    return {"id": node.node_id, "stamp_ns": node.stamp_ns, "source": node.source, "flags": sorted(node.flags),
            "odom": odom, "views": views}  # fmt: skip


def _edge_json(edge: Edge) -> dict[str, Any]:
    pose = {"yaw_rad": edge.pose.yaw_rad, "direction_rad": edge.pose.direction_rad, "distance_m": edge.pose.distance_m}
    return {"a": edge.a, "b": edge.b, "kind": str(edge.kind), "source": str(edge.source), "inliers": edge.inliers,
            "view_a": edge.view_a, "view_b": edge.view_b, "stamp_ns": edge.stamp_ns, "T_a_b": pose,
            "weight_s08": _finite(edge.weight_s08), "weight_m07": _finite(edge.weight_m07)}  # fmt: skip


def graph_json(graph: MapGraph) -> dict[str, Any]:
    """The map as a JSON-ready dict: nodes, edges (``T_a_b``), statistics and provenance.

    Raises:
        MappingError: the map's recorded params are not valid JSON.
    """
    try:
        params = json.loads(graph.params_json)
    except json.JSONDecodeError as err:
        msg = f"the map's recorded params are not valid JSON ({err}); rebuild the map"
        raise MappingError(msg) from err
    return {
        "format": JSON_FORMAT, "format_version": JSON_FORMAT_VERSION, "tool_version": __version__,
        "builder": graph.builder, "sources": list(graph.sources), "params": params,
        "nodes": [_node_json(n) for n in graph.nodes],
        "edges": [_edge_json(e) for e in sorted(graph.edges.values(), key=lambda e: e.key)],
        "stats": graph_stats(graph),
    }  # fmt: skip


def export_json(graph: MapGraph, path: Path) -> Path:
    """Write :func:`graph_json` with sorted keys (stable, diffable output).

    Raises:
        InputError: the file cannot be written.
        MappingError: the map's recorded params are not valid JSON.
    """
    text = json.dumps(graph_json(graph), indent=2, sort_keys=True, allow_nan=False) + "\n"
    return _write_atomic(path, lambda file: file.write(text.encode("utf-8")))


def _point(xy: Any, z_m: float = 0.0) -> dict[str, float]:
    return {"x": float(xy[0]), "y": float(xy[1]), "z": z_m}


def graph_scene_msg(graph: MapGraph, stamp_ns: int) -> dict[str, Any]:
    """The map as a foxglove SceneUpdate in frame ``map``: a sphere per node (stations red), a line
    per edge coloured by kind, a text label per node. Nodes sit at :func:`layout_nodes` positions."""
    pos = layout_nodes(graph)
    stamp = {"sec": stamp_ns // 1_000_000_000, "nanosec": stamp_ns % 1_000_000_000}
    spheres, texts, lines = [], [], []
    for node in graph.nodes:
        station = NodeFlag.STATION in node.flags
        pose = {"position": _point(pos[node.node_id]), "orientation": _IDENTITY}
        size = _NODE_DIAMETER_M * (2.0 if station else 1.0)
        spheres.append({"pose": pose, "size": {"x": size, "y": size, "z": size},
                        "color": _STATION_RGBA if station else _NODE_RGBA})  # fmt: skip
        label = {"position": _point(pos[node.node_id], 0.25), "orientation": _IDENTITY}
        texts.append({"pose": label, "billboard": True, "font_size": 14.0, "scale_invariant": True,
                      "color": _NODE_RGBA, "text": f"{node.node_id}" + (" station" if station else "")})  # fmt: skip
    for edge in sorted(graph.edges.values(), key=lambda e: e.key):
        lines.append({"type": 2, "pose": {"position": _point((0.0, 0.0)), "orientation": _IDENTITY},
                      "thickness": 0.03, "scale_invariant": False, "points": [_point(pos[edge.a]), _point(pos[edge.b])],
                      "color": _EDGE_RGBA[edge.kind], "colors": [], "indices": []})  # fmt: skip
    metadata = [{"key": "nodes", "value": str(len(graph.nodes))}, {"key": "edges", "value": str(len(graph.edges))},
                {"key": "builder", "value": graph.builder}]  # fmt: skip
    entity = {
        "timestamp": stamp, "frame_id": GRAPH_FRAME, "id": "graph", "lifetime": {"sec": 0, "nanosec": 0},
        "frame_locked": False, "metadata": metadata, "arrows": [], "cubes": [], "spheres": spheres, "cylinders": [],
        "lines": lines, "triangles": [], "texts": texts, "models": [],
    }  # fmt: skip
    return {"deletions": [{"timestamp": stamp, "type": 1, "id": ""}], "entities": [entity]}


def export_mcap(graph: MapGraph, path: Path) -> Path:
    """Write the map as one SceneUpdate on ``/imgnav/graph`` (open in Foxglove's 3D panel, frame ``map``).

    The message is stamped with the map's last node or edge stamp (0 for an empty map).

    Raises:
        SessionError: the file cannot be written.
    """
    stamps = [n.stamp_ns for n in graph.nodes] + [e.stamp_ns for e in graph.edges.values()]
    stamp_ns = max(stamps, default=0)
    metadata = {"content": "graph", "builder": graph.builder, "sources": ";".join(graph.sources)}
    with SessionWriter(Path(path), metadata=metadata) as writer:
        writer.write_message(GRAPH_TOPIC, "foxglove_msgs/msg/SceneUpdate", graph_scene_msg(graph, stamp_ns), stamp_ns)
    return Path(path)


__all__ = ["GRAPH_TOPIC", "export_graphml", "export_json", "export_mcap", "graph_json", "graph_scene_msg"]
