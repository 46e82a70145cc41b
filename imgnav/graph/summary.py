"""Numbers about a map: [M07] Fig. 7's growth curve, ``inspect`` statistics, and a networkx view for export."""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import Any

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import EdgeKind, MapGraph, NodeFlag, PoseSource


def growth_curve(graph: MapGraph) -> tuple[NDArray[np.float64], NDArray[np.int64], NDArray[np.int64]]:
    """Vertex and edge counts of the map over time, [M07] Fig. 7 (from the nodes' and edges' stamps).

    Returns:
        ``(times_s, vertices, edges)``, each (E,) for E = nodes + edges events, in time order (a
        node before an edge of the same stamp): seconds since the first node, and the counts
        just after each event. Empty arrays for an empty map.
    """
    events = sorted([(n.stamp_ns, 0) for n in graph.nodes] + [(e.stamp_ns, 1) for e in graph.edges.values()])
    if not graph.nodes:
        return np.zeros(0, np.float64), np.zeros(0, np.int64), np.zeros(0, np.int64)
    t0 = min(n.stamp_ns for n in graph.nodes)
    is_edge = np.array([k for _t, k in events], dtype=np.int64)
    times_s = np.array([(t - t0) * 1e-9 for t, _k in events], dtype=np.float64)
    return times_s, np.cumsum(1 - is_edge).astype(np.int64), np.cumsum(is_edge).astype(np.int64)


def _median(values: Sequence[float]) -> float | None:
    return float(np.median(values)) if len(values) else None


def graph_stats(graph: MapGraph) -> dict[str, Any]:
    """A JSON-ready summary of the map (``inspect --json``).

    Returns:
        Counts (``nodes``, ``views``, ``edges``, ``edges_by_kind``), ``degree`` (min, mean,
        median, max), ``components`` (count, sizes largest first), ``isolated_nodes`` and
        ``station_nodes`` (ids), ``edge_pose`` (median and max |yaw| deg, median distance m,
        median inliers, share of essential-matrix poses) and ``keypoints_per_view_median``.
        Statistics of nothing are None.
    """
    deg = graph.degrees()
    g = nx.Graph()
    g.add_nodes_from(range(len(graph.nodes)))
    g.add_edges_from(graph.edges)
    sizes = sorted((len(c) for c in nx.connected_components(g)), reverse=True)
    edges = list(graph.edges.values())
    abs_yaw_deg = [abs(math.degrees(e.pose.yaw_rad)) for e in edges]
    return {
        "nodes": len(graph.nodes),
        "views": graph.view_count,
        "edges": len(edges),
        "edges_by_kind": {str(k): sum(e.kind == k for e in edges) for k in EdgeKind},
        "degree": {
            "min": int(deg.min()) if deg.size else None,
            "mean": float(deg.mean()) if deg.size else None,
            "median": _median(deg.tolist()),
            "max": int(deg.max()) if deg.size else None,
        },
        "components": {"count": len(sizes), "sizes": sizes},
        "isolated_nodes": [int(i) for i in np.flatnonzero(deg == 0)],
        "station_nodes": [n.node_id for n in graph.nodes if NodeFlag.STATION in n.flags],
        "edge_pose": {
            "median_abs_yaw_deg": _median(abs_yaw_deg),
            "max_abs_yaw_deg": max(abs_yaw_deg, default=None),
            "median_distance_m": _median([e.pose.distance_m for e in edges]),
            "median_inliers": _median([e.inliers for e in edges]),
            "essential_share": sum(e.source == PoseSource.ESSENTIAL for e in edges) / len(edges) if edges else None,
        },
        "keypoints_per_view_median": _median([len(v.features) for n in graph.nodes for v in n.views]),
    }


def to_networkx(graph: MapGraph) -> nx.Graph:
    """The map as an undirected networkx graph with GraphML-safe attributes (str, int, float, bool).

    Nodes are the node ids with ``views``, ``keypoints``, ``stamp_ns``, ``source``, ``flags``
    (comma-joined), ``frame_ids`` (semicolon-joined) and, with odometry, ``x_m``, ``y_m``,
    ``yaw_rad``. Edges carry every :class:`Edge` field flattened: ``a``, ``b`` (the pose is
    ``T_a_b``), ``yaw_rad``, ``direction_rad``, ``distance_m``, ``source``, ``inliers``,
    ``view_a``, ``view_b``, ``kind``, ``stamp_ns``, ``weight_s08``, ``weight_m07``. Graph
    attributes: ``builder``, ``sources`` (semicolon-joined), ``params_json``.
    """
    g = nx.Graph(builder=graph.builder, sources=";".join(graph.sources), params_json=graph.params_json)
    for node in graph.nodes:
        attrs: dict[str, Any] = {
            "views": len(node.views), "keypoints": node.keypoint_count, "stamp_ns": int(node.stamp_ns),
            "source": int(node.source), "flags": ",".join(sorted(node.flags)),
            "frame_ids": ";".join(v.frame_id for v in node.views),
        }  # fmt: skip
        if node.odom is not None:
            attrs |= {"x_m": float(node.odom.x_m), "y_m": float(node.odom.y_m), "yaw_rad": float(node.odom.yaw_rad)}
        g.add_node(node.node_id, **attrs)
    for e in graph.edges.values():
        g.add_edge(e.a, e.b, a=e.a, b=e.b, yaw_rad=float(e.pose.yaw_rad), direction_rad=float(e.pose.direction_rad),
                   distance_m=float(e.pose.distance_m), source=str(e.source), inliers=int(e.inliers),
                   view_a=int(e.view_a), view_b=int(e.view_b), kind=str(e.kind), stamp_ns=int(e.stamp_ns),
                   weight_s08=float(e.weight_s08), weight_m07=float(e.weight_m07))  # fmt: skip
    return g


__all__ = ["graph_stats", "growth_curve", "to_networkx"]
