"""The drive check on the simulator: creep, look again, and stop short of what the colours call floor."""

from __future__ import annotations

import dataclasses
import math

import pytest
from synthetic import carried_floor_model

from imgnav.adapters.world_files import load_world
from imgnav.control.anchor import AnchoredRobot
from imgnav.control.drive_check import CheckResult, check_drive, check_drive_before_turn, creep_back
from imgnav.control.explore import ExplorePolicy, explore
from imgnav.control.explore_route import follow_route
from imgnav.control.explore_run import ExploreRun
from imgnav.params import GuardParams, Params
from imgnav.perception.floor import FloorModel
from imgnav.session import Pose2D
from imgnav.sim.sim_robot import SimRobot

TILT = math.radians(30.0)


def _carried_model(world: str, start: Pose2D) -> FloorModel:
    """A floor model as an explorer carries it (:func:`synthetic.carried_floor_model`)."""
    return carried_floor_model(world, start)


@pytest.fixture(scope="module")
def tiles() -> FloorModel:
    """The lab's floor model as an explorer carries it."""
    return _carried_model("lab", Pose2D(5.0, 2.0, 0.0))


def _true_gap_m(robot: SimRobot) -> float:
    """How far the body could drive straight on before touching something (the truth: the simulator's faces)."""
    probe = SimRobot(robot.world, start=robot.true_pose, seed=0)
    driven = 0.0
    while driven < 1.0 and not probe.move(0.01).bumped:
        driven += 0.01
    return driven


# where explorers bumped before the check: the south wall (skirting the grout's grey), the concrete
# pillar, the bench's front; the colours call each floor
BUMPS = [(4.21, 0.43, 215.0), (3.20, 2.55, 6.0), (6.37, 3.62, -75.0)]


@pytest.mark.parametrize(("x", "y", "yaw"), BUMPS)
def test_the_check_stops_a_drive_short_of_an_obstacle_the_colours_miss(tiles: FloorModel, x: float, y: float,
                                                                       yaw: float) -> None:  # fmt: skip
    params = Params()
    robot = SimRobot(load_world("lab"), start=Pose2D(x, y, math.radians(yaw)), seed=0)
    result = check_drive(robot, tiles, params, robot.model, 0.5, 0.1)
    assert not result.bumped and len(result.views) == 4  # the floor tilt's pair and the steep pair
    gap = _true_gap_m(robot)  # from where the creep ended
    assert gap < 0.4  # the premise: the rest of a 0.5 m drive would bump
    assert result.free_m <= gap


def test_the_crept_views_colours_stop_a_drive_the_parallax_misses(tiles: FloorModel) -> None:
    # lab seed 1 grazed the bench's north face at 30 deg: plain in the colours of the view along the
    # drive, at the edge of the stop's views, and too flat-on for the parallax to find
    start = Pose2D(7.91, 3.73, math.radians(-150.0))
    params = Params()
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    missed = check_drive(robot, tiles, params, robot.model, 0.5, 0.1)
    gap = _true_gap_m(robot)
    assert missed.free_m > gap  # the premise: parallax alone lets the drive bump
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    result = check_drive(robot, tiles, params, robot.model, 0.5, 0.1, unknown=True)
    assert not result.bumped and result.free_m <= gap


def test_the_steep_pair_stops_a_drive_at_a_corner_too_near_for_the_floor_views(tiles: FloorModel) -> None:
    # lab seed 1 bumped a bookcase corner 0.15 m ahead beside the body: nearer than the floor view's
    # nearest floor (0.34 m), its cream books of the tiles' colours
    start = Pose2D(0.69, 2.09, math.radians(150.0))
    params = Params()
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    level = dataclasses.replace(robot.model, near_tilt_rad=0.0)  # a robot model with no steep views
    missed = check_drive(robot, tiles, params, level, 0.5, 0.1, unknown=True)
    gap = _true_gap_m(robot)
    assert not missed.bumped and missed.free_m > gap  # the premise: the floor views alone let it bump
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    result = check_drive(robot, tiles, params, robot.model, 0.5, 0.1, unknown=True)
    assert not result.bumped and result.free_m <= gap and len(result.views) == 4


