"""[M07] III-C homing: the marker's geometry, the success metric, and bounded homing runs in aibo-arena."""

from __future__ import annotations

import itertools
import math

import numpy as np
import pytest

from imgnav.adapters.world_files import load_world
from imgnav.api.home import HomeRequest, eval_home
from imgnav.control.home import drivable, pose_in, rejoin
from imgnav.control.home_dock import goal_from_sighting, scan_pans_rad, sighting_in_robot
from imgnav.control.home_marker import MarkerSighting, sight_marker
from imgnav.control.servo import ServoResult, ServoStatus
from imgnav.evaluation.home import front_face_centre, sample_starts, station_gap_m
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.session import Pose2D
from imgnav.sim.geometry import distance_to_faces
from imgnav.sim.scene import Scene
from imgnav.sim.sim_robot import SimRobot
from imgnav.sim.station_marker import marker_from_station

WORLD = load_world("aibo-arena")


def test_marker_geometry_follows_the_station_drawing() -> None:
    assert WORLD.station is not None
    g = marker_from_station(WORLD.station)
    # face 0.4 x 0.27 m, texture 320 x 213 px, marker int(0.75 * int(0.8 * 213)) = 127 px
    assert g.width_m == pytest.approx(127 / 320 * 0.4)
    assert g.height_m == pytest.approx(127 / 213 * 0.27)
    assert g.centre_height_m == pytest.approx(0.15, abs=1e-3)


def test_marker_sighting_matches_the_truth() -> None:
    st = WORLD.station
    assert st is not None
    pose = Pose2D(3.5, 2.8, math.radians(30.0))
    robot = SimRobot(WORLD, start=pose)
    seen = sight_marker(robot.capture(0.2, math.radians(5.0)).image, robot.calibration, 0.2, math.radians(5.0),
                        marker_from_station(st), st.marker_id)  # fmt: skip
    assert seen is not None
    fx, fy = front_face_centre(st)
    c, s = math.cos(pose.yaw_rad), math.sin(pose.yaw_rad)
    assert seen.x_m == pytest.approx(c * (fx - pose.x_m) + s * (fy - pose.y_m), abs=0.05)
    assert seen.y_m == pytest.approx(-s * (fx - pose.x_m) + c * (fy - pose.y_m), abs=0.05)


def test_station_gap_hand_computed() -> None:
    st = WORLD.station
    assert st is not None
    fx, fy = front_face_centre(st)
    assert (fx, fy) == pytest.approx((4.45 - 0.2 / math.sqrt(2.0), 3.55 - 0.2 / math.sqrt(2.0)))
    assert station_gap_m(Pose2D(fx - 0.5, fy, 0.0), st, 0.2) == pytest.approx(0.3)


def test_goal_lies_on_the_face_normal() -> None:
    gx, gy = goal_from_sighting(MarkerSighting(1.0, 0.0, math.pi), 0.3)
    assert (gx, gy) == pytest.approx((0.7, 0.0))


def test_sighting_in_robot_hand_computed() -> None:
    # marker 1 m ahead of a frame, facing back along -x; a robot at (0, 1) heading -y (yaw -90 deg)
    # has it 1 m ahead and 1 m to the left, its face turned to the robot's right (-90 deg)
    got = sighting_in_robot(MarkerSighting(1.0, 0.0, math.pi), Pose2D(0.0, 1.0, -math.pi / 2.0))
    assert (got.x_m, got.y_m) == pytest.approx((1.0, 1.0))
    assert got.normal_rad == pytest.approx(-math.pi / 2.0)


def test_scan_pans_leave_no_gap_wider_than_half_the_field_of_view() -> None:
    calib = SimRobot(WORLD).calibration
    pans = scan_pans_rad(calib, Params().home, RobotModel())
    half_fov = math.atan(calib.width_px / 2.0 / calib.fx)
    assert len(pans) >= Params().home.search_pans
    assert max(b - a for a, b in itertools.pairwise(pans)) <= half_fov + 1e-9
    assert min(pans) == pytest.approx(-math.radians(170.0))
    assert max(pans) == pytest.approx(math.radians(170.0))


def _chain() -> MapGraph:
    """Nodes 0 - 1 - 2 along x, 0.5 m apart, all facing +x; and 1 - 3, 3 0.5 m left of 1."""
    graph = MapGraph()
    for i in range(4):
        graph.add_node(Node(i, (), None, 0))
    for a, b, pose in ((0, 1, RelativePose(0.0, 0.0, 0.5)), (1, 2, RelativePose(0.0, 0.0, 0.5)),
                       (1, 3, RelativePose(0.0, math.pi / 2.0, 0.5))):  # fmt: skip
        graph.add_edge(Edge(a, b, pose, PoseSource.ESSENTIAL, 50, 0, 0, EdgeKind.ROUTE, 0, 1.0, 100.0))
    return graph


