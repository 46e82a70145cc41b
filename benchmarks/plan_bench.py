"""Route planning speed ([S08] II-D, [M07] III-C) on synthetic map-like graphs of 1k, 10k and 100k nodes.

Rows (value: milliseconds; ratio: cost against the baseline row of its group):
- plan build: the one-off :class:`Planner` construction (CSR adjacency and components) against
  building a ``networkx.Graph`` of the same weighted edges (baseline).
- plan query: the median of 20 random source/target queries, :meth:`Planner.route` against
  ``networkx.dijkstra_path`` on the same queries (baseline, 1k and 10k nodes); at 100k nodes the
  baseline row is the 50 ms budget per query, and a last row times the worst case, a 100k-node
  chain planned end to end (the route has 100k nodes to walk back and sum).

A synthetic map puts node k on a jittered 0.5 m lattice (the stop spacing) with a random heading;
its edges are a random spanning tree of the lattice (the route chains) plus 5% local lattice edges
as loop closures, about 2.1 edges per node, weighted as the builder weights them ([S08] II-D
``alpha |theta| + beta ||T||``). Nodes have no views. Nothing here is a test.
"""

from __future__ import annotations

import math
import statistics
import time
from collections.abc import Callable
from typing import TypeVar

import networkx as nx
import numpy as np
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import minimum_spanning_tree

from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.graph.plan import Planner
from imgnav.params import GraphParams
from imgnav.session.model import Pose2D

Row = tuple[str, str, float, float]
SIZES = (1_000, 10_000, 100_000)
NETWORKX_MAX_NODES = 10_000  # networkx Dijkstra is ~0.4 s a query at 100k nodes: no baseline there
QUERIES = 20
BUDGET_MS = 50.0
SPACING_M = 0.5  # [S08] Alg. 1: a stop every 0.5 m
LOOP_FRACTION = 0.05
T = TypeVar("T")


def _lattice_edges(nodes: int, side: int) -> np.ndarray:
    ids = np.arange(nodes)
    right = ids[(ids % side < side - 1) & (ids + 1 < nodes)]
    up = ids[ids + side < nodes]
    return np.concatenate([np.stack([right, right + 1], 1), np.stack([up, up + side], 1)])


