"""[S08] II-D look-and-move servoing on nodes built from real simulator captures."""

from __future__ import annotations

import math

import pytest

from imgnav.adapters.world_files import load_world
from imgnav.control.servo import Servo, ServoStatus, median_pose
from imgnav.control.servo_geometry import compose, wrap
from imgnav.graph.features import SiftExtractor
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, RelativePose, View
from imgnav.graph.relpose import node_pose
from imgnav.params import Params
from imgnav.robot import Motion, RobotModel
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot

PARAMS = Params()


def _lab_graph(poses: list[Pose2D]) -> MapGraph:
    world = load_world("lab")
    extract = SiftExtractor(PARAMS.features)
    graph = MapGraph()
    for i, pose in enumerate(poses):
        robot = SimRobot(world, start=pose, seed=i)
        views = tuple(View(f"n{i}v{k}", pan, 0, b"", extract(robot.capture(pan, 0.0).image))
                      for k, pan in enumerate(RobotModel(panorama_pans=8).panorama_pans_rad))  # fmt: skip
        graph.add_node(Node(i, views, pose, 0))
    calib = SimRobot(world).calibration
    for i in range(len(poses) - 1):
        a, b = graph.nodes[i], graph.nodes[i + 1]
        prior = RelativePose.between(poses[i], poses[i + 1])
        np_ = node_pose(a, b, calib, PARAMS.features, PARAMS.relpose, prior)
        graph.add_edge(Edge(i, i + 1, np_.pose, np_.source, np_.inliers, np_.view_a, np_.view_b, EdgeKind.ROUTE, 0,
                            1.0, 100.0))  # fmt: skip
    return graph


@pytest.fixture(scope="module")
def lab() -> tuple[MapGraph, list[Pose2D]]:
    x, y, yaw = load_world("lab").start
    poses = [compose(Pose2D(x, y, yaw), Pose2D(0.5 * k, 0.0, 0.0)) for k in range(3)]
    return _lab_graph(poses), poses


def test_servo_reaches_a_node_from_0_4_m_and_15_deg_off(lab: tuple[MapGraph, list[Pose2D]]) -> None:
    graph, poses = lab
    off = Pose2D(-0.3, 0.26, math.radians(15.0))  # 0.40 m and 15 deg off node 1
    robot = SimRobot(load_world("lab"), start=compose(poses[1], off), seed=3)
    result = Servo(graph, SiftExtractor(PARAMS.features), PARAMS).to_node(robot, 1, Pose2D(0.0, 0.0, off.yaw_rad),
                                                                         0.15, align=True)  # fmt: skip
    final = RelativePose.between(poses[1], robot.true_pose)
    assert result.status is ServoStatus.REACHED, result.reason
    assert result.pnp_looks >= 1
    assert final.distance_m < 0.2
    assert abs(math.degrees(wrap(final.yaw_rad))) < 8.0


def test_servo_fails_with_a_reason_when_the_node_is_not_in_view(lab: tuple[MapGraph, list[Pose2D]]) -> None:
    graph, _poses = lab
    world = load_world("corridor-t")  # another world: nothing matches the lab's node
    robot = SimRobot(world, seed=1)
    result = Servo(graph, SiftExtractor(PARAMS.features), PARAMS).to_node(robot, 1, Pose2D(0.0, 0.0, 0.0), 0.15)
    assert result.status is ServoStatus.FAILED
    assert result.reason
    assert not result.reached


class _Walled(SimRobot):
    """A simulated robot whose forward drives stop at once against an (invisible) wall; reversing works."""

    def __init__(self, *args: object, **kwargs: object) -> None:
        super().__init__(*args, **kwargs)  # type: ignore[arg-type]
        self.drives: list[float] = []

    def move(self, distance_m: float) -> Motion:
        self.drives.append(distance_m)
        if distance_m > 0.0:
            self.collisions += 1
            return Motion(self.state.odom, True)
        return super().move(distance_m)


def test_servo_ends_blocked_after_a_bump_and_backs_off(lab: tuple[MapGraph, list[Pose2D]]) -> None:
    graph, poses = lab
    off = Pose2D(-0.3, 0.26, math.radians(15.0))
    robot = _Walled(load_world("lab"), start=compose(poses[1], off), seed=3)
    result = Servo(graph, SiftExtractor(PARAMS.features), PARAMS).to_node(robot, 1, Pose2D(0.0, 0.0, off.yaw_rad),
                                                                         0.15)  # fmt: skip
    assert result.status is ServoStatus.BLOCKED
    assert not result.reached
    assert result.bumps == PARAMS.servo.max_bumps
    assert "blocked" in result.reason
    assert robot.drives[-1] == pytest.approx(-PARAMS.servo.back_off_m)  # it reversed off the obstacle
    assert sum(d > 0 for d in robot.drives) == PARAMS.servo.max_bumps  # and did not push on


def test_median_pose_does_not_wrap() -> None:
    got = median_pose([Pose2D(0.0, 0.0, math.pi - 0.1), Pose2D(1.0, 1.0, -math.pi + 0.1), Pose2D(2.0, 2.0, math.pi)])
    assert (got.x_m, got.y_m) == (1.0, 1.0)
    assert abs(wrap(got.yaw_rad - math.pi)) < 1e-9
