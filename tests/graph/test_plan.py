"""Route planning: Dijkstra over s08 / m07 weights ([S08] II-D, [M07] III-C)."""

from __future__ import annotations

import math
from pathlib import Path

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from imgnav.adapters.mcap import open_session
from imgnav.api.graph import build_graph
from imgnav.errors import ConfigError, MappingError, NoRouteError
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, NodeFlag, PoseSource, RelativePose
from imgnav.graph.plan import Planner, Route, RouteWeights, station_nodes
from imgnav.session.model import Pose2D

CORRIDOR_T = Path(__file__).resolve().parents[2] / "sample_runs" / "corridor-t.mcap"
# imgnav/sim/worlds/corridor-t.toml and sample_runs/routes/corridor-t.csv: the cross corridor runs
# along y = 10.5 m from x = 0 to 15; the route visits the junction, the west end, then the east end
WEST_END_XY = (1.5, 10.5)
EAST_END_XY = (13.5, 10.5)
JUNCTION_XY = (7.5, 10.5)


def _edge(a: int, b: int, s08: float, m07: float, distance_m: float = 1.0) -> Edge:
    pose = RelativePose(0.0, 0.0, distance_m)
    return Edge(a, b, pose, PoseSource.ODOMETRY, 0, -1, -1, EdgeKind.ROUTE, 0, s08, m07)


def _graph(nodes: int, edges: list[Edge], stations: tuple[int, ...] = ()) -> MapGraph:
    graph = MapGraph()
    for k in range(nodes):
        graph.add_node(Node(k, (), Pose2D(float(k), 0.0, 0.0), k, flags={NodeFlag.STATION} if k in stations else set()))
    for e in edges:
        graph.add_edge(e)
    return graph


def diamond() -> MapGraph:
    """0-1-3 is fastest (s08 2 + 2 s) but unreinforced (m07 100 + 100); 0-2-3 is slower (s08 3 + 3 s)
    but was followed before (m07 70 + 80). 3-4 hangs off the end; node 5 is isolated. Stations: 3, 4.
    """
    edges = [_edge(0, 1, 2.0, 100.0, 1.0), _edge(1, 3, 2.0, 100.0, 1.5), _edge(0, 2, 3.0, 70.0, 2.0),
             _edge(2, 3, 3.0, 80.0, 2.5), _edge(3, 4, 1.0, 100.0, 0.5)]  # fmt: skip
    return _graph(6, edges, stations=(3, 4))


def test_s08_takes_the_fastest_path() -> None:
    route = Planner(diamond(), "s08").route(0, [3])
    assert route == Route((0, 1, 3), 4.0, 2.5, "s08")
    assert (route.source, route.target) == (0, 3)


def test_m07_takes_the_reinforced_path() -> None:
    route = Planner(diamond(), RouteWeights.M07).route(3, [0])
    assert route == Route((3, 2, 0), 150.0, 4.5, "m07")


def test_source_among_targets_is_a_one_node_route() -> None:
    assert Planner(diamond()).route(2, [4, 2]) == Route((2,), 0.0, 0.0, "s08")


def test_nearest_of_several_targets() -> None:
    planner = Planner(diamond())
    assert planner.route(0, [4, 3]).nodes == (0, 1, 3)
    assert planner.route(1, [2, 4]).nodes == (1, 3, 4)  # 1-3-4 costs 3 s, 1-0-2 costs 5 s


def test_route_to_station_picks_the_nearest_station() -> None:
    planner = Planner(diamond())
    assert planner.stations == station_nodes(diamond()) == [3, 4]
    assert planner.route_to_station(0).nodes == (0, 1, 3)
    assert planner.route_to_station(4) == Route((4,), 0.0, 0.0, "s08")


def test_planner_is_a_snapshot_of_the_weights() -> None:
    graph = diamond()
    planner = Planner(graph, "m07")
    graph.edges[(0, 2)].weight_m07 = 140.0
    assert planner.route(0, [3]).nodes == (0, 2, 3)
    assert Planner(graph, "m07").route(0, [3]).nodes == (0, 1, 3)


def test_zero_weight_edges_are_edges() -> None:
    # [M07] weights fall by 10 each use: a much-used edge can reach 0, which csgraph must not drop
    graph = _graph(3, [_edge(0, 1, 1.0, 0.0), _edge(1, 2, 1.0, 0.0), _edge(0, 2, 1.0, 50.0)])
    assert Planner(graph, "m07").route(0, [2]) == Route((0, 1, 2), 0.0, 2.0, "m07")


def test_unreachable_target_says_why() -> None:
    with pytest.raises(NoRouteError, match=r"no route from node 0 to node 5: .*different components.*\(2 components\)"):
        Planner(diamond()).route(0, [5])
    with pytest.raises(NoRouteError, match=r"to any of nodes 1, 2: .*\(3 components\)"):
        Planner(_graph(3, [])).route(0, [1, 2])
    with pytest.raises(NoRouteError, match=r"to any of nodes 1, 2, 3, 4, 5 \(and 2 more\): "):
        Planner(_graph(8, [])).route(0, range(1, 8))


def test_unknown_nodes_are_mapping_errors() -> None:
    planner = Planner(diamond())
    with pytest.raises(MappingError, match=r"^the map has nodes 0\.\.5; there is no node 99$"):
        planner.route(99, [0])
    with pytest.raises(MappingError, match=r"there is no node -1$"):
        planner.route(0, [1, -1])
    with pytest.raises(MappingError, match=r"the map has no nodes; there is no node 0"):
        Planner(MapGraph()).route(0, [0])


