"""Map pictures ([S08] Fig. 4), node pictures, growth curves ([M07] Fig. 7), stats and networkx."""

from __future__ import annotations

import math

import numpy as np
import pytest
from graph.graph_builders import SECOND_NS, T0_NS, make_node, square_graph

from imgnav.errors import MappingError, ShapeError
from imgnav.graph.chart import draw_growth
from imgnav.graph.draw import STATION, draw_map
from imgnav.graph.layout import layout_nodes
from imgnav.graph.model import Edge, EdgeKind, MapGraph, NodeFlag, PoseSource, RelativePose
from imgnav.graph.panorama import draw_node
from imgnav.graph.summary import graph_stats, growth_curve, to_networkx
from imgnav.session.model import Pose2D


def _has_colour(image: np.ndarray, colour: tuple[int, int, int]) -> bool:
    return bool(np.any(np.all(image == np.array(colour, dtype=np.uint8), axis=2)))


def test_draw_map_shape_and_dtype() -> None:
    image = draw_map(square_graph(), size_px=400)
    assert image.shape == (400, 400, 3) and image.dtype == np.uint8


def test_draw_map_marks_the_station_in_its_colour() -> None:
    graph = square_graph()
    assert _has_colour(draw_map(graph, 300), STATION)
    graph.nodes[2].flags.discard(NodeFlag.STATION)
    assert not _has_colour(draw_map(graph, 300), STATION)


def test_draw_map_of_an_empty_graph() -> None:
    image = draw_map(MapGraph(), size_px=128)
    assert image.shape == (128, 128, 3) and image.dtype == np.uint8


def test_draw_map_with_route_and_trajectory() -> None:
    trajectory = [Pose2D(0.1 * k, 0.05 * k, 0.0) for k in range(20)]
    plain = draw_map(square_graph(), 300)
    image = draw_map(square_graph(), 300, route=[0, 1, 2], trajectory=trajectory)
    assert image.shape == (300, 300, 3) and not np.array_equal(image, plain)


def test_draw_map_rejects_bad_input() -> None:
    with pytest.raises(ShapeError, match="size_px"):
        draw_map(square_graph(), size_px=10)
    with pytest.raises(MappingError, match="route names node 9"):
        draw_map(square_graph(), route=[0, 9])


def test_layout_keeps_odometry_and_places_the_rest() -> None:
    graph = square_graph()
    rng = np.random.default_rng(1)
    graph.add_node(make_node(rng, 7, None, T0_NS + 7 * SECOND_NS))
    pos = layout_nodes(graph)
    assert pos.shape == (8, 2) and np.all(np.isfinite(pos))
    assert pos[1] == pytest.approx([1.0, 0.0]) and pos[6] == pytest.approx([3.0, 2.0])
    assert pos[7][0] > 4.0  # an unconnected node without odometry goes right of the odometry nodes
    assert np.array_equal(pos, layout_nodes(graph))  # seeded: reproducible
    assert draw_map(graph, 200).shape == (200, 200, 3)


def test_layout_chains_edge_poses_from_odometry_nodes() -> None:
    graph = square_graph()
    rng = np.random.default_rng(1)
    graph.add_node(make_node(rng, 7, None, T0_NS + 7 * SECOND_NS))
    graph.add_node(make_node(rng, 8, None, T0_NS + 8 * SECOND_NS))
    # from node 2 at (1, 1) heading -x: 1 m ahead and a +90 deg turn (node 7 heads -y), then 1 m to the right
    graph.add_edge(Edge(2, 7, RelativePose(math.pi / 2, 0.0, 1.0), PoseSource.ESSENTIAL, 30, 0, 0,
                        EdgeKind.ROUTE, T0_NS, 1.0, 100.0))  # fmt: skip
    graph.add_edge(Edge(8, 7, RelativePose(0.0, -math.pi / 2, 1.0).inverse(), PoseSource.ESSENTIAL, 30, 0, 0,
                        EdgeKind.ROUTE, T0_NS, 1.0, 100.0))  # fmt: skip
    pos = layout_nodes(graph)
    assert pos[7] == pytest.approx([0.0, 1.0], abs=1e-12) and pos[8] == pytest.approx([-1.0, 1.0])


def test_layout_without_any_odometry() -> None:
    rng = np.random.default_rng(2)
    graph = MapGraph()
    for k in range(4):
        graph.add_node(make_node(rng, k, None, T0_NS + k))
    pos = layout_nodes(graph)
    assert pos.shape == (4, 2) and np.all(np.isfinite(pos)) and len({tuple(p) for p in pos}) == 4