def test_a_route_leg_s_check_takes_the_steep_pair_too(tiles: FloorModel) -> None:
    # a route's leg (not a step into the unknown) at the same corner: the drift may bring a leg's line there
    start = Pose2D(0.69, 2.09, math.radians(150.0))
    params = Params()
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    missed = check_drive(robot, tiles, params, dataclasses.replace(robot.model, near_tilt_rad=0.0), 0.5, 0.1)
    gap = _true_gap_m(robot)
    assert not missed.bumped and missed.free_m > gap and len(missed.views) == 2  # the premise: level views only
    robot = SimRobot(load_world("lab"), start=start, seed=0)
    result = check_drive(robot, tiles, params, robot.model, 0.5, 0.1)
    assert not result.bumped and result.free_m <= gap and len(result.views) == 4


@pytest.fixture(scope="module")
def oak() -> FloorModel:
    """corridor-t's cross corridor floor model, as an explorer carries it there."""
    return _carried_model("corridor-t", Pose2D(5.0, 10.5, math.pi))


def test_a_step_whose_floor_colours_end_inside_the_creep_does_not_creep(oak: FloorModel) -> None:
    # corridor-t seed 0 crept into the pillar 0.09 m ahead (with this model; the run's own called it floor)
    start = Pose2D(3.45, 11.01, math.radians(167.0))
    robot = SimRobot(load_world("corridor-t"), start=start, seed=0)
    assert _true_gap_m(robot) < 0.1  # the premise: the creep would touch it
    result = check_drive(robot, oak, Params(), robot.model, 0.5, 0.1, unknown=True)
    assert result.crept_m == 0.0 and result.free_m == 0.0 and not result.bumped
    assert robot.true_pose == start and robot.collisions == 0
    open_floor = SimRobot(load_world("corridor-t"), start=Pose2D(5.0, 10.5, math.pi), seed=0)
    clear = check_drive(open_floor, oak, Params(), open_floor.model, 0.5, 0.1, unknown=True)
    assert clear.crept_m == 0.1 and clear.free_m > 0.35  # open floor: it creeps and looks as before


def _backing(within_deg: float = 60.0) -> Params:
    """Parameters with the backing check (``guard.back_within_rad``, the default 60 deg; negative: off)."""
    guard = dataclasses.replace(Params().guard, back_within_rad=math.radians(within_deg))
    return dataclasses.replace(Params(), guard=guard)


def test_a_creep_goes_back_along_the_line_from_back_from_to_back_within() -> None:
    """:func:`creep_back` in microseconds: each bound moves the band of turns for which a check backs."""
    guard = GuardParams(back_from_rad=math.radians(15.0), back_within_rad=math.radians(60.0))
    assert [creep_back(math.radians(a), guard) for a in (0, 10, 20, -40, 59, 70)] == [False, False, True, True,
                                                                                       True, False]  # fmt: skip
    wider = dataclasses.replace(guard, back_from_rad=math.radians(5.0), back_within_rad=math.radians(80.0))
    assert [creep_back(math.radians(a), wider) for a in (0, 10, 70)] == [False, True, True]
    never = dataclasses.replace(guard, back_within_rad=-1.0)  # negative: always forwards
    assert not any(creep_back(math.radians(a), never) for a in (0, 20, 40))


def _arrived(world: str, start: Pose2D, driven_m: float, turn_deg: float) -> tuple[SimRobot, AnchoredRobot]:
    """The simulated robot driven straight ``driven_m`` from ``start`` to a stop, then turned ``turn_deg``."""
    sim = SimRobot(load_world(world), start=start, seed=0)
    robot = AnchoredRobot(sim)
    robot.move(driven_m)
    robot.turn(math.radians(turn_deg))
    return sim, robot