def synthetic_map(nodes: int, seed: int = 0) -> MapGraph:
    """A map-like graph: lattice positions, spanning-tree route chains and a few local loops."""
    rng = np.random.default_rng(seed)
    side = math.ceil(math.sqrt(nodes))
    ids = np.arange(nodes)
    x_m = (ids % side) * SPACING_M + rng.normal(0.0, 0.05, nodes)
    y_m = (ids // side) * SPACING_M + rng.normal(0.0, 0.05, nodes)
    yaw_rad = rng.uniform(-math.pi, math.pi, nodes)
    lattice = _lattice_edges(nodes, side)
    random_w = coo_matrix((rng.uniform(1.0, 2.0, len(lattice)), (lattice[:, 0], lattice[:, 1])), shape=(nodes, nodes))
    tree = minimum_spanning_tree(random_w.tocsr()).tocoo()
    in_tree = set(zip(tree.row.tolist(), tree.col.tolist(), strict=True))
    spare = [(int(a), int(b)) for a, b in lattice if (a, b) not in in_tree and (b, a) not in in_tree]
    loops = [spare[i] for i in rng.choice(len(spare), int(LOOP_FRACTION * nodes), replace=False)]
    graph = MapGraph(sources=["synthetic"])
    poses = [Pose2D(float(x), float(y), float(t)) for x, y, t in zip(x_m, y_m, yaw_rad, strict=True)]
    for k, pose in enumerate(poses):
        graph.add_node(Node(k, (), pose, k))
    g = GraphParams()
    chains = [(EdgeKind.ROUTE, (int(a), int(b))) for a, b in zip(tree.row, tree.col, strict=True)]
    for kind, (a, b) in chains + [(EdgeKind.LOOP, e) for e in loops]:
        rel = RelativePose.between(poses[a], poses[b])
        w = g.turn_s_per_rad * abs(rel.yaw_rad) + g.drive_s_per_m * rel.distance_m
        m07 = g.weight_initial + g.weight_step * float(rng.integers(-3, 4))
        graph.edges[(min(a, b), max(a, b))] = Edge(a, b, rel, PoseSource.ODOMETRY, 0, -1, -1, kind, 0, w, m07)
    return graph


def _median_ms(fn: Callable[[int, int], T], queries: list[tuple[int, int]]) -> tuple[float, list[T]]:
    times, results = [], []
    for s, t in queries:
        t0 = time.perf_counter()
        results.append(fn(s, t))
        times.append((time.perf_counter() - t0) * 1e3)
    return statistics.median(times), results


def _size_rows(nodes: int) -> list[Row]:
    graph = synthetic_map(nodes, seed=nodes)
    rng = np.random.default_rng(1)
    queries = [(int(s), int(t)) for s, t in rng.integers(0, nodes, (QUERIES, 2))]
    size = f"{nodes // 1000}k nodes"
    t0 = time.perf_counter()
    planner = Planner(graph, "s08")
    build_ms = (time.perf_counter() - t0) * 1e3
    query_ms, routes = _median_ms(lambda s, t: planner.route(s, [t]), queries)
    if nodes > NETWORKX_MAX_NODES:
        return [
            ("plan build ms", f"Planner, {size} (no baseline)", build_ms, math.nan),
            ("plan query ms", f"50 ms budget, {size} (baseline)", BUDGET_MS, 1.0),
            ("plan query ms", f"Planner.route, {size}", query_ms, query_ms / BUDGET_MS),
        ]
    t0 = time.perf_counter()
    nxg = nx.Graph()
    nxg.add_weighted_edges_from((e.a, e.b, e.weight_s08) for e in graph.edges.values())
    nx_build_ms = (time.perf_counter() - t0) * 1e3
    nx_ms, paths = _median_ms(lambda s, t: nx.dijkstra_path(nxg, s, t), queries)
    nx_costs = [nx.path_weight(nxg, p, "weight") for p in paths]
    assert np.allclose([r.cost for r in routes], nx_costs), "Planner and networkx disagree on a route cost"
    return [
        ("plan build ms", f"nx.Graph, {size} (baseline)", nx_build_ms, 1.0),
        ("plan build ms", f"Planner, {size}", build_ms, build_ms / nx_build_ms),
        ("plan query ms", f"networkx, {size} (baseline)", nx_ms, 1.0),
        ("plan query ms", f"Planner.route, {size}", query_ms, query_ms / nx_ms),
    ]


def chain_map(nodes: int) -> MapGraph:
    """One straight route of ``nodes`` stops: the longest route a map of that size can ask for."""
    graph = MapGraph(sources=["synthetic"])
    for k in range(nodes):
        graph.add_node(Node(k, (), Pose2D(k * SPACING_M, 0.0, 0.0), k))
    g = GraphParams()
    step = RelativePose(0.0, 0.0, SPACING_M)
    for k in range(nodes - 1):
        graph.edges[(k, k + 1)] = Edge(k, k + 1, step, PoseSource.ODOMETRY, 0, -1, -1, EdgeKind.ROUTE, 0,
                                       g.drive_s_per_m * SPACING_M, g.weight_initial)  # fmt: skip
    return graph


def _chain_row(nodes: int) -> Row:
    planner = Planner(chain_map(nodes), "s08")
    query_ms, routes = _median_ms(lambda s, t: planner.route(s, [t]), [(0, nodes - 1)] * 5)
    assert len(routes[0].nodes) == nodes
    return ("plan query ms", f"Planner.route, {nodes // 1000}k chain end-end", query_ms, query_ms / BUDGET_MS)


def rows() -> list[Row]:
    out: list[Row] = []
    for nodes in SIZES:
        out += _size_rows(nodes)
    return [*out, _chain_row(SIZES[-1])]


if __name__ == "__main__":
    for row in rows():
        print(row)
