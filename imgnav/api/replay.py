"""A recorded exploration, replayed: the stops and map its robot made (``horizons``, ``graph build``,
``eval explore`` on a recording made with ``explore --record`` or ``drive explore --record``).

The recording carries the explorer's stop and anchor logs and, in its ``imgnav`` metadata, the
params and robot model the run used; the replay uses those, so it gives the live run's stops,
frontiers, nodes and edges (:mod:`imgnav.control.explore_replay`). A recording without the logs
(``sim record``, a teleoperated run) is none of this module's business: None.
"""

from __future__ import annotations

import dataclasses
import json
from dataclasses import dataclass
from pathlib import Path

from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import read_journal
from imgnav.control.explore_replay import ReplayedStop, replay_graph, replay_stops
from imgnav.errors import InputError
from imgnav.graph.model import MapGraph
from imgnav.params import Params
from imgnav.params_schema import params_from_dict
from imgnav.robot import RobotModel
from imgnav.robot.profile import model_from_dict
from imgnav.session.journal import AnchorRecord, StopRecord

PARAMS_KEY = "params_json"  # imgnav metadata: the run's resolved params
ROBOT_KEY = "robot_json"  # ...and its robot model


def run_metadata(params_json: str, body: RobotModel) -> dict[str, str]:
    """What a recording must carry to replay: the params (as ``params_json`` gives them) and the robot model."""
    return {PARAMS_KEY: params_json, ROBOT_KEY: json.dumps(dataclasses.asdict(body))}


@dataclass(frozen=True, slots=True)
class RecordedRun:
    """A recorded exploration's stops, replayed, and what they were replayed with."""

    path: Path
    stops: tuple[ReplayedStop, ...]
    params: Params
    body: RobotModel

    def graph(self) -> MapGraph:
        """The map the run made."""
        graph = replay_graph(self.stops, self.params, self.body)
        graph.sources = [str(self.path)]
        return graph


def recorded_run(path: Path, journal: tuple[list[StopRecord], list[AnchorRecord]] | None = None
                 ) -> RecordedRun | None:  # fmt: skip
    """The run recorded in ``path`` replayed, or None when the recording has no stop log (``journal``: its
    stop and anchor logs, where the caller has read them already).

    Raises:
        SessionError: the file cannot be read, or a log record is damaged.
        InputError: its params or robot model cannot be read, or a stop does not replay.
    """
    if Path(path).suffix.lower() != ".mcap":
        return None
    records, anchors = read_journal(path) if journal is None else journal
    if not records:
        return None
    session = open_session(path)
    meta = session.metadata.get("imgnav", {})
    try:
        params = params_from_dict(json.loads(meta[PARAMS_KEY]), f"{path} metadata {PARAMS_KEY}")
        body = model_from_dict(json.loads(meta[ROBOT_KEY]), f"{path} metadata {ROBOT_KEY}")
    except (KeyError, ValueError, InputError) as err:
        msg = (f"{path}: its stop log cannot be replayed without the run's params and robot model ({err}); "
               "record it again")  # fmt: skip
        raise InputError(msg) from err
    try:
        stops = tuple(replay_stops(session.frames(), records, anchors, params, body))
    except InputError as err:
        raise type(err)(f"{path}: {err}") from err
    return RecordedRun(Path(path), stops, params, body)


__all__ = ["PARAMS_KEY", "ROBOT_KEY", "RecordedRun", "recorded_run", "run_metadata"]