def test_layout_of_many_nodes_without_odometry() -> None:
    rng = np.random.default_rng(3)
    graph = MapGraph()
    for k in range(600):
        graph.add_node(make_node(rng, k, None, T0_NS + k, pans_rad=()))
    pos = layout_nodes(graph)
    assert pos.shape == (600, 2) and len({tuple(p) for p in pos}) == 600


def test_draw_node_shape() -> None:
    graph = square_graph()
    image = draw_node(graph, 0, thumb_px=64)
    # title 24 + strip 64, then per neighbour (1 and 3) a 24 px line and a 32 px strip
    assert image.dtype == np.uint8 and image.shape[0] == 24 + 64 + 2 * (24 + 32) and image.shape[2] == 3
    isolated = draw_node(graph, 6, thumb_px=64)
    assert isolated.shape[0] == 24 + 64


def test_draw_node_rejects_bad_input() -> None:
    with pytest.raises(MappingError, match="no node 7"):
        draw_node(square_graph(), 7)
    with pytest.raises(ShapeError, match="thumb_px"):
        draw_node(square_graph(), 0, thumb_px=8)


def test_growth_curve_of_the_square_graph() -> None:
    times_s, vertices, edges = growth_curve(square_graph())
    assert times_s.tolist() == pytest.approx([0, 1, 1.5, 2, 2.5, 3, 3.5, 3.5, 4, 5, 5.5, 6])
    assert vertices.tolist() == [1, 2, 2, 3, 3, 4, 4, 4, 5, 6, 6, 7]
    assert edges.tolist() == [0, 0, 1, 1, 2, 2, 3, 4, 4, 4, 5, 5]
    assert vertices.dtype == np.int64 and times_s.dtype == np.float64


def test_growth_curve_of_an_empty_graph() -> None:
    times_s, vertices, edges = growth_curve(MapGraph())
    assert times_s.shape == vertices.shape == edges.shape == (0,)


def test_draw_growth_shape_and_curves() -> None:
    image = draw_growth(*growth_curve(square_graph()), size=(640, 360))
    assert image.shape == (360, 640, 3) and image.dtype == np.uint8
    empty = draw_growth(*growth_curve(MapGraph()))
    assert empty.shape == (450, 800, 3)
    assert np.count_nonzero(image != empty[:360, :640]) > 0


def test_draw_growth_rejects_bad_input() -> None:
    with pytest.raises(ShapeError, match="one length"):
        draw_growth(np.zeros(3), np.zeros(2, np.int64), np.zeros(3, np.int64))
    with pytest.raises(ShapeError, match="size"):
        draw_growth(np.zeros(0), np.zeros(0, np.int64), np.zeros(0, np.int64), size=(100, 50))


def test_graph_stats_of_the_square_graph() -> None:
    stats = graph_stats(square_graph())
    assert (stats["nodes"], stats["views"], stats["edges"]) == (7, 21, 5)
    assert stats["edges_by_kind"] == {"route": 3, "loop": 1, "recognised": 1}
    assert stats["degree"] == {"min": 0, "mean": pytest.approx(10 / 7), "median": 2.0, "max": 2}
    assert stats["components"] == {"count": 3, "sizes": [4, 2, 1]}
    assert stats["isolated_nodes"] == [6] and stats["station_nodes"] == [2]
    pose = stats["edge_pose"]
    assert pose["median_abs_yaw_deg"] == pytest.approx(90.0) and pose["max_abs_yaw_deg"] == pytest.approx(90.0)
    assert pose["median_distance_m"] == pytest.approx(1.0)
    assert pose["median_inliers"] == 20.0 and pose["essential_share"] == pytest.approx(0.6)
    assert stats["keypoints_per_view_median"] == 50.0


def test_graph_stats_of_an_empty_graph() -> None:
    stats = graph_stats(MapGraph())
    assert stats["nodes"] == 0 and stats["degree"]["mean"] is None
    assert stats["components"] == {"count": 0, "sizes": []}
    assert stats["edge_pose"]["essential_share"] is None


def test_to_networkx_attributes() -> None:
    g = to_networkx(square_graph())
    assert sorted(g.nodes) == list(range(7)) and g.number_of_edges() == 5
    assert g.nodes[2]["flags"] == "station" and g.nodes[0]["views"] == 3
    assert g.nodes[1]["x_m"] == 1.0 and g.nodes[1]["frame_ids"] == "f001_0;f001_1;f001_2"
    edge = g.edges[0, 3]
    assert (edge["a"], edge["b"], edge["kind"], edge["source"]) == (0, 3, "loop", "odometry")
    assert edge["yaw_rad"] == pytest.approx(-math.pi / 2)
    allowed = (str, int, float, bool)
    assert all(isinstance(v, allowed) for _n, d in g.nodes(data=True) for v in d.values())
    assert all(isinstance(v, allowed) for _a, _b, d in g.edges(data=True) for v in d.values())
