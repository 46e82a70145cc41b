"""The map builders on real sessions: the issue's relative-pose targets and [M07]'s growth behaviour."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from imgnav.api.evaluate import eval_relpose
from imgnav.api.graph import BuildOptions, build_graph, build_map
from imgnav.graph.build import StopAssembler
from imgnav.graph.model import EdgeKind, NodeFlag
from imgnav.params import GraphParams
from imgnav.session import Frame, HeadAngles, Pose2D

RUNS = Path(__file__).resolve().parents[2] / "sample_runs"


def _frame(i: int, odom: Pose2D, tilt_deg: float, pan_deg: float) -> Frame:
    return Frame(f"{i:03d}", i, np.zeros((4, 4, 3), np.uint8), head=HeadAngles(math.radians(pan_deg),
                 math.radians(tilt_deg)), odom=odom)  # fmt: skip


def test_stop_assembler_groups_level_frames_by_pose_and_skips_floor_views() -> None:
    here, there = Pose2D(0.0, 0.0, 0.0), Pose2D(0.5, 0.0, 0.0)
    frames = [_frame(0, here, 30, 0), _frame(1, here, 0, -45), _frame(2, here, 0, 45), _frame(3, here, 0.5, 90),
              _frame(4, there, 30, 0), _frame(5, there, 0, -45), _frame(6, there, 0, -45)]  # fmt: skip
    assembler = StopAssembler(GraphParams())
    done = [s for s in (assembler.push(f) for f in frames) if s is not None]
    last = assembler.flush()
    assert last is not None
    stops = [[f.frame_id for f in s.frames] for s in [*done, last]]
    assert stops == [["001", "002", "003"], ["005"], ["006"]]  # a repeated pan starts a new stop


@pytest.fixture(scope="module")
def lab_map(tmp_path_factory: pytest.TempPathFactory) -> Path:
    out = tmp_path_factory.mktemp("map") / "lab.h5"
    report = build_map([RUNS / "lab-teach.mcap"], out)
    assert report.nodes == report.stops == 45 and report.frames == 495
    return report.output


def test_lab_teach_edges_meet_the_relative_pose_targets(lab_map: Path) -> None:
    result = eval_relpose(lab_map, RUNS / "lab-teach.mcap")
    s = result.summary
    assert result.unmatched_edges == 0 and s.edges >= 44
    assert s.median_rotation_deg <= 2.0  # the targets
    assert s.median_direction_deg <= 10.0
    assert s.essential_share >= 0.9  # the geometry, not odometry, gave the poses
    assert s.median_abs_scale_m < 0.05  # odometry scale over 0.5 m hops


def test_a_wrong_truth_run_scores_badly(lab_map: Path) -> None:
    """The evaluation can fail: against another route's truth the errors are large."""
    result = eval_relpose(lab_map, RUNS / "lab-query.mcap")
    assert result.summary.edges == 0 or result.summary.median_direction_deg > 10.0 or result.unmatched_edges > 0


@pytest.mark.slow  # 14 s: run `pytest -m slow` after changing loop closure (graph.loop_* params, SequenceBuilder)
def test_sequence_builder_closes_the_lab_loop() -> None:
    graph, _report = build_graph([RUNS / "lab-teach.mcap"])
    kinds = [e.kind for e in graph.edges.values()]
    assert kinds.count(EdgeKind.ROUTE) == len(graph.nodes) - 1
    assert kinds.count(EdgeKind.LOOP) >= 1  # the route ends where it began
    for edge in graph.edges.values():
        if edge.kind == EdgeKind.LOOP:
            a, b = graph.nodes[edge.a].odom, graph.nodes[edge.b].odom
            assert a is not None and b is not None and math.hypot(a.x_m - b.x_m, a.y_m - b.y_m) <= 1.0


@pytest.mark.slow  # 10 s: [M07] Fig. 7 on a 100-stop walk (make m07-fig7 draws it)
def test_incremental_builder_vertices_saturate_while_edges_grow() -> None:
    """[M07] Fig. 7 on the arena's random walk: after the first half, few new vertices but many new edges."""
    graph, report = build_graph([RUNS / "aibo-arena.mcap"], BuildOptions(builder="incremental"))
    views = report.stops * 8
    assert len(graph.nodes) < views / 5  # most views were recognised, not added
    half = len(report.events) // 2
    late = report.events[half:]
    late_vertices = sum(e.added for e in late)
    late_edges = sum(len(e.edges) for e in late)
    assert late_edges > 2 * max(late_vertices, 1)
    assert all(len(n.views) == 1 for n in graph.nodes)  # [M07]: a vertex is one view
    assert all(e.weight_m07 == 100.0 for e in graph.edges.values())  # [M07] IV: initial weight


@pytest.mark.slow  # 11 s: a map of the arena run; homing tests flag stations too
def test_station_flag_from_the_marker() -> None:
    graph, report = build_graph([RUNS / "corridor-t.mcap"])
    assert report.stations >= 1
    assert sum(NodeFlag.STATION in n.flags for n in graph.nodes) == report.stations < len(graph.nodes)