def test_a_check_turned_towards_a_wall_beside_the_stop_creeps_back_the_way_it_came(tiles: FloorModel) -> None:
    # lab seed 3 drove to 0.04 m from the south wall (its skirting has the grout's grey), turned 36 deg
    # towards it for the next step, and crept into it
    sim, robot = _arrived("lab", Pose2D(1.04, 0.40, math.radians(-162.0)), 0.5, 36.0)
    stood = sim.true_pose
    assert _true_gap_m(sim) < 0.1  # the premise: a creep forwards touches it
    forwards = check_drive(SimRobot(load_world("lab"), start=stood, seed=0), tiles, Params(), sim.model,
                           0.5, 0.1, unknown=True)  # fmt: skip
    assert forwards.bumped
    run = ExploreRun(robot, _backing(), sim.model)
    run.model = tiles
    result = run.check(0.5, 0.1)  # the robot came straight here and turned 15-60 deg off its line since: it backs
    assert result.backed_m == 0.1 and not result.bumped and sim.collisions == 0
    assert result.free_m < 0.0 and result.obstacles  # the wall, seen by the pair
    assert run.odometry_m == pytest.approx(0.2, abs=0.01)  # 0.1 m back and forward again
    back = sim.true_pose
    assert math.hypot(back.x_m - stood.x_m, back.y_m - stood.y_m) < 0.01 and back.yaw_rad == pytest.approx(
        stood.yaw_rad, abs=0.01)  # fmt: skip  # where it stood, facing the drive


def test_a_check_that_backs_the_way_it_came_finds_open_floor_as_one_that_creeps_forwards(tiles: FloorModel) -> None:
    params = Params()
    sim, robot = _arrived("lab", Pose2D(5.0, 2.0, 0.0), 0.5, 0.0)
    forwards = check_drive(SimRobot(load_world("lab"), start=sim.true_pose, seed=0), tiles, params,
                           sim.model, 0.5, 0.1)  # fmt: skip
    back = check_drive(robot, tiles, params, sim.model, 0.5, 0.1, back_turn_rad=0.0)
    assert forwards.crept_m == pytest.approx(0.1, abs=0.01) and forwards.free_m == pytest.approx(0.4, abs=0.02)
    assert back.crept_m == pytest.approx(0.0, abs=0.01) and back.free_m == pytest.approx(0.5, abs=0.02)  # one end


def test_straight_on_the_run_s_check_creeps_forwards_and_turned_off_it_backs() -> None:
    for params, turn_deg, backed in ((_backing(), 10.0, 0.0), (_backing(), 40.0, 0.1), (_backing(), 70.0, 0.0),
                                     (Params(), 40.0, 0.1), (_backing(-1.0), 40.0, 0.0)):  # fmt: skip
        sim, robot = _arrived("lab", Pose2D(5.0, 2.0, 0.0), 0.5, turn_deg)
        assert ExploreRun(robot, params, sim.model).check(0.4, 0.1).backed_m == backed


def test_a_check_before_the_turn_towards_a_wall_backs_with_the_camera_panned_and_never_turns(tiles: FloorModel
                                                                                              ) -> None:  # fmt: skip
    # lab seed 3's stop, 0.04 m from the south wall; the next step turns 36 deg towards it
    sim, robot = _arrived("lab", Pose2D(1.04, 0.40, math.radians(-162.0)), 0.5, 0.0)
    stood = sim.true_pose
    run = ExploreRun(robot, _backing(), sim.model)
    run.model = tiles
    result = run.check_before_turn(0.5, 0.1, math.radians(36.0))
    assert result is not None and result.backed_m == 0.1 and not result.bumped and sim.collisions == 0
    assert result.free_m < 0.0 and result.obstacles  # the wall, seen by the pair panned to the drive
    assert run.odometry_m == pytest.approx(0.2, abs=0.01)
    back = sim.true_pose
    assert math.hypot(back.x_m - stood.x_m, back.y_m - stood.y_m) < 0.01
    assert back.yaw_rad == pytest.approx(stood.yaw_rad, abs=1e-3)  # it has not turned: the caller turns
    assert all(f.head is not None and f.head.pan_rad == pytest.approx(math.radians(36.0)) for f in result.views)


def test_a_check_before_the_turn_finds_open_floor_as_the_check_after_it(tiles: FloorModel) -> None:
    params = Params()  # a turn to the right, to open floor
    sim, robot = _arrived("lab", Pose2D(5.0, 2.0, 0.0), 0.5, 0.0)
    before = check_drive_before_turn(robot, tiles, params, sim.model, 0.5, 0.1, math.radians(-30.0),
                                     unknown=True)  # fmt: skip
    sim, robot = _arrived("lab", Pose2D(5.0, 2.0, 0.0), 0.5, -30.0)
    after = check_drive(robot, tiles, params, sim.model, 0.5, 0.1, unknown=True,
                        back_turn_rad=math.radians(-30.0))  # fmt: skip
    assert before.crept_m == pytest.approx(0.0, abs=0.01) and before.free_m == pytest.approx(0.5, abs=0.02)
    assert after.free_m == pytest.approx(before.free_m, abs=0.02) and not before.obstacles


