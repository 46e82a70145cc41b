"""The frontier policy ([S08] Alg. 1): from the frontier book and the latest stop to an intent. Pure.

No robot here: the policy reads the open list (:class:`FrontierBook`), where the robot stands and how
far the way is free along a bearing (``free_m``, the run's measured ranges and the contacts and
obstacle points it keeps), and says what to do next:

* :class:`DriveTo`: a step at the open frontier nearest the heading, as far as the way is free and
  at most ``stop_spacing_m``;
* :class:`Blocked`: that frontier's way is not free from this node (it stays open for other nodes,
  at most :data:`MAX_BLOCKED` of them, then it is given up);
* :class:`Backtrack`: no open frontier leads on from here; the nodes one does lead on from;
* :class:`Done`: no open frontier anywhere.

Beside the intent: :func:`limit` (the run's limits) and :func:`backtrack_route` (the route a
:class:`Backtrack` follows, over the legs driven).

The guarded motion (checks, creeps, backing off) and the loop that acts on an intent live in
:mod:`imgnav.control.explore`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

from imgnav.control.explore_frontier import FrontierBook, TrackedFrontier
from imgnav.control.explore_records import ExploreEnd
from imgnav.errors import NoRouteError
from imgnav.graph.model import MapGraph
from imgnav.graph.plan import Planner, Route
from imgnav.params import ExploreParams
from imgnav.session import Pose2D

MAX_BLOCKED = 3  # a frontier the robot was blocked towards from this many nodes is given up (one blocked way
# may be the odometry's drift or a false obstacle point; three nodes that agree are the floor's shape)
MAX_LEG_FAILURES = 2  # a driven leg a route failed on this many times is planned over only when nothing else
# leads where the robot must go (once may be the drift: a corridor's chain of legs has no way round), and never
# after twice as many

FreeM = Callable[[float], float]  # bearing (the stop's frame) -> metres the robot may drive along it


@dataclass(frozen=True, slots=True)
class DriveTo:
    """Drive ``step_m`` at ``frontier``, turned to ``bearing_rad`` (the stop's frame)."""

    frontier: TrackedFrontier
    bearing_rad: float
    step_m: float


@dataclass(frozen=True, slots=True)
class Blocked:
    """``frontier``'s way is free only ``free_m`` from here: less than a step."""

    frontier: TrackedFrontier
    free_m: float


@dataclass(frozen=True, slots=True)
class Backtrack:
    """Nothing leads on from here: go to the nearest of ``targets``, nodes an open frontier leads on from."""

    targets: tuple[int, ...]


@dataclass(frozen=True, slots=True)
class Done:
    """No open frontier anywhere: the run is explored."""


Intent = DriveTo | Blocked | Backtrack | Done


def nearest_heading(book: FrontierBook, node: int, pose: Pose2D) -> TrackedFrontier | None:
    """The open frontier ``node`` leads to whose target lies nearest the robot's heading (None: none)."""
    candidates = book.open_at(node)
    if not candidates:
        return None
    return min(candidates, key=lambda f: abs(book.bearing_to(pose, f)))


def step_at(book: FrontierBook, frontier: TrackedFrontier, pose: Pose2D, free_m: FreeM, spacing_m: float,
            min_move_m: float) -> DriveTo | Blocked:  # fmt: skip
    """A step at ``frontier`` from ``pose``: to its target, at most ``spacing_m``, no farther than the way is free;
    :class:`Blocked` when that is less than ``min_move_m``."""
    bearing = book.bearing_to(pose, frontier)
    dist = math.hypot(frontier.target_xy[0] - pose.x_m, frontier.target_xy[1] - pose.y_m)
    step = min(spacing_m, dist, free_m(bearing))
    return Blocked(frontier, step) if step < min_move_m else DriveTo(frontier, bearing, step)


def block(frontier: TrackedFrontier, node: int) -> None:
    """Record that the way to ``frontier`` is not free from ``node``; give it up at :data:`MAX_BLOCKED` nodes."""
    frontier.blocked_at.add(node)
    frontier.open = len(frontier.blocked_at) < MAX_BLOCKED


def decide(book: FrontierBook, node: int, pose: Pose2D, free_m: FreeM, spacing_m: float,
           min_move_m: float) -> Intent:  # fmt: skip
    """[S08] Alg. 1's next intent at ``node`` (the robot at ``pose``): a step at the frontier nearest the
    heading, or (none free from here) the frontier recorded blocked and the next one; else backtrack or done.

    A :class:`Blocked` frontier is recorded (:func:`block`) before the next is tried, so the intent
    returned is always :class:`DriveTo`, :class:`Backtrack` or :class:`Done`; a :class:`DriveTo` whose
    guarded drive then fails is recorded by the caller the same way.
    """
    while (frontier := nearest_heading(book, node, pose)) is not None:
        intent = step_at(book, frontier, pose, free_m, spacing_m, min_move_m)
        if isinstance(intent, DriveTo):
            return intent
        block(frontier, node)
    targets = tuple(n for n in book.open_nodes() if n != node)
    return Backtrack(targets) if targets else Done()


def limit(stops: int, travelled_m: float, params: ExploreParams) -> ExploreEnd | None:
    """The limit a run of ``stops`` stops that has driven ``travelled_m`` has reached, if any."""
    if stops >= params.max_stops:
        return ExploreEnd.MAX_STOPS
    if travelled_m >= params.max_distance_m:
        return ExploreEnd.MAX_DISTANCE
    return None


Leg = tuple[int, int]  # (smaller node id, larger)


def backtrack_route(graph: MapGraph, driven: set[Leg], failures: dict[Leg, int], node: int,
                    targets: list[int]) -> Route | None:  # fmt: skip
    """The route over driven legs from ``node`` to the nearest of ``targets`` ([S08] II-D travel time); a leg
    failed on ``MAX_LEG_FAILURES`` times only when nothing else leads there, never one failed on twice that;
    None when none does."""
    for tries in (MAX_LEG_FAILURES, 2 * MAX_LEG_FAILURES):
        legs = {k: e for k, e in graph.edges.items() if k in driven and failures.get(k, 0) < tries}
        try:
            return Planner(MapGraph(graph.nodes, legs)).route(node, targets)
        except NoRouteError:
            continue
    return None


__all__ = ["MAX_BLOCKED", "MAX_LEG_FAILURES", "Backtrack", "Blocked", "Done", "DriveTo", "FreeM", "Intent", "Leg",
           "backtrack_route", "block", "decide", "limit", "nearest_heading", "step_at"]
