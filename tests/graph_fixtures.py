"""Generated topological maps with known content, for map-store, planner and localiser tests.

``synthetic_graph`` builds a :class:`MapGraph` whose descriptors have SIFT's statistics (clipped
at 0.2 of the unit norm and scaled by 512, a quarter of the bins zero), so compression figures
measured on it match those of real SIFT: gzip keeps 73 % of both (checked on ten floor-dev images).
"""

from __future__ import annotations

import hashlib
import math

import numpy as np
from numpy.typing import NDArray

from imgnav.graph.model import (
    Edge,
    EdgeKind,
    Features,
    MapGraph,
    Node,
    NodeFlag,
    PoseSource,
    RelativePose,
    View,
)
from imgnav.session import Pose2D

STAMP0_NS = 1_700_000_000_000_000_000


def sift_like_descriptors(rng: np.random.Generator, n: int) -> NDArray[np.uint8]:
    """(n, 128) uint8 descriptors distributed like OpenCV's SIFT (gamma bins, clip 0.2, x512)."""
    raw = rng.gamma(0.25, 1.0, (n, 128))
    raw /= np.maximum(np.linalg.norm(raw, axis=1, keepdims=True), 1e-12)
    raw = np.minimum(raw, 0.2)
    raw /= np.maximum(np.linalg.norm(raw, axis=1, keepdims=True), 1e-12)
    return np.clip(np.round(raw * 512.0), 0, 255).astype(np.uint8)


def sift_like_keypoints(rng: np.random.Generator, n: int, width: int = 320, height: int = 240) -> NDArray[np.float32]:
    """(n, 6) float32 keypoints: x, y px in the image, size px, angle deg, response, octave."""
    kp = np.empty((n, 6), dtype=np.float32)
    kp[:, 0] = rng.uniform(0, width, n)
    kp[:, 1] = rng.uniform(0, height, n)
    kp[:, 2] = rng.uniform(1.5, 40.0, n)
    kp[:, 3] = rng.uniform(0, 360.0, n)
    kp[:, 4] = rng.uniform(0.0, 0.1, n)
    kp[:, 5] = rng.integers(0, 4, n) * 256 + rng.integers(0, 4, n)
    return kp


