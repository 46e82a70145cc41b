"""The HMM over the graph: a repeated-looking place is resolved by the order of the queries."""

from __future__ import annotations

import numpy as np
import pytest

from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.localise.sequence import emissions, hmm_nodes, transition_matrix
from imgnav.params import LocaliseParams


def _chain(n: int) -> MapGraph:
    g = MapGraph()
    for i in range(n):
        g.add_node(Node(i, (), None, i))
    for i in range(n - 1):
        g.add_edge(Edge(i, i + 1, RelativePose(0.0, 0.0, 0.5), PoseSource.ODOMETRY, 0, -1, -1, EdgeKind.ROUTE, 0,
                        1.0, 100.0))  # fmt: skip
    return g


def test_transitions_are_row_stochastic_and_fall_off_with_hops() -> None:
    t = transition_matrix(_chain(6), LocaliseParams()).toarray()
    assert np.allclose(t.sum(axis=1), 1.0)
    row = t[2]
    assert row[2] > row[3] > row[4] > 0.0 and row[5] == 0.0  # 0, 1, 2 hops; 3 hops only by the jump


def test_a_map_without_edges_moves_along_its_node_order() -> None:
    """A retrieval-only map (images with no poses: no edges) is taken as a chain in the order it was built."""
    bare = MapGraph()
    for i in range(6):
        bare.add_node(Node(i, (), None, i))
    assert np.allclose(transition_matrix(bare, LocaliseParams()).toarray(),
                       transition_matrix(_chain(6), LocaliseParams()).toarray())  # fmt: skip


def test_emissions_normalise_over_the_candidates() -> None:
    e = emissions({1: 30.0, 3: 10.0}, 5, 0.01)
    assert e[1] == pytest.approx(0.76) and e[3] == pytest.approx(0.26) and e[0] == pytest.approx(0.01)


def test_an_aliased_query_follows_its_neighbours() -> None:
    """Queries walk 0 -> 9; at the fifth the single-image best is node 9 (a look-alike), truly 4."""
    g = _chain(10)
    scores = [{i: 50.0, 9 - i: 10.0} for i in range(10)]
    scores[4] = {9: 60.0, 4: 40.0}
    assert max(scores[4], key=scores[4].__getitem__) == 9  # alone, the query is wrong
    for causal in (False, True):
        nodes = hmm_nodes(scores, g, LocaliseParams(), causal)
        assert nodes == list(range(10))


def test_a_real_jump_is_followed() -> None:
    """The robot is carried from node 1 to node 8: a few strong queries there win over the motion model."""
    g = _chain(10)
    scores = [{0: 50.0}, {1: 50.0}, {8: 50.0}, {8: 50.0}, {9: 50.0}]
    assert hmm_nodes(scores, g, LocaliseParams(), causal=False) == [0, 1, 8, 8, 9]
