"""What an exploration is and leaves: its policy, why it ended, its stops and result, and the journal it logs to.

The records of :mod:`imgnav.control.explore_run` (the run's state) and :mod:`imgnav.control.explore`
(its decisions); a recording's ``/imgnav/stop`` log is written through :class:`Journal`.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

from imgnav.graph.model import MapGraph
from imgnav.perception.stop import Observation
from imgnav.session import Frame, Pose2D
from imgnav.session.journal import StopRecord


class ExplorePolicy(StrEnum):
    """How the next motion is chosen."""

    FRONTIER = "frontier"  # [S08] Alg. 1
    RANDOM = "random"  # [M07] III-A



class ExploreEnd(StrEnum):
    """Why a run ended."""

    EXPLORED = "explored"  # no open frontier anywhere
    NO_ROUTE = "no_route"  # frontiers were open, but no driven leg led to them any more (given up)
    MAX_STOPS = "max_stops"
    MAX_DISTANCE = "max_distance"


class Journal(Protocol):
    """Where an exploration logs what it decided (a recording's ``/imgnav/stop`` and ``/imgnav/anchor``)."""

    def anchored(self, map_from_odom: Pose2D) -> None:
        """The odometry was re-anchored: map pose = ``map_from_odom`` * odometry from now on."""

    def stopped(self, record: StopRecord) -> None:
        """A stop was made (its views, the checks it used, how it was linked)."""


def frame_ids(frames: Sequence[Frame]) -> tuple[str, ...]:
    """The frames' ids, in order (a stop record names its views so)."""
    return tuple(f.frame_id for f in frames)


@dataclass(frozen=True, slots=True)
class ExploreStop:
    """One stop of the run: its node and what it saw, with the distance driven so far."""

    node: int
    observation: Observation
    travelled_m: float
    opened: int  # frontiers it opened (0 for the random walk)
    looks: tuple[Frame, ...] = ()  # drive checks' floor views taken since the stop before (imgnav.control.drive_check)


@dataclass(frozen=True, slots=True)
class ExploreResult:
    """A finished exploration: the map and how it went."""

    graph: MapGraph
    stops: tuple[ExploreStop, ...]
    travelled_m: float
    collisions: int
    reason: ExploreEnd
    policy: ExplorePolicy


__all__ = ["ExploreEnd", "ExplorePolicy", "ExploreResult", "ExploreStop", "Journal", "frame_ids"]