def test_the_check_backs_before_the_turn_only_straight_from_a_drive_and_turning_from_to_within() -> None:
    for params, turned_deg, turn_deg, backs in ((_backing(), 0.0, 40.0, True),
                                                (_backing(), 0.0, -40.0, True),
                                                (_backing(), 0.0, 10.0, False),
                                                (_backing(), 0.0, 70.0, False),
                                                (_backing(), 20.0, 20.0, False),  # turned already
                                                (_backing(-1.0), 0.0, 40.0, False),
                                                (Params(), 0.0, 40.0, True)):  # (the default)  # fmt: skip
        sim, robot = _arrived("lab", Pose2D(5.0, 2.0, 0.0), 0.5, turned_deg)
        result = ExploreRun(robot, params, sim.model).check_before_turn(0.4, 0.1, math.radians(turn_deg))
        assert (result is not None) == backs


def test_open_floor_leaves_the_drive_as_it_was(tiles: FloorModel) -> None:
    params = Params()
    robot = SimRobot(load_world("lab"), start=Pose2D(5.5, 2.0, 0.0), seed=0)
    result = check_drive(robot, tiles, params, robot.model, 0.5, 0.1)
    assert result.free_m == pytest.approx(0.4, abs=0.02)
    assert result.crept_m == 0.1 and not result.bumped


def test_a_bump_while_creeping_is_reported() -> None:
    params = Params()
    robot = SimRobot(load_world("lab"), start=Pose2D(3.575, 2.4, 0.0), seed=0)  # 0.05 m from the pillar's face
    result = check_drive(robot, None, params, robot.model, 0.5, 0.1)
    assert result.bumped and result.free_m == 0.0 and len(result.views) == 2  # the two views before the creep


def _mapped(stops: int = 3):
    params = dataclasses.replace(Params(), explore=dataclasses.replace(Params().explore, max_stops=stops))
    robot = SimRobot(load_world("lab"), seed=0)
    result = explore(robot, params, ExplorePolicy.FRONTIER, body=robot.model)
    return robot, params, result


