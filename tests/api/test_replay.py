"""A recorded exploration replays to the live run: ``horizons``, ``graph build`` and ``eval explore`` on the
recording give the stops, frontiers, nodes and edges the robot made (issue: one stop pipeline)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

import numpy as np
import pytest

from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import RecordingRobot, read_journal
from imgnav.adapters.world_files import load_world
from imgnav.api.explore import eval_explore_files
from imgnav.api.graph import build_graph, params_json
from imgnav.api.perception import horizons_inputs
from imgnav.api.replay import run_metadata
from imgnav.control.explore import ExplorePolicy, ExploreResult, explore
from imgnav.control.explore_replay import replay_stops
from imgnav.errors import InputError
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.sim.sim_robot import SimRobot

STOPS = 20


@pytest.fixture(scope="module")
def live(tmp_path_factory: pytest.TempPathFactory) -> tuple[ExploreResult, Path]:
    """A 20-stop frontier exploration of the lab, recorded as ``explore --sim lab --record`` records it."""
    path = tmp_path_factory.mktemp("replay") / "run.mcap"
    params, body = Params(), RobotModel()
    params = dataclasses.replace(params, explore=dataclasses.replace(params.explore, max_stops=STOPS))
    sim = SimRobot(load_world("lab"), seed=0, model=body)
    meta = {"world": "lab", "policy": "frontier", "seed": "0"} | run_metadata(params_json(params), body)
    with RecordingRobot(sim, path, meta) as recorder:
        result = explore(recorder, params, ExplorePolicy.FRONTIER, body=body, rng=np.random.default_rng(0),
                         journal=recorder)  # fmt: skip
    assert len(result.stops) == STOPS
    return result, path


def test_the_stop_log_names_every_stop_and_the_re_anchorings(live: tuple[ExploreResult, Path]) -> None:
    result, path = live
    stops, anchors = read_journal(path)
    assert [s.node for s in stops] == [s.node for s in result.stops]
    assert anchors  # the run re-anchored (visual heading after drives, route arrivals) and said so
    for record, stop in zip(stops, result.stops, strict=True):
        assert record.floor_views == tuple(f.frame_id for f in stop.observation.floor_views)
        assert record.panorama == tuple(f.frame_id for f in stop.observation.panorama)
        assert record.checks == tuple(f.frame_id for f in stop.looks) or record.same_place


def test_horizons_on_the_recording_gives_the_live_stops_and_frontiers(live: tuple[ExploreResult, Path],
                                                                      tmp_path: Path) -> None:  # fmt: skip
    result, path = live
    report = horizons_inputs([path], tmp_path)
    assert not report.failures
    assert len(report.stops) == len(result.stops)
    for replayed, stop in zip(report.stops, result.stops, strict=True):
        obs = stop.observation
        assert replayed.frame_ids == tuple(f.frame_id for f in obs.floor_views)
        assert replayed.frontiers == obs.frontiers
        assert np.array_equal(replayed.polar.ranges_m, obs.polar.ranges_m, equal_nan=True)


def test_graph_build_on_the_recording_gives_the_live_map(live: tuple[ExploreResult, Path]) -> None:
    result, path = live
    graph, report = build_graph([path])
    assert report.replayed
    assert len(graph.nodes) == len(result.graph.nodes)
    assert sorted(graph.edges) == sorted(result.graph.edges)
    for key, edge in result.graph.edges.items():
        again = graph.edges[key]
        assert (again.kind, again.source, again.inliers) == (edge.kind, edge.source, edge.inliers)
        assert again.pose == edge.pose
    for again, node in zip(graph.nodes, result.graph.nodes, strict=True):  # (to the reader's float rounding)
        assert again.odom is not None and node.odom is not None
        assert (again.odom.x_m, again.odom.y_m, again.odom.yaw_rad) == pytest.approx(
            (node.odom.x_m, node.odom.y_m, node.odom.yaw_rad), abs=1e-9)


def test_eval_explore_on_the_recording_counts_the_live_stops_nodes_and_edges(live: tuple[ExploreResult, Path]
                                                                             ) -> None:  # fmt: skip
    result, path = live
    run = eval_explore_files([path], "lab").runs[0]
    assert (run.stops, run.nodes, run.edges) == (len(result.stops), len(result.graph.nodes), len(result.graph.edges))


def test_a_stop_log_that_does_not_replay_is_one_clear_error(live: tuple[ExploreResult, Path]) -> None:
    """A record naming a frame the recording lacks (cut short), or replayed with another robot model, says so."""
    _result, path = live
    frames = list(open_session(path).frames())
    stops, anchors = read_journal(path)
    cut = [dataclasses.replace(stops[0], floor_views=("999999", *stops[0].floor_views[1:]))]
    with pytest.raises(InputError, match=r"stop 0 names frame '999999', which the recording lacks"):
        list(replay_stops(frames, cut, anchors, Params(), RobotModel()))
    other = RobotModel(floor_tilt_rad=RobotModel().floor_tilt_rad + 0.1)
    with pytest.raises(InputError, match=r"stop 0 does not replay: .* robot profile and params it was recorded with"):
        list(replay_stops(frames, stops[:1], anchors, Params(), other))
