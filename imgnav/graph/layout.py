"""Where to draw a map's nodes: odometry where known, edge poses or a seeded spring layout elsewhere."""

from __future__ import annotations

import math
from collections import deque

import networkx as nx
import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import Edge, MapGraph
from imgnav.session.model import Pose2D

LAYOUT_SEED = 0  # spring layout of nodes without odometry: fixed, so pictures are reproducible
_SPRING_MAX_NODES = 500  # networkx's spring layout needs scipy (not a dependency) from 500 nodes


def _chain_poses(graph: MapGraph, poses: dict[int, Pose2D]) -> None:
    """Place nodes reachable from placed ones by composing edge poses ``T_a_b`` (breadth first)."""
    adjacent: dict[int, list[Edge]] = {}
    for edge in graph.edges.values():  # MapGraph.neighbours scans every edge: too slow per node here
        adjacent.setdefault(edge.a, []).append(edge)
        adjacent.setdefault(edge.b, []).append(edge)
    frontier = deque(sorted(poses))
    while frontier:
        parent = frontier.popleft()
        for edge in sorted(adjacent.get(parent, []), key=lambda e: e.key):
            child = edge.b if edge.a == parent else edge.a
            if child in poses:
                continue
            p, t = poses[parent], edge.pose_from(parent)
            heading = p.yaw_rad + t.direction_rad
            poses[child] = Pose2D(p.x_m + t.distance_m * math.cos(heading), p.y_m + t.distance_m * math.sin(heading),
                                  p.yaw_rad + t.yaw_rad)  # fmt: skip
            frontier.append(child)


def layout_nodes(graph: MapGraph) -> NDArray[np.float64]:
    """Node positions for drawing: odometry where known, edge poses or a seeded spring layout elsewhere.

    A node without odometry but connected to one with it is placed by composing the edges' poses
    ``T_a_b`` from there; the rest (components without any odometry) go to the right of those,
    by a seeded networkx spring layout (a grid from 500 such nodes: networkx needs scipy there).

    Returns:
        (N, 2) float64 metres in the odometry frame, row i for node i.
    """
    n = len(graph.nodes)
    poses = {node.node_id: node.odom for node in graph.nodes if node.odom is not None}
    _chain_poses(graph, poses)
    pos = np.zeros((n, 2), dtype=np.float64)
    for i, pose in poses.items():
        pos[i] = (pose.x_m, pose.y_m)
    rest = [i for i in range(n) if i not in poses]
    if not rest:
        return pos
    side_m = max(1.0, math.sqrt(len(rest)))
    left_m = float(pos[list(poses)].max(axis=0)[0]) + 1.0 if poses else 0.0
    if len(rest) < _SPRING_MAX_NODES:
        g = nx.Graph()
        g.add_nodes_from(rest)
        g.add_edges_from(k for k in graph.edges if k[0] in g and k[1] in g)
        spring = nx.spring_layout(g, seed=LAYOUT_SEED, method="force", weight=None, scale=side_m / 2.0,
                                  center=(left_m + side_m / 2.0, 0.0))  # fmt: skip
        pos[rest] = [spring[i] for i in rest]
    else:
        columns = math.ceil(side_m)
        pos[rest] = [(left_m + k % columns, -(k // columns)) for k in range(len(rest))]
    return pos


__all__ = ["LAYOUT_SEED", "layout_nodes"]
