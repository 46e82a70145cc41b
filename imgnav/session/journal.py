"""What an exploring robot decided, as a recording keeps it: its stops and its re-anchorings.

A recording's frames alone do not say which views made one stop (a drive check's views look like
stops), nor where the robot believed it stood after re-anchoring its odometry. The explorer logs
both (``/imgnav/stop``, ``/imgnav/anchor``), so processing the recording offline replays the stops,
frontiers and map the live run made (:mod:`imgnav.control.explore_replay`).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass

from imgnav.errors import SessionError
from imgnav.session.model import Pose2D

IDENTITY = Pose2D(0.0, 0.0, 0.0)


@dataclass(frozen=True, slots=True)
class StopRecord:
    """One stop as the explorer made it.

    Attributes:
        node: its node id in the map.
        floor_views: frame ids of its floor views, in the order taken.
        panorama: frame ids of its panorama views, in the order taken.
        checks: frame ids of the drive checks' views since the stop before (parallax partners).
        odom: the robot's pose at the stop, map frame (re-anchored odometry).
        linked_from: the node it was driven to straight from (None: the first stop, a random step).
        same_place: it stands where ``linked_from`` was made (a route's arrival).
        change: the re-anchoring the stop's visual heading made after it was taken (identity: none).
    """

    node: int
    floor_views: tuple[str, ...]
    panorama: tuple[str, ...]
    checks: tuple[str, ...]
    odom: Pose2D
    linked_from: int | None = None
    same_place: bool = False
    change: Pose2D = IDENTITY

    def to_json(self) -> str:
        return json.dumps({"node": self.node, "floor_views": list(self.floor_views), "panorama": list(self.panorama),
                           "checks": list(self.checks), "odom": _pose_list(self.odom), "linked_from": self.linked_from,
                           "same_place": self.same_place, "change": _pose_list(self.change)})  # fmt: skip

    @classmethod
    def from_json(cls, text: str, where: str) -> StopRecord:
        """Raises: SessionError, naming ``where``, for a record that is not one."""
        try:
            d = json.loads(text)
            linked = d["linked_from"]
            return cls(int(d["node"]), _ids(d["floor_views"]), _ids(d["panorama"]), _ids(d["checks"]),
                       _pose(d["odom"]), None if linked is None else int(linked), bool(d["same_place"]),
                       _pose(d["change"]))  # fmt: skip
        except (ValueError, KeyError, TypeError) as err:
            msg = f"{where}: a /imgnav/stop record is damaged ({err}); record the run again"
            raise SessionError(msg) from err


@dataclass(frozen=True, slots=True)
class AnchorRecord:
    """A re-anchoring: from the ``frames``-th recorded frame on, map pose = ``map_from_odom`` * odometry."""

    frames: int
    map_from_odom: Pose2D

    def to_json(self) -> str:
        return json.dumps({"frames": self.frames, "map_from_odom": _pose_list(self.map_from_odom)})

    @classmethod
    def from_json(cls, text: str, where: str) -> AnchorRecord:
        """Raises: SessionError, naming ``where``, for a record that is not one."""
        try:
            d = json.loads(text)
            return cls(int(d["frames"]), _pose(d["map_from_odom"]))
        except (ValueError, KeyError, TypeError) as err:
            msg = f"{where}: a /imgnav/anchor record is damaged ({err}); record the run again"
            raise SessionError(msg) from err


def _pose_list(p: Pose2D) -> list[float]:
    return [p.x_m, p.y_m, p.yaw_rad]


def _pose(v: object) -> Pose2D:
    if not isinstance(v, list) or len(v) != 3 or not all(isinstance(x, int | float) and math.isfinite(x) for x in v):
        msg = f"a pose must be [x, y, yaw], got {v!r:.40}"
        raise ValueError(msg)
    return Pose2D(float(v[0]), float(v[1]), float(v[2]))


def _ids(v: object) -> tuple[str, ...]:
    if not isinstance(v, list) or not all(isinstance(x, str) for x in v):
        msg = f"frame ids must be a list of strings, got {v!r:.40}"
        raise ValueError(msg)
    return tuple(v)


__all__ = ["IDENTITY", "AnchorRecord", "StopRecord"]
