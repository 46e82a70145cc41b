"""Path planning over the topological map: Dijkstra's algorithm ([S08] II-D, [M07] III-C).

[S08] II-D: "To find the shortest path ... Dijkstra's algorithm is used", with the edge weight
``w_AB = alpha |theta_AB| + beta ||T_AB||`` (:attr:`Edge.weight_s08`, seconds of travel), so the
planner returns the fastest path. [M07] III-C: the robot goes to the charging station by the
shortest path over its learned edge weights (:attr:`Edge.weight_m07`) to any of the views from
which the station is seen (:data:`NodeFlag.STATION`), so a query names several targets and the
cheapest is taken.

A :class:`Planner` is a snapshot: it copies the weights into a CSR adjacency once (both
directions) and answers many queries from it; build a new one after the map or its weights change
(e.g. after :func:`imgnav.graph.weights.update_weights`).
"""

from __future__ import annotations

import operator
from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix  # type: ignore[import-untyped]
from scipy.sparse.csgraph import connected_components, dijkstra  # type: ignore[import-untyped]

from imgnav.errors import ConfigError, MappingError, NoRouteError
from imgnav.graph.model import MapGraph, NodeFlag


class RouteWeights(StrEnum):
    """Which edge weight a route minimises."""

    S08 = "s08"  # [S08] II-D: seconds of travel, alpha |theta| + beta ||T||
    M07 = "m07"  # [M07] III-C: learned weight, 100 at first, lower when used


@dataclass(frozen=True, slots=True)
class Route:
    """A planned path through the map.

    Attributes:
        nodes: node ids from the source to the target (one id when the source is a target).
        cost: sum of the chosen edge weights along it (seconds for ``s08``, weight units for ``m07``).
        length_m: sum of the edges' ``||T_ab||`` (odometry-scaled distances), metres.
        weights: ``"s08"`` or ``"m07"``.
    """

    nodes: tuple[int, ...]
    cost: float
    length_m: float
    weights: str

    @property
    def source(self) -> int:
        return self.nodes[0]

    @property
    def target(self) -> int:
        return self.nodes[-1]


def station_nodes(graph: MapGraph) -> list[int]:
    """The ids of the nodes from which the charging station is seen ([M07] III-C), ascending."""
    return [n.node_id for n in graph.nodes if NodeFlag.STATION in n.flags]


class Planner:
    """Shortest routes over one map and one weight choice ([S08] II-D, [M07] III-C).

    Construction is O(N + E); each :meth:`route` is one single-source Dijkstra,
    O((N + E) log N), on ``scipy.sparse.csgraph``.
    """

    def __init__(self, graph: MapGraph, weights: str = RouteWeights.S08) -> None:
        """Copy the map's edges and chosen weights into a CSR adjacency.

        Args:
            graph: the map; read once, not kept.
            weights: ``"s08"`` ([S08] II-D travel time) or ``"m07"`` ([M07] III-C learned weight).

        Raises:
            ConfigError: ``weights`` is neither ``s08`` nor ``m07``.
            MappingError: an edge weight is negative or not finite (Dijkstra needs w >= 0).
        """
        try:
            self.weights = RouteWeights(weights)
        except ValueError as err:
            msg = f"unknown route weights {weights!r}; choose one of {', '.join(RouteWeights)}"
            raise ConfigError(msg) from err
        self.node_count = len(graph.nodes)
        self._stations = station_nodes(graph)
        self._adjacency, self._distance_m = _adjacency_from_graph(graph, self.weights)
        # CSR entries are sorted by (row, column), so row * N + column is sorted too: a path's edges
        # are found with one searchsorted, not a Python loop per edge (routes can be long)
        rows = np.repeat(np.arange(self.node_count, dtype=np.int64), np.diff(self._adjacency.indptr))
        self._entry_keys = rows * self.node_count + self._adjacency.indices
        self.component_count, self._component = connected_components(self._adjacency, directed=False)

    @property
    def stations(self) -> list[int]:
        """Station-flagged node ids of the map this planner was built from."""
        return list(self._stations)

    def route(self, source: int, targets: Sequence[int]) -> Route:
        """The cheapest route from ``source`` to whichever of ``targets`` is cheapest to reach.

        Args:
            source: the node the robot is at.
            targets: candidate destinations (e.g. :meth:`stations`); ties go to the first listed.

        Returns:
            The route; a zero-cost one-node route when ``source`` is among ``targets``.

        Raises:
            MappingError: ``source`` or a target is not a node of the map.
            NoRouteError: ``targets`` is empty, or none of them is connected to ``source``.
        """
        src = self._check_node(source)
        goals = np.array([self._check_node(t) for t in targets], dtype=np.int64)
        if goals.size == 0:
            msg = f"no target node to plan a route to from node {src}; give at least one node id"
            raise NoRouteError(msg)
        if np.any(goals == src):
            return Route((src,), 0.0, 0.0, str(self.weights))
        reachable = goals[self._component[goals] == self._component[src]]
        if reachable.size == 0:
            raise NoRouteError(self._unreachable_message(src, goals))
        dist, pred = dijkstra(self._adjacency, directed=True, indices=src, return_predecessors=True)
        best = int(reachable[int(np.argmin(dist[reachable]))])
        nodes = _path_from_predecessors(pred, src, best)
        return Route(tuple(nodes), float(dist[best]), self._length_m(nodes), str(self.weights))

    def route_to_station(self, source: int) -> Route:
        """The cheapest route from ``source`` to any station node ([M07] III-C).

        Raises:
            MappingError: ``source`` is not a node of the map.
            NoRouteError: the map has no station node, or none is connected to ``source``.
        """
        self._check_node(source)
        if not self._stations:
            msg = ("the map has no station node; build it from a session in which the station's marker is seen, "
                   "or plan to a node id instead")  # fmt: skip
            raise NoRouteError(msg)
        return self.route(source, self._stations)

    def _check_node(self, node: int) -> int:
        index = operator.index(node)
        if not 0 <= index < self.node_count:
            have = f"nodes 0..{self.node_count - 1}" if self.node_count else "no nodes"
            msg = f"the map has {have}; there is no node {index}"
            raise MappingError(msg)
        return index

    def _unreachable_message(self, src: int, goals: NDArray[np.int64]) -> str:
        where = f"node {int(goals[0])}" if goals.size == 1 else f"any of nodes {', '.join(map(str, goals[:5]))}"
        if goals.size > 5:
            where += f" (and {goals.size - 5} more)"
        return (f"no route from node {src} to {where}: they are in different components of the map "
                f"({self.component_count} components); add a session that links them")  # fmt: skip

    def _length_m(self, nodes: list[int]) -> float:
        path = np.array(nodes, dtype=np.int64)
        keys = path[:-1] * self.node_count + path[1:]
        return float(self._distance_m[np.searchsorted(self._entry_keys, keys)].sum())


