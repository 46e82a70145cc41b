"""[S08] II-D goto: localise, plan the fastest route to a node, servo along it; re-plan after a failed servo.

1. Localise a fresh zero-tilt panorama (:func:`imgnav.control.home.localise_here`, as homing does):
   the node the robot is at and its heading there.
2. Plan the fastest route to the goal ([S08] travel-time weights, :class:`RouteWeights.S08`) over the
   drivable edges (:func:`imgnav.control.home.drivable`).
3. Servo to each waypoint in turn (:meth:`Servo.to_node`): the intermediate ones within
   ``via_tolerance_m``, the goal within ``tolerance_m``. The pose reached at one waypoint, carried
   through the edge (:func:`imgnav.control.home.pose_in`), is the next one's guess.
4. A servo that fails (lost views, or blocked by the bump sensor) triggers a re-localisation and
   a new plan, at most :data:`MAX_REPLANS` times; then the run stops with the last servo's reason.

Never raises for a lost view or a missing route: the run stops with the reason. The map is not
changed (goto learns no weights; homing does).
"""

from __future__ import annotations

import logging
from collections.abc import Callable
from dataclasses import dataclass

from imgnav.control.home import drivable, localise_here, pose_in
from imgnav.control.servo import Servo
from imgnav.errors import NoRouteError
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import Planner, RouteWeights
from imgnav.localise.localiser import Localiser
from imgnav.params import Params
from imgnav.robot import Robot
from imgnav.session.model import Pose2D

log = logging.getLogger(__name__)
MAX_REPLANS = 2  # re-localise and re-plan at most this often after a failed servo (homing: HomeParams)

OnPhase = Callable[[str, str], None]
"""``(phase, doing)``: what the robot does next, for what ("waypoint 2 of 5 (node 7)"), and the step
that starts now ("servo"; "" when the robot's next command is the first news of it)."""


@dataclass(frozen=True, slots=True)
class GotoResult:
    """How a goto run ended.

    Attributes:
        arrived: the goal node was reached by servoing.
        route: the nodes of the last planned route (empty when none was planned).
        reached: waypoints of the last route reached.
        reason: why it stopped short ("" on success).
    """

    arrived: bool
    route: tuple[int, ...]
    reached: int
    reason: str


def goto(robot: Robot, graph: MapGraph, localiser: Localiser, goal: int, params: Params,
         on_phase: OnPhase | None = None) -> GotoResult:  # fmt: skip
    """Localise, plan and servo to ``goal``; re-localise and re-plan after a failed servo.

    Args:
        robot: the robot.
        graph: the map (unchanged).
        localiser: answers panoramas against ``graph`` (its index); its extractor serves the servo.
        goal: the node to go to.
        params: servo, home (``max_shortcut_m``) and feature params.
        on_phase: told each phase as it starts (see :data:`OnPhase`).

    Returns:
        How it ended; never raises for a lost view or a missing route.
    """
    tell = on_phase or _silent
    servo = Servo(graph, localiser.features, params)
    usable = drivable(graph, params.home.max_shortcut_m)
    route: tuple[int, ...] = ()
    reached, why = 0, ""
    for attempt in range(MAX_REPLANS + 1):
        tell("localising" + (f" (re-plan {attempt} of {MAX_REPLANS})" if attempt else ""), "")
        where = localise_here(robot, localiser, graph)
        if where is None:
            return GotoResult(False, route, reached, "not localised: no panorama view matched the map")
        node, guess = where
        try:
            route = Planner(usable, RouteWeights.S08).route(node, [goal]).nodes
        except NoRouteError as err:
            log.info("goto %d: no route from node %d (%s)", goal, node, err)
            return GotoResult(False, route, reached, str(err))
        log.info("goto %d: localised at node %d, route %s", goal, node, list(route))
        reached, why = _follow(robot, servo, usable, route, guess, params, tell)
        if reached < len(route):
            log.info("goto %d: servo to node %d failed (%s)", goal, route[reached], why)
        if reached == len(route):
            return GotoResult(True, route, reached, "")
    return GotoResult(False, route, reached, f"servo failed {MAX_REPLANS + 1} times: {why}")


def _follow(robot: Robot, servo: Servo, graph: MapGraph, route: tuple[int, ...], guess: Pose2D, params: Params,
            tell: OnPhase) -> tuple[int, str]:  # fmt: skip
    """Servo along ``route``; (waypoints reached, the failed servo's reason or "").

    Unlike homing's follower the first node is no entry to tighten on: only the goal is reached
    within ``tolerance_m``, every other waypoint within ``via_tolerance_m``.
    """
    sp = params.servo
    for k, node in enumerate(route):
        tell(f"waypoint {k + 1} of {len(route)} (node {node})", "servo")
        last = k == len(route) - 1
        result = servo.to_node(robot, node, guess, sp.tolerance_m if last else sp.via_tolerance_m)
        log.debug("waypoint %d (node %d): %s", k + 1, node, "reached" if result.reached else result.reason)
        if not result.reached:
            return k, result.reason
        if not last:
            guess = pose_in(graph, route[k + 1], node, result.pose)
    return len(route), ""


def _silent(_phase: str, _doing: str) -> None:
    pass


__all__ = ["MAX_REPLANS", "GotoResult", "OnPhase", "goto"]