def test_no_targets_is_no_route() -> None:
    with pytest.raises(NoRouteError, match="no target node"):
        Planner(diamond()).route(0, [])
    with pytest.raises(NoRouteError, match=r"^the map has no station node; "):
        Planner(_graph(2, [_edge(0, 1, 1.0, 100.0)])).route_to_station(0)


def test_bad_weights_are_refused() -> None:
    with pytest.raises(ConfigError, match="unknown route weights 'fast'; choose one of s08, m07"):
        Planner(diamond(), "fast")
    with pytest.raises(MappingError, match=r"edge 0-1 has m07 weight -10\.0; Dijkstra needs finite weights >= 0"):
        Planner(_graph(2, [_edge(0, 1, 1.0, -10.0)]), "m07")
    with pytest.raises(MappingError, match="s08 weight nan"):
        Planner(_graph(2, [_edge(0, 1, math.nan, 100.0)]), "s08")


@st.composite
def random_graphs(draw: st.DrawFn) -> tuple[MapGraph, str, int, int]:
    n = draw(st.integers(2, 9))
    pairs = [(a, b) for a in range(n) for b in range(a + 1, n)]
    chosen = draw(st.lists(st.sampled_from(pairs), unique=True, max_size=len(pairs)))
    weight = st.floats(0.01, 100.0, allow_nan=False)
    edges = [_edge(a, b, draw(weight), draw(weight), draw(weight)) for a, b in chosen]
    source, target = draw(st.integers(0, n - 1)), draw(st.integers(0, n - 1))
    return _graph(n, edges), draw(st.sampled_from(["s08", "m07"])), source, target


@settings(max_examples=150, deadline=None)
@given(random_graphs())
def test_dijkstra_cost_is_at_most_any_simple_path(case: tuple[MapGraph, str, int, int]) -> None:
    graph, weights, source, target = case
    nxg = nx.Graph()
    nxg.add_nodes_from(range(len(graph.nodes)))
    for e in graph.edges.values():
        nxg.add_edge(e.a, e.b, w=e.weight_s08 if weights == "s08" else e.weight_m07, d=e.pose.distance_m)
    paths = list(nx.all_simple_paths(nxg, source, target)) if source != target else [[source]]
    planner = Planner(graph, weights)
    if not paths:
        with pytest.raises(NoRouteError, match=f"no route from node {source} to node {target}"):
            planner.route(source, [target])
        return
    route = planner.route(source, [target])
    costs = [nx.path_weight(nxg, p, "w") for p in paths]
    assert all(route.cost <= c + 1e-9 for c in costs)
    assert route.cost == pytest.approx(min(costs))
    assert (route.nodes[0], route.nodes[-1]) == (source, target)
    assert nx.is_simple_path(nxg, list(route.nodes))
    assert route.cost == pytest.approx(nx.path_weight(nxg, list(route.nodes), "w"))
    assert route.length_m == pytest.approx(nx.path_weight(nxg, list(route.nodes), "d"))


@pytest.fixture(scope="module")
def corridor_map() -> tuple[MapGraph, list[tuple[float, float]]]:
    """The corridor-t map and each node's true position (odometry drifts ~60 deg on this run)."""
    graph, _report = build_graph([CORRIDOR_T])
    truth = {f.frame_id: f.truth.pose for f in open_session(CORRIDOR_T).frames() if f.truth is not None}
    positions = []
    for node in graph.nodes:
        pose = truth[node.views[0].frame_id]
        assert pose is not None
        positions.append((pose.x_m, pose.y_m))
    return graph, positions


def _nearest(positions: list[tuple[float, float]], xy: tuple[float, float]) -> int:
    return min(range(len(positions)), key=lambda k: math.dist(positions[k], xy))


@pytest.mark.slow  # 20 s (the corridor-t map); the planner's property test on random graphs covers Dijkstra itself
@pytest.mark.parametrize("weights", ["s08", "m07"])
def test_corridor_route_from_end_to_end_passes_the_junction(
    corridor_map: tuple[MapGraph, list[tuple[float, float]]], weights: str
) -> None:
    graph, positions = corridor_map
    west, east = _nearest(positions, WEST_END_XY), _nearest(positions, EAST_END_XY)
    assert math.dist(positions[west], WEST_END_XY) < 0.5 and math.dist(positions[east], EAST_END_XY) < 0.5
    route = Planner(graph, weights).route(west, [east])
    assert (route.source, route.target) == (west, east)
    assert min(math.dist(positions[k], JUNCTION_XY) for k in route.nodes) < 1.0
    assert 11.0 < route.length_m < 14.0  # 12 m apart along the corridor, odometry-scaled edges
    edges = [graph.edges[(min(a, b), max(a, b))] for a, b in zip(route.nodes[:-1], route.nodes[1:], strict=True)]
    assert route.cost == pytest.approx(sum(e.weight_s08 if weights == "s08" else e.weight_m07 for e in edges))


def test_corridor_route_to_station(corridor_map: tuple[MapGraph, list[tuple[float, float]]]) -> None:
    graph, _positions = corridor_map
    start = 0  # the foot of the T's stem
    route = Planner(graph).route_to_station(start)
    assert NodeFlag.STATION in graph.nodes[route.target].flags
    assert all(NodeFlag.STATION not in graph.nodes[k].flags for k in route.nodes[:-1])