def test_a_route_leg_found_blocked_every_way_ends_the_route_there() -> None:
    # a stand-in check (the follower's handling is under test): every look finds an obstacle
    robot, params, result = _mapped()
    calls: list[tuple[float, float]] = []

    def blocked(distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult:
        calls.append((distance_m, creep_m))
        robot.move(creep_m)
        return CheckResult(0.05, creep_m, False)

    outcome = follow_route(robot, result.graph, [2, 1, 0], params, check=blocked)
    assert not outcome.reached and not outcome.bumped and outcome.failed_leg == (2, 1)
    assert len(calls) == 1 + 4  # the leg's look, then the side-step's four (25 and 50 deg either way)


def test_a_blocked_leg_is_side_stepped_and_the_route_goes_on() -> None:
    robot, params, result = _mapped()
    calls: list[float] = []

    def first_blocked(distance_m: float, creep_m: float, unknown: bool = False) -> CheckResult:
        calls.append(distance_m)
        robot.move(creep_m)
        free = 0.05 if len(calls) == 1 else distance_m  # the leg's first look is blocked, the rest free
        return CheckResult(free, creep_m, False)

    start = robot.true_pose
    outcome = follow_route(robot, result.graph, [2, 1, 0], params, check=first_blocked)
    assert outcome.reached and not outcome.bumped
    first = result.stops[0].observation.panorama[0].truth
    assert first is not None and first.pose is not None
    end = robot.true_pose
    assert math.hypot(end.x_m - first.pose.x_m, end.y_m - first.pose.y_m) < 0.25  # at node 0 all the same
    assert (start.x_m, start.y_m) != (end.x_m, end.y_m)


def test_a_route_move_towards_a_bump_felt_before_stops_short_without_creeping() -> None:
    sim = SimRobot(load_world("lab"), start=Pose2D(1.5, 1.5, 0.0), seed=0)
    run = ExploreRun(AnchoredRobot(sim), Params(), sim.model)
    clear = run.route_check(0.5, 0.1)  # open floor ahead: the ordinary check creeps and looks
    assert clear.crept_m == pytest.approx(0.1) and clear.free_m > 0.3
    here = run.robot.odometry()
    run.felt(Pose2D(here.x_m + 0.3, here.y_m + 0.05, here.yaw_rad), 1.0)  # a bump's contact, 0.5 m ahead
    before = sim.true_pose
    blocked = run.route_check(0.5, 0.1)
    assert blocked.crept_m == 0.0 and not blocked.bumped and sim.true_pose == before  # not a millimetre nearer
    half = run.body.radius_m + run.params.explore.clearance_m
    assert blocked.free_m == pytest.approx(0.5 - half, abs=0.01)


def _corridor_t_at_the_cross_corridors_wall(seen_obstacle_stops: int) -> tuple[SimRobot, ExploreRun]:
    """Where corridor-t seed 1 bumped: a route's side-step check left the body 0.03 m from the wall
    it saw, and the frontier step then chosen, 7 deg off, crept into it."""
    guard = dataclasses.replace(Params().guard, seen_obstacle_stops=seen_obstacle_stops)
    params = dataclasses.replace(Params(), guard=guard)
    sim = SimRobot(load_world("corridor-t"), start=Pose2D(3.04, 10.81, math.radians(118.0)), seed=0)
    run = ExploreRun(AnchoredRobot(sim), params, sim.model)
    seen = run.check(0.5, 0.1)
    assert not seen.bumped and seen.free_m < 0.0 and seen.obstacles  # the wall, seen after the creep
    sim.turn(math.radians(7.0))
    assert _true_gap_m(sim) < 0.1  # the premise: a creep of 0.1 m touches it
    return sim, run


def test_a_drive_towards_an_obstacle_a_check_just_saw_stops_short_without_creeping() -> None:
    sim, run = _corridor_t_at_the_cross_corridors_wall(seen_obstacle_stops=2)
    before = sim.true_pose
    step = run.route_check(0.4, 0.1)
    assert step.crept_m == 0.0 and not step.bumped and sim.true_pose == before
    assert sim.collisions == 0


def test_without_the_seen_points_the_next_checks_creep_bumps() -> None:
    sim, run = _corridor_t_at_the_cross_corridors_wall(seen_obstacle_stops=0)
    step = run.route_check(0.4, 0.1)
    assert step.bumped and sim.collisions == 1


def test_seen_points_bound_the_drives_of_two_stops_then_are_forgotten() -> None:
    sim = SimRobot(load_world("lab"), start=Pose2D(1.5, 1.5, 0.0), seed=0)
    run = ExploreRun(AnchoredRobot(sim), Params(), sim.model)
    run.seen.append((0, (2.0, 1.5)))  # seen before the first stop (made on the way to it)
    assert (2.0, 1.5) in run.obstacles()
    run.places += 1  # (the count of stops at new places is all obstacles() reads)
    assert (2.0, 1.5) in run.obstacles()  # the stop the drive that saw it led to
    run.places += 1
    assert (2.0, 1.5) not in run.obstacles()


def test_a_stop_made_where_the_last_one_was_does_not_age_the_seen_points() -> None:
    # lab seed 3 stood in a pocket for three revisits, forgot the cabinet its check had seen, and crept into it
    sim = SimRobot(load_world("lab"), start=Pose2D(5.0, 2.0, 0.0), seed=0)
    run = ExploreRun(AnchoredRobot(sim), Params(), sim.model)
    run.stop(None)
    run.seen.append((run.places, (5.6, 2.0)))
    for _ in range(3):
        run.stop(0, same_place=True)  # revisits, not a centimetre away
    assert (5.6, 2.0) in run.obstacles() and run.places == 1
    run.move(0.2)
    run.stop(0)
    run.move(0.2)
    run.stop(len(run.stops) - 1)  # two new places since
    assert (5.6, 2.0) not in run.obstacles() and run.places == 3