def _adjacency_from_graph(graph: MapGraph, weights: RouteWeights) -> tuple[csr_matrix, NDArray[np.float64]]:
    """(N, N) CSR of edge weights, both directions, and its per-entry distances (metres).

    Built straight from the edge dict (``MapGraph.neighbours`` is O(E) per node). Explicit zero
    weights stay stored, so ``csgraph`` treats them as zero-cost edges, not missing ones.
    """
    n = len(graph.nodes)
    edges = list(graph.edges.values())
    a = np.fromiter((e.a for e in edges), dtype=np.int32, count=len(edges))
    b = np.fromiter((e.b for e in edges), dtype=np.int32, count=len(edges))
    s08 = weights is RouteWeights.S08
    w = np.fromiter((e.weight_s08 if s08 else e.weight_m07 for e in edges), dtype=np.float64, count=len(edges))
    d = np.fromiter((e.pose.distance_m for e in edges), dtype=np.float64, count=len(edges))
    bad = np.flatnonzero(~np.isfinite(w) | (w < 0.0))
    if bad.size:
        e = edges[int(bad[0])]
        msg = (f"edge {e.a}-{e.b} has {weights} weight {w[bad[0]]}; Dijkstra needs finite weights >= 0 "
               f"({bad.size} such edges); rebuild the map")  # fmt: skip
        raise MappingError(msg)
    rows, cols = np.concatenate([a, b]), np.concatenate([b, a])
    order = np.lexsort((cols, rows))
    rows, cols = rows[order], cols[order]
    indptr = np.zeros(n + 1, dtype=np.int32)
    np.cumsum(np.bincount(rows, minlength=n), out=indptr[1:])
    data = np.concatenate([w, w])[order]
    adjacency = csr_matrix((data, cols, indptr), shape=(n, n))
    return adjacency, np.concatenate([d, d])[order]


def _path_from_predecessors(pred: NDArray[np.int32], source: int, target: int) -> list[int]:
    """Walk csgraph's predecessor array back from ``target`` to ``source``; source first.

    ``source`` must reach ``target`` (same component). The walk is a Python loop over a list,
    about 60 ns a hop: 6 ms for a 100k-node chain end to end, where numpy scalar indexing took 19 ms.
    """
    back = pred.tolist()
    node = target
    path = [node]
    append = path.append
    while node != source:
        node = back[node]
        if node < 0:  # csgraph's "no predecessor" (-9999) would wrap around a list silently
            msg = f"planner: no predecessor chain from node {target} back to node {source}"
            raise NoRouteError(msg)
        append(node)
    path.reverse()
    return path


__all__ = ["Planner", "Route", "RouteWeights", "station_nodes"]