def synthetic_graph(
    n_nodes: int, n_views: int, n_kp: int, seed: int = 0, jpeg_bytes: int = 512, n_edges: int | None = None
) -> MapGraph:
    """A map of ``n_nodes`` nodes with ``n_views`` views of ``n_kp`` keypoints each.

    Node 1 (when there is one) has no odometry; every third node is a station; views' keypoint
    counts vary by +-10 % around ``n_kp`` (at least 1) so offsets are exercised. Edges chain the
    nodes (route) plus ``n_edges - (n_nodes - 1)`` random loop/recognised edges (default: a
    fifth of the nodes), with every field set and both enums varied.

    Args:
        n_nodes, n_views, n_kp: sizes.
        seed: the generator's seed; equal arguments give equal maps.
        jpeg_bytes: length of each view's (random, incompressible like JPEG) image bytes.
        n_edges: total edge count (at least the chain's ``n_nodes - 1`` when ``n_nodes > 1``).
    """
    rng = np.random.default_rng(seed)
    # rows are drawn from a pool: SIFT-like sampling is slow and a 1000-node map has 2.4 M rows
    pool = sift_like_descriptors(rng, min(max(1, n_nodes * n_views * n_kp), 1 << 15))
    graph = MapGraph(builder="sequence" if seed % 2 == 0 else "incremental", sources=[f"run_{seed}.mcap", "b.mcap"])
    graph.params_json = f'{{"seed": {seed}, "mapping": {{"match_min": 10}}, "name": "t\\u00e9st"}}'
    for i in range(n_nodes):
        views = []
        for j in range(n_views):
            k = max(1, int(n_kp * rng.uniform(0.9, 1.1))) if n_kp > 0 else 0
            features = Features(sift_like_keypoints(rng, k), pool[rng.integers(0, len(pool), k)])
            stamp = STAMP0_NS + (i * n_views + j) * 100_000_000
            jpeg = b"\xff\xd8" + rng.bytes(max(0, jpeg_bytes - 4)) + b"\xff\xd9"
            views.append(View(f"img_{i:05d}_{j}", math.remainder(0.7 * j - 1.4, 2 * math.pi), stamp, jpeg, features))
        odom = None if i == 1 else Pose2D(0.5 * i, float(rng.normal()), math.remainder(0.3 * i, 2 * math.pi))
        flags = {NodeFlag.STATION} if i % 3 == 0 else set()
        stamp_ns = views[0].stamp_ns if views else STAMP0_NS + i
        graph.add_node(Node(i, tuple(views), odom, stamp_ns, source=i % 2, flags=flags))
    for a in range(n_nodes - 1):
        graph.add_edge(_edge(rng, a, a + 1, EdgeKind.ROUTE, n_views))
    extra = (n_nodes // 5 if n_edges is None else n_edges - (n_nodes - 1)) if n_nodes > 2 else 0
    kinds = (EdgeKind.LOOP, EdgeKind.RECOGNISED)
    free = [(a, b) for a in range(n_nodes) for b in range(a + 2, n_nodes)]  # pairs the chain does not hold
    for e, i in enumerate(rng.permutation(len(free))[:extra].tolist()):
        a, b = free[i] if e % 3 else free[i][::-1]  # some edges stated from the higher id
        graph.add_edge(_edge(rng, a, b, kinds[e % 2], n_views))
    return graph


def _edge(rng: np.random.Generator, a: int, b: int, kind: EdgeKind, n_views: int) -> Edge:
    essential = bool(rng.random() < 0.7)
    pose = RelativePose(float(rng.uniform(-3, 3)), float(rng.uniform(-3, 3)), float(rng.uniform(0.25, 3.0)))
    return Edge(
        a=a,
        b=b,
        pose=pose,
        source=PoseSource.ESSENTIAL if essential else PoseSource.ODOMETRY,
        inliers=int(rng.integers(10, 300)) if essential else 0,
        view_a=int(rng.integers(0, n_views)) if essential and n_views else -1,
        view_b=int(rng.integers(0, n_views)) if essential and n_views else -1,
        kind=kind,
        stamp_ns=STAMP0_NS + int(rng.integers(0, 10**12)),
        weight_s08=float(rng.uniform(0.1, 20.0)),
        weight_m07=float(100.0 + 10 * rng.integers(-3, 4)),
    )


def descriptor_digest(graph: MapGraph) -> str:
    """SHA-256 over every view's keypoints and descriptors in node order (identifies a map's content)."""
    h = hashlib.sha256()
    for node in graph.nodes:
        for view in node.views:
            h.update(view.features.keypoints.tobytes())
            h.update(view.features.descriptors.tobytes())
    return h.hexdigest()


def assert_graphs_equal(got: MapGraph, want: MapGraph) -> None:
    """Every field of every node, view, edge and the map's header, exactly (arrays by dtype and bytes)."""
    assert (got.builder, got.sources, got.params_json) == (want.builder, want.sources, want.params_json)
    assert len(got.nodes) == len(want.nodes)
    for g, w in zip(got.nodes, want.nodes, strict=True):
        assert (g.node_id, g.odom, g.stamp_ns, g.source, g.flags) == (w.node_id, w.odom, w.stamp_ns, w.source, w.flags)
        assert all(isinstance(f, NodeFlag) for f in g.flags)
        assert len(g.views) == len(w.views)
        for gv, wv in zip(g.views, w.views, strict=True):
            assert (gv.frame_id, gv.pan_rad, gv.stamp_ns, gv.jpeg) == (wv.frame_id, wv.pan_rad, wv.stamp_ns, wv.jpeg)
            assert isinstance(gv.jpeg, bytes) and isinstance(gv.frame_id, str) and isinstance(gv.stamp_ns, int)
            for name in ("keypoints", "descriptors"):
                ga, wa = getattr(gv.features, name), getattr(wv.features, name)
                assert ga.dtype == wa.dtype and ga.shape == wa.shape and ga.tobytes() == wa.tobytes()
    assert list(got.edges) == list(want.edges)
    for key, edge in want.edges.items():
        assert got.edges[key] == edge
        assert type(got.edges[key].kind) is EdgeKind and type(got.edges[key].source) is PoseSource
