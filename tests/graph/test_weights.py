"""[M07] weight learning: -10 on use, +10 on disuse, removed above 150 (hand-computed)."""

from __future__ import annotations

import pytest

from imgnav.errors import MappingError
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.graph.weights import update_weights
from imgnav.params import GraphParams


def _graph() -> MapGraph:
    g = MapGraph()
    for i in range(4):
        g.add_node(Node(i, (), None, i))
    for a, b in ((0, 1), (0, 2), (0, 3)):
        g.add_edge(Edge(a, b, RelativePose(0.0, 0.0, 0.5), PoseSource.ODOMETRY, 0, -1, -1, EdgeKind.ROUTE, 0, 1.0,
                        100.0))  # fmt: skip
    return g


def test_followed_edge_is_reinforced_and_the_others_decay() -> None:
    g = _graph()
    assert update_weights(g, (1, 0), [(0, 1), (0, 2), (3, 0)], GraphParams()) == []
    assert [g.edges[k].weight_m07 for k in ((0, 1), (0, 2), (0, 3))] == [90.0, 110.0, 110.0]


def test_an_edge_passed_over_six_times_is_removed() -> None:
    g = _graph()
    removed = []
    for _ in range(6):  # 100 -> 160: above 150 on the sixth decay (110, 120, ..., 150 stays, 160 goes)
        removed += update_weights(g, (0, 1), [(0, 2)], GraphParams())
    assert removed == [(0, 2)]
    assert (0, 2) not in g.edges and g.edges[(0, 1)].weight_m07 == 40.0


def test_unknown_edge_is_an_error() -> None:
    with pytest.raises(MappingError, match="not in the map"):
        update_weights(_graph(), (1, 2), [], GraphParams())
