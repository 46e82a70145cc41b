"""``imgnav.api`` only orchestrates: no loop in it drives the robot (STYLE.md, Architecture).

A loop that calls the robot's motion commands or the servo, or follows a route, is a control loop
and belongs in :mod:`imgnav.control`. The check reads the source with :mod:`ast`: a call whose
name (``robot.move(...)``, ``servo.to_node(...)``, ``follow_route(...)``) is one of
:data:`MOTION_CALLS` anywhere inside a ``for``/``while`` body (or a ``while`` test, or a
comprehension, which is a loop too) is a violation.
"""

from __future__ import annotations

import ast
from pathlib import Path

import imgnav.api
from imgnav.control.explore_route import FOLLOWERS
from imgnav.control.servo import Servo
from imgnav.robot import Robot

ROBOT_MOTION = frozenset({"capture", "move", "turn"})  # Robot's commands that move the head or the wheels
SERVO_MOTION = frozenset({"look", "to_node"})  # Servo's methods that capture or drive
ROUTE_FOLLOWERS = frozenset({"follow_route", "servo_route"})  # explore_route's followers (FOLLOWERS)
MOTION_CALLS = ROBOT_MOTION | SERVO_MOTION | ROUTE_FOLLOWERS

_COMPREHENSIONS = (ast.ListComp, ast.SetComp, ast.DictComp, ast.GeneratorExp)


def _called_name(call: ast.Call) -> str | None:
    if isinstance(call.func, ast.Attribute):
        return call.func.attr
    if isinstance(call.func, ast.Name):
        return call.func.id
    return None


def _repeated(loop: ast.AST) -> list[ast.AST]:
    """The parts of a loop that run once per iteration (a ``for``'s iterable and any ``else`` run once)."""
    if isinstance(loop, (ast.For, ast.AsyncFor)):
        return list(loop.body)
    if isinstance(loop, ast.While):
        return [loop.test, *loop.body]
    if isinstance(loop, _COMPREHENSIONS):
        parts: list[ast.AST] = [loop.key, loop.value] if isinstance(loop, ast.DictComp) else [loop.elt]
        for i, gen in enumerate(loop.generators):
            parts += ([gen.iter] if i else []) + list(gen.ifs)  # the first iterable is evaluated once
        return parts
    return []


def motion_loops(source: str, filename: str = "<string>") -> list[str]:
    """``file:line: ...`` for each call in :data:`MOTION_CALLS` inside a loop of ``source``."""
    found: set[tuple[int, int, str]] = set()
    for loop in ast.walk(ast.parse(source, filename)):
        for part in _repeated(loop):
            for node in ast.walk(part):
                name = _called_name(node) if isinstance(node, ast.Call) else None
                if name in MOTION_CALLS:
                    found.add((node.lineno, loop.lineno, f"{name}()"))
    return [f"{filename}:{line}: {call} inside the loop at line {loop_line}; move the loop to imgnav.control"
            for line, loop_line, call in sorted(found)]  # fmt: skip


def test_the_motion_names_are_the_robots_and_the_servos() -> None:
    assert {name for name in ROBOT_MOTION if callable(getattr(Robot, name, None))} == ROBOT_MOTION
    assert {name for name in SERVO_MOTION if callable(getattr(Servo, name, None))} == SERVO_MOTION
    assert {f.__name__ for f in FOLLOWERS.values()} == ROUTE_FOLLOWERS


def test_api_has_no_loop_that_drives_the_robot() -> None:
    root = Path(imgnav.api.__file__).parent
    files = sorted(root.rglob("*.py"))
    assert files
    found = [v for path in files for v in motion_loops(path.read_text(encoding="utf-8"), str(path))]
    assert not found, "imgnav.api only orchestrates:\n" + "\n".join(found)


def test_the_checker_finds_motion_in_loops_at_any_depth() -> None:
    source = """
def servo_along(robot, servo, route, guess):
    for k, node in enumerate(route):
        if k:
            with open("log") as log:
                servo.to_node(robot, node, guess, 0.1)
    while robot.move(0.1).bumped:
        pass
    views = [robot.capture(pan, 0.0) for pan in (0.0, 1.0)]
    robot.turn(0.5)  # once, outside any loop: orchestration
    for route in (): ...
    else:
        robot.turn(0.5)  # a for's else runs once
"""
    found = motion_loops(source, "drive.py")
    assert [v.split(": ", 1)[0] for v in found] == ["drive.py:6", "drive.py:7", "drive.py:9"]
    assert found[0] == ("drive.py:6: to_node() inside the loop at line 3; move the loop to imgnav.control")
    assert "move() inside the loop at line 7" in found[1]
    assert "capture() inside the loop at line 9" in found[2]


def test_the_checker_passes_loops_that_do_not_drive() -> None:
    source = """
for path in inputs:
    report.append(localise(path))
result = goto_node(robot, graph, localiser, goal, params)
frames = [f.stamp_ns for f in session.frames()]
"""
    assert motion_loops(source) == []
