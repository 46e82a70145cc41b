"""A recorded exploration replayed offline: the stops, frontiers and map the live run made.

The recording keeps every frame with its raw odometry, and what the explorer decided: each stop's
views and checks and how it was linked (``/imgnav/stop``), and each re-anchoring of the odometry
(``/imgnav/anchor``). :func:`replay_stops` maps every frame into the frame the robot then believed
in and runs each stop through the same :func:`imgnav.perception.stop.observe`, carrying the floor
model as the robot did; :func:`replay_graph` adds the stops to the map as the explorer did. A stop
whose recorded views do not replay (another robot model or parameters) is an error, never a guess.
"""

from __future__ import annotations

import bisect
from collections.abc import Iterable, Iterator, Sequence
from dataclasses import dataclass

from imgnav.control.anchor import moved
from imgnav.control.servo_geometry import compose
from imgnav.errors import InputError
from imgnav.graph.build import SequenceBuilder, Stop
from imgnav.graph.model import EdgeKind, MapGraph
from imgnav.params import Params
from imgnav.perception.floor import FloorModel
from imgnav.perception.stop import Observation, RecordedLook, moved_observation, observe
from imgnav.robot import RobotModel
from imgnav.session import CameraCalibration, Frame
from imgnav.session.journal import IDENTITY, AnchorRecord, StopRecord


@dataclass(frozen=True, slots=True)
class ReplayedStop:
    """One recorded stop replayed: its record and the observation as the robot took it (before any
    re-anchoring the stop itself made; :attr:`anchored` is after it)."""

    record: StopRecord
    observation: Observation

    @property
    def anchored(self) -> Observation:
        change = self.record.change
        if change == IDENTITY:
            return self.observation
        obs = self.observation
        return moved_observation(obs, lambda f: moved(f, change), compose(change, obs.odom))


def _anchored_frames(frames: Iterable[Frame], anchors: Sequence[AnchorRecord]) -> dict[str, Frame]:
    """Every frame by id, its odometry in the frame the robot believed in when it was taken."""
    starts = [a.frames for a in anchors]
    out: dict[str, Frame] = {}
    for index, frame in enumerate(frames):
        k = bisect.bisect_right(starts, index) - 1
        out[frame.frame_id] = moved(frame, anchors[k].map_from_odom) if k >= 0 else frame
    return out


def replay_stops(frames: Iterable[Frame], records: Sequence[StopRecord], anchors: Sequence[AnchorRecord],
                 params: Params, body: RobotModel, calibration: CameraCalibration | None = None
                 ) -> Iterator[ReplayedStop]:  # fmt: skip
    """Each recorded stop, observed again from its recorded frames in recording order.

    Raises:
        InputError: a record names a frame the recording lacks, or its views do not replay (the
            recording was made with another robot model or other floor and parallax parameters).
    """
    by_id = _anchored_frames(frames, anchors)
    model: FloorModel | None = None
    previous: Observation | None = None
    for rec in records:
        missing = [i for i in (*rec.floor_views, *rec.panorama, *rec.checks) if i not in by_id]
        if missing:
            msg = f"stop {rec.node} names frame {missing[0]!r}, which the recording lacks; the recording is cut short"
            raise InputError(msg)
        views = [by_id[i] for i in (*rec.floor_views, *rec.panorama)]
        calib = calibration or next((f.calibration for f in views if f.calibration is not None), None)
        if calib is None:
            msg = f"stop {rec.node}: its frames carry no camera calibration; pass --calib"
            raise InputError(msg)
        look = RecordedLook(views)
        hint = "process it with the robot profile and params it was recorded with"
        try:
            obs, model = observe(look, rec.odom, calib, model, params, body, previous, [by_id[i] for i in rec.checks])
        except InputError as err:
            raise InputError(f"stop {rec.node} does not replay: {err}; {hint}") from err
        taken = (tuple(f.frame_id for f in obs.floor_views), tuple(f.frame_id for f in obs.panorama))
        if taken != (rec.floor_views, rec.panorama) or look.left:
            msg = (f"stop {rec.node} does not replay: it took views {list(rec.floor_views)}, the replay "
                   f"{list(taken[0])}; {hint}")  # fmt: skip
            raise InputError(msg)
        replayed = ReplayedStop(rec, obs)
        previous = replayed.anchored
        yield replayed


def replay_graph(stops: Iterable[ReplayedStop], params: Params, body: RobotModel,
                 calibration: CameraCalibration | None = None) -> MapGraph:  # fmt: skip
    """The map the explorer made: each stop's panorama a node ([S08] II-C), re-anchored where it was,
    linked to the node it was driven from."""
    graph = MapGraph(builder="sequence")
    builder = SequenceBuilder(graph, params, calibration, body)
    for stop in stops:
        rec = stop.record
        builder.add(Stop(list(stop.observation.panorama)))
        node = len(graph.nodes) - 1
        here = graph.nodes[node].odom
        if rec.change != IDENTITY and here is not None:
            graph.nodes[node].odom = compose(rec.change, here)
        if rec.linked_from is not None and rec.linked_from != node:
            key = (min(rec.linked_from, node), max(rec.linked_from, node))
            if key not in graph.edges:
                builder.link(graph.nodes[rec.linked_from], graph.nodes[node], EdgeKind.ROUTE)
    return graph


__all__ = ["ReplayedStop", "replay_graph", "replay_stops"]