class _FakeServo:
    """Servo stand-in: reaches the nodes in ``reachable``, blocked elsewhere; records what was asked."""

    def __init__(self, graph: MapGraph, reachable: set[int]) -> None:
        self.graph, self.params, self.reachable = graph, Params(), reachable
        self.asked: list[tuple[int, Pose2D]] = []

    def to_node(self, robot: object, node: int, guess: Pose2D, tolerance_m: float) -> ServoResult:
        self.asked.append((node, guess))
        status = ServoStatus.REACHED if node in self.reachable else ServoStatus.BLOCKED
        return ServoResult(node, status, 1, "" if node in self.reachable else "blocked", guess, 1, 0, 0)


def _xyyaw(p: Pose2D) -> tuple[float, float, float]:
    return p.x_m, p.y_m, p.yaw_rad


def test_pose_in_carries_a_pose_through_the_edge() -> None:
    graph = _chain()
    assert _xyyaw(pose_in(graph, 0, 1, Pose2D(0.1, 0.2, 0.3))) == pytest.approx((0.6, 0.2, 0.3))
    assert _xyyaw(pose_in(graph, 1, 0, Pose2D(0.0, 0.0, 0.0))) == pytest.approx((-0.5, 0.0, 0.0), abs=1e-12)


def test_drivable_leaves_blocked_edges_out() -> None:
    graph = _chain()
    assert set(drivable(graph, 0.6, {(1, 2)}).edges) == {(0, 1), (1, 3)}
    assert set(drivable(graph, 0.6).edges) == {(0, 1), (1, 2), (1, 3)}


def test_rejoin_after_leaving_the_entry_node_blocks_that_edge() -> None:
    graph = _chain()
    servo = _FakeServo(graph, set())
    results = [ServoResult(1, ServoStatus.BLOCKED, 1, "blocked", Pose2D(-0.3, 0.0, 0.0))]
    blocked: set[tuple[int, int]] = set()
    got = rejoin(SimRobot(WORLD), servo, graph, (0, 1, 2), 1, results, blocked)  # type: ignore[arg-type]
    assert blocked == {(0, 1)}
    assert got is not None
    assert got[0] == 0
    assert _xyyaw(got[1]) == pytest.approx((0.2, 0.0, 0.0), abs=1e-12)
    assert servo.asked == []  # it plans again from the entry node; no servo needed


def test_rejoin_off_the_map_tries_neighbours_nearest_first() -> None:
    graph = _chain()
    servo = _FakeServo(graph, {2})
    # blocked on the way to node 1 from an unmapped start 0.45 m ahead, 0.1 m left of it: node 2 is nearest
    results = [ServoResult(1, ServoStatus.BLOCKED, 1, "blocked", Pose2D(0.45, 0.1, 0.0))]
    blocked: set[tuple[int, int]] = set()
    got = rejoin(SimRobot(WORLD), servo, graph, (1, 2), 0, results, blocked)  # type: ignore[arg-type]
    assert [n for n, _ in servo.asked] == [2]
    assert _xyyaw(servo.asked[0][1]) == pytest.approx((-0.05, 0.1, 0.0), abs=1e-12)
    assert got == (2, servo.asked[0][1])
    assert not blocked
    servo = _FakeServo(graph, {0})  # 2 blocked too: then 3 (0.60 m), then 0 (0.96 m)
    got = rejoin(SimRobot(WORLD), servo, graph, (1, 2), 0, results[:1], blocked)  # type: ignore[arg-type]
    assert [n for n, _ in servo.asked] == [2, 3, 0]
    assert got is not None
    assert got[0] == 0


def test_starts_are_collision_free_and_seeded() -> None:
    a = sample_starts(WORLD, (1.2, 1.1, 4.8, 3.9), 10, np.random.default_rng(4))
    b = sample_starts(WORLD, (1.2, 1.1, 4.8, 3.9), 10, np.random.default_rng(4))
    assert a == b
    pts = np.array([[p.x_m, p.y_m] for p in a])
    assert (distance_to_faces(Scene.from_world(WORLD).faces, pts) > 0.25).all()


@pytest.mark.slow
def test_homing_two_starts_in_aibo_arena() -> None:
    report = eval_home(HomeRequest("aibo-arena", starts=2, seed=0))
    assert report.station_nodes > 0
    assert len(report.evaluation.trials) == 2
    for trial in report.evaluation.trials:
        assert math.isfinite(trial.gap_m)
        assert trial.success or trial.reason
