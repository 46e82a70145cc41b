"""[S08] II-D goto: the re-plan decisions and the phases told, with a scripted localiser and servo."""

from __future__ import annotations

import math
from collections.abc import Callable

import pytest

from imgnav.control import goto as goto_module
from imgnav.control.goto import MAX_REPLANS, GotoResult, goto
from imgnav.control.servo import ServoResult, ServoStatus
from imgnav.graph.model import Edge, EdgeKind, MapGraph, Node, PoseSource, RelativePose
from imgnav.params import Params
from imgnav.session import Pose2D

REACHED, FAILED, BLOCKED = ServoStatus.REACHED, ServoStatus.FAILED, ServoStatus.BLOCKED


def _chain() -> MapGraph:
    """Nodes 0 - 1 - 2 along x, 0.5 m apart, facing +x; 1 - 3, 3 0.5 m left of 1; 4 alone."""
    graph = MapGraph()
    for i in range(5):
        graph.add_node(Node(i, (), None, 0))
    for a, b, pose in ((0, 1, RelativePose(0.0, 0.0, 0.5)), (1, 2, RelativePose(0.0, 0.0, 0.5)),
                       (1, 3, RelativePose(0.0, math.pi / 2.0, 0.5))):  # fmt: skip
        graph.add_edge(Edge(a, b, pose, PoseSource.ESSENTIAL, 50, 0, 0, EdgeKind.ROUTE, 0, 1.0, 100.0))
    return graph


class _Script:
    """Where the robot localises, how each servo ends, and everything goto asked and told."""

    def __init__(self, places: list[int | None], servos: list[ServoStatus]) -> None:
        self.places, self.servos = iter(places), iter(servos)
        self.log: list[tuple[object, ...]] = []

    def localise_here(self, robot: object, localiser: object, graph: MapGraph) -> tuple[int, Pose2D] | None:
        node = next(self.places, None)
        return None if node is None else (node, Pose2D(0.0, 0.0, 0.0))

    def servo(self, graph: MapGraph, extract: object, params: Params) -> _Script:
        return self

    def to_node(self, robot: object, node: int, guess: Pose2D, tolerance_m: float) -> ServoResult:
        status = next(self.servos, REACHED)
        self.log.append(("servo", node, tolerance_m))
        return ServoResult(node, status, 1, "" if status is REACHED else f"{status} at {node}", guess)

    def told(self, phase: str, doing: str) -> None:
        self.log.append(("phase", phase, doing))


Scripted = Callable[[list[int | None], list[ServoStatus]], _Script]


@pytest.fixture
def script(monkeypatch: pytest.MonkeyPatch) -> Scripted:
    def scripted(places: list[int | None], servos: list[ServoStatus]) -> _Script:
        made = _Script(places, servos)
        monkeypatch.setattr(goto_module, "localise_here", made.localise_here)
        monkeypatch.setattr(goto_module, "Servo", made.servo)
        return made

    return scripted


class _Localiser:
    features = None


def _run(made: _Script, goal: int) -> GotoResult:
    return goto(None, _chain(), _Localiser(), goal, Params(), made.told)  # type: ignore[arg-type]


def test_goto_servos_along_the_route_via_then_tight(script: Scripted) -> None:
    made = script([0], [])
    sp = Params().servo
    assert _run(made, 2) == GotoResult(True, (0, 1, 2), 3, "")
    assert made.log == [("phase", "localising", ""),
                        ("phase", "waypoint 1 of 3 (node 0)", "servo"), ("servo", 0, sp.via_tolerance_m),
                        ("phase", "waypoint 2 of 3 (node 1)", "servo"), ("servo", 1, sp.via_tolerance_m),
                        ("phase", "waypoint 3 of 3 (node 2)", "servo"), ("servo", 2, sp.tolerance_m)]  # fmt: skip


def test_a_failed_or_blocked_servo_relocalises_and_replans(script: Scripted) -> None:
    made = script([0, 1], [REACHED, BLOCKED])
    assert _run(made, 3) == GotoResult(True, (1, 3), 2, "")
    phases = [entry[1] for entry in made.log if entry[0] == "phase" and str(entry[1]).startswith("localising")]
    assert phases == ["localising", f"localising (re-plan 1 of {MAX_REPLANS})"]


def test_goto_gives_up_after_max_replans_with_the_last_reason(script: Scripted) -> None:
    made = script([0] * 5, [REACHED, FAILED] * 5)
    assert _run(made, 2) == GotoResult(False, (0, 1, 2), 1, f"servo failed {MAX_REPLANS + 1} times: failed at 1")
    assert sum(entry[0] == "servo" for entry in made.log) == 2 * (MAX_REPLANS + 1)


def test_goto_stops_when_lost_or_without_a_route(script: Scripted) -> None:
    assert _run(script([None], []), 2) == GotoResult(False, (), 0, "not localised: no panorama view matched the map")
    lost_on_replan = _run(script([0, None], [REACHED, BLOCKED]), 2)
    assert lost_on_replan == GotoResult(False, (0, 1, 2), 1, "not localised: no panorama view matched the map")
    no_route = _run(script([0], []), 4)
    assert (no_route.arrived, no_route.route, no_route.reached) == (False, (), 0)
    assert no_route.reason.startswith("no route from node 0 to node 4")
