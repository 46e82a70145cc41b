"""Small maps built by hand for graph tests: synthetic JPEG views, random features, known stamps."""

from __future__ import annotations

import math

import cv2
import numpy as np

from imgnav.graph.model import Edge, EdgeKind, Features, MapGraph, Node, NodeFlag, PoseSource, RelativePose, View
from imgnav.session.model import Pose2D

SECOND_NS = 1_000_000_000
T0_NS = 1_700_000_000 * SECOND_NS  # an epoch-like start, as real stamps are


def make_view(rng: np.random.Generator, frame_id: str, pan_rad: float, stamp_ns: int, keypoints: int = 60) -> View:
    """A 48x64 view: a random-colour picture with the pan written on it, and random features."""
    image = np.full((48, 64, 3), rng.integers(0, 256, 3), dtype=np.uint8)
    cv2.putText(image, f"{math.degrees(pan_rad):.0f}", (4, 30), cv2.FONT_HERSHEY_SIMPLEX, 0.6, (255, 255, 255), 1)
    ok, buf = cv2.imencode(".jpg", image)
    assert ok
    kp = np.zeros((keypoints, 6), np.float32)
    kp[:, 0], kp[:, 1] = rng.uniform(0, 64, keypoints), rng.uniform(0, 48, keypoints)
    kp[:, 2] = 2.0
    desc = rng.integers(0, 256, (keypoints, 128), dtype=np.uint8)
    return View(frame_id, pan_rad, stamp_ns, buf.tobytes(), Features(kp, desc))


def make_node(
    rng: np.random.Generator, node_id: int, odom: Pose2D | None, stamp_ns: int, station: bool = False,
    pans_rad: tuple[float, ...] = (-0.5, 0.0, 0.5),
) -> Node:  # fmt: skip
    views = tuple(make_view(rng, f"f{node_id:03d}_{k}", p, stamp_ns + k, 40 + 10 * k) for k, p in enumerate(pans_rad))
    flags = {NodeFlag.STATION} if station else set()
    return Node(node_id, views, odom, stamp_ns, flags=flags)


def make_edge(graph: MapGraph, a: int, b: int, kind: EdgeKind, stamp_ns: int, inliers: int = 30) -> Edge:
    """An edge whose pose is the nodes' odometry difference (unit pose when one has none)."""
    oa, ob = graph.nodes[a].odom, graph.nodes[b].odom
    pose = RelativePose.between(oa, ob) if oa is not None and ob is not None else RelativePose(0.0, 0.0, 1.0)
    source = PoseSource.ESSENTIAL if inliers >= 15 else PoseSource.ODOMETRY
    return Edge(a, b, pose, source, inliers, 0, 1, kind, stamp_ns, 1.0 + pose.distance_m, 100.0)


def square_graph(seed: int = 0) -> MapGraph:
    """Seven nodes: a 1 m square loop 0-1-2-3 (route edges, loop edge 3-0), a recognised pair 4-5
    and an isolated node 6; node 2 is the station. Node k is stamped at k s, edge a-b at (b + 0.5) s
    (edge 3-0 at 3.5 s, 4-5 at 5.5 s). Degrees 2, 2, 2, 2, 1, 1, 0; components of 4, 2 and 1.
    """
    rng = np.random.default_rng(seed)
    poses = [Pose2D(0, 0, 0), Pose2D(1, 0, math.pi / 2), Pose2D(1, 1, math.pi), Pose2D(0, 1, -math.pi / 2),
             Pose2D(3, 0, 0), Pose2D(4, 0, 0), Pose2D(3, 2, 0)]  # fmt: skip
    graph = MapGraph(sources=["run.mcap"])
    for k, pose in enumerate(poses):
        graph.add_node(make_node(rng, k, pose, T0_NS + k * SECOND_NS, station=k == 2))
    half = SECOND_NS // 2
    for a, b, kind in ((0, 1, EdgeKind.ROUTE), (1, 2, EdgeKind.ROUTE), (2, 3, EdgeKind.ROUTE), (0, 3, EdgeKind.LOOP),
                       (4, 5, EdgeKind.RECOGNISED)):  # fmt: skip
        graph.add_edge(make_edge(graph, a, b, kind, T0_NS + b * SECOND_NS + half, inliers=10 + 10 * a))
    return graph
