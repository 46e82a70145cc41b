"""Perception tools: ``segment`` (floor masks) and ``horizons`` (polar plots and frontiers).

Inputs are image files, folders and MCAP sessions; a bad input is reported and skipped, the
others are still processed. The floor model adapts frame to frame within a session or folder.
Many inputs as a batch, one job each: ``imgnav.api.perception_batch``.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from imgnav.adapters.frame_sources import InputFailure, SourcedFrame, iter_inputs
from imgnav.adapters.image_files import write_image
from imgnav.adapters.mcap import ImageFormat, SessionWriter, TopicSelection
from imgnav.api.batch_runner import JobRow
from imgnav.api.replay import RecordedRun, recorded_run
from imgnav.errors import ExitCode, ImgnavError
from imgnav.graph.stops import grouped
from imgnav.params import Params
from imgnav.perception.floor import FloorMethod, FloorModel, FloorResult, segment_floor
from imgnav.perception.frontier import Frontier
from imgnav.perception.overlay import overlay_floor
from imgnav.perception.polar_plot import draw_polar
from imgnav.perception.stop import Observation, RecordedLook, observe
from imgnav.robot import RobotModel
from imgnav.session import CameraCalibration, Frame, HeadAngles, PolarRange, Pose2D

OnFrame = Callable[[str], None]  # called with each frame id as it is done


@dataclass(frozen=True, slots=True)
class SegmentOptions:
    """How ``segment`` runs."""

    method: FloorMethod = FloorMethod.LEARNED
    params: Params = field(default_factory=Params)
    independent: bool = False  # start a fresh floor model for every frame (unrelated photos)
    floor_views_only: bool = False  # in sessions, only frames whose head is tilted down
    selection: TopicSelection | None = None
    results_mcap: Path | None = None  # also write the results into this MCAP
    # learned method, sessions (eval segment): learn the floor the robot drove over (floor_adapt.py),
    # with the robot's camera height and width
    adapt: bool = False
    robot: RobotModel = field(default_factory=RobotModel)


@dataclass(frozen=True, slots=True)
class FrameSegmentation:
    """One frame's result."""

    frame_id: str
    source: str
    width: int
    height: int
    floor_fraction: float
    confidence: float
    blocked: bool
    mask: Path
    overlay: Path


@dataclass(frozen=True, slots=True)
class SegmentReport:
    output: Path
    frames: tuple[FrameSegmentation, ...]
    failures: tuple[InputFailure, ...]
    method: str = ""
    params: Params | None = None  # the resolved parameters, recorded with every result
    jobs: tuple[JobRow, ...] = ()  # one per input, from segment_batch
    exit_code: ExitCode = ExitCode.OK


def _is_floor_view(frame: Frame) -> bool:
    return frame.head is None or frame.head.tilt_rad > math.radians(1.0)


class _Models:
    """Floor models carried per input (a session or a folder is one sequence)."""

    def __init__(self, independent: bool) -> None:
        self._independent = independent
        self._source = ""
        self._model: FloorModel | None = None

    def segment(self, item: SourcedFrame, options: SegmentOptions) -> FloorResult:
        if self._independent or item.source != self._source:
            self._model, self._source = None, item.source
        result = segment_floor(item.frame.image, self._model, options.params.floor, options.method)
        self._model = result.model
        return result


def _frames(inputs: list[Path], options: SegmentOptions, calib: CameraCalibration | None,
            failures: list[InputFailure]) -> Iterator[SourcedFrame]:  # fmt: skip
    for item in iter_inputs(inputs, options.selection, calib):
        if isinstance(item, InputFailure):
            failures.append(item)
        elif not options.floor_views_only or _is_floor_view(item.frame):
            yield item


def segment_inputs(inputs: list[Path], output: Path, options: SegmentOptions | None = None,
                   on_frame: OnFrame | None = None) -> SegmentReport:  # fmt: skip
    """Segment the floor in every frame; write OUT/masks/FRAME.png and OUT/overlays/FRAME.jpg."""
    opts = options or SegmentOptions()
    failures: list[InputFailure] = []
    done: list[FrameSegmentation] = []
    models = _Models(opts.independent)
    writer = SessionWriter(opts.results_mcap, ImageFormat.JPEG, 90) if opts.results_mcap else None
    try:
        for item in _frames(inputs, opts, None, failures):
            frame = item.frame
            try:
                result = models.segment(item, opts)
            except ImgnavError as err:
                where = f"{item.source} [{frame.frame_id}]"
                failures.append(InputFailure(where, f"{where}: {err}"))
                continue
            done.append(_write_segmentation(output, item, result))
            if writer is not None:
                writer.write_frame(frame)
                writer.write_floor_mask(frame.stamp_ns, result.mask)
            if on_frame is not None:
                on_frame(frame.frame_id)
    finally:
        if writer is not None:
            writer.close()
    return SegmentReport(Path(output), tuple(done), tuple(failures), str(opts.method), opts.params)


def _write_segmentation(output: Path, item: SourcedFrame, result: FloorResult) -> FrameSegmentation:
    frame = item.frame
    h, w = result.mask.shape
    mask_path = write_image(Path(output) / "masks" / f"{frame.frame_id}.png", result.mask.astype(np.uint8) * 255)
    picture = overlay_floor(frame.image, result.mask, result.blocked, frame.frame_id)
    overlay_path = write_image(Path(output) / "overlays" / f"{frame.frame_id}.jpg", picture)
    fraction = float(np.count_nonzero(result.mask)) / float(h * w)
    return FrameSegmentation(frame.frame_id, item.source, w, h, fraction, result.confidence, result.blocked,
                             mask_path, overlay_path)  # fmt: skip


@dataclass(frozen=True, slots=True)
class StopHorizon:
    """The merged polar plot of one stop's floor views and its frontiers."""

    stop: int
    source: str
    frame_ids: tuple[str, ...]
    polar: PolarRange
    frontiers: tuple[Frontier, ...]
    picture: Path


@dataclass(frozen=True, slots=True)
class HorizonReport:
    output: Path
    stops: tuple[StopHorizon, ...]
    failures: tuple[InputFailure, ...]
    params: Params | None = None  # the resolved parameters, recorded with every result
    jobs: tuple[JobRow, ...] = ()  # one per input, from horizons_batch
    exit_code: ExitCode = ExitCode.OK


@dataclass(frozen=True, slots=True)
class SessionStop:
    """One stop of an input through the stop pipeline (:func:`imgnav.perception.stop.observe`)."""

    source: str
    observation: Observation


def _grouped(items: Iterator[SourcedFrame]) -> Iterator[list[SourcedFrame]]:
    """The floor views grouped into stops by the one stop rule (:class:`imgnav.graph.stops.StopGrouper`)."""
    yield from grouped(items, lambda item: item.frame, lambda item: item.source)


@dataclass(frozen=True, slots=True)
class HorizonOptions:
    """How ``horizons`` runs: segmentation options plus the robot and, for images, a calibration."""

    robot: RobotModel = field(default_factory=RobotModel)
    calibration: CameraCalibration | None = None
    segment: SegmentOptions = field(default_factory=lambda: SegmentOptions(floor_views_only=True))


def session_stops(inputs: list[Path], opts: HorizonOptions, failures: list[InputFailure],
                  on_frame: OnFrame | None) -> Iterator[SessionStop]:  # fmt: skip
    """Each stop of the inputs (floor views grouped by odometry) through the stop pipeline, the floor model
    carried from stop to stop within an input as the robot carries it (``independent``: none carried).

    A recording without a stop log does not say which views the robot paired, so each stop is observed
    on its own (no previous stop: the parallax's new-floor learning, which needs the robot's pairing and
    costs most of a stop's time, is left to the robot's own run and to its replay, ``imgnav.api.replay``).
    """
    params = opts.segment.params
    params = replace(params, floor=replace(params.floor, method=opts.segment.method))
    model: FloorModel | None = None
    source = ""
    uncalibrated: set[str] = set()
    for group in _grouped(_frames(inputs, opts.segment, opts.calibration, failures)):
        first = group[0]
        calib = first.frame.calibration or opts.calibration
        if calib is None:
            if first.source not in uncalibrated:
                uncalibrated.add(first.source)
                msg = f"{first.source}: no camera calibration; pass --calib with a camera_info or OpenCV YAML"
                failures.append(InputFailure(first.source, msg))
            continue
        if first.source != source or opts.segment.independent:
            model, source = None, first.source
        level = HeadAngles(0.0, opts.robot.floor_tilt_rad)  # a photo without head angles: the robot's floor view
        frames = [item.frame if item.frame.head is not None else replace(item.frame, head=level) for item in group]
        pans = tuple(f.head.pan_rad if f.head is not None else 0.0 for f in frames)
        odom = first.frame.odom
        try:
            obs, model = observe(RecordedLook(frames, by_angles=False), odom or Pose2D(0.0, 0.0, 0.0), calib, model,
                                 params, opts.robot, None, (), pans, panorama=False)
        except ImgnavError as err:
            where = f"{first.source} [{first.frame.frame_id}]"
            failures.append(InputFailure(where, f"{where}: {err}"))
            continue
        if on_frame is not None:
            for frame in frames:
                on_frame(frame.frame_id)
        yield SessionStop(first.source, obs)


def horizons_inputs(inputs: list[Path], output: Path, options: HorizonOptions | None = None,
                    on_frame: OnFrame | None = None) -> HorizonReport:  # fmt: skip
    """Polar plot d(theta) and frontiers per stop ([S08] II-B); OUT/polar/STOP.png for each."""
    opts = options or HorizonOptions()
    failures: list[InputFailure] = []
    stops: list[StopHorizon] = []
    results = opts.segment.results_mcap
    writer = SessionWriter(results, ImageFormat.JPEG, 90) if results is not None else None
    try:
        plain = []
        for path in inputs:
            run = _recorded(path, failures)
            if run is None:
                plain.append(path)
                continue
            for replayed in run.stops:  # an exploration's recording: the stops its robot made
                stops.append(_horizon(output, len(stops), SessionStop(str(path), replayed.observation), writer))
        for stop in session_stops(plain, opts, failures, on_frame):
            stops.append(_horizon(output, len(stops), stop, writer))
    finally:
        if writer is not None:
            writer.close()
    return HorizonReport(Path(output), tuple(stops), tuple(failures), opts.segment.params)


def _recorded(path: Path, failures: list[InputFailure]) -> RecordedRun | None:
    """An exploration's recording replayed (None: not one, or it failed: the failure is listed)."""
    try:
        return recorded_run(path) if path.is_file() else None
    except ImgnavError as err:
        failures.append(InputFailure(str(path), str(err)))
        return None


def _horizon(output: Path, index: int, stop: SessionStop, writer: SessionWriter | None) -> StopHorizon:
    obs = stop.observation
    picture = write_image(Path(output) / "polar" / f"{index:04d}.png", draw_polar(obs.polar, list(obs.frontiers)))
    if writer is not None:
        _write_stop(writer, obs)
    return StopHorizon(index, stop.source, tuple(f.frame_id for f in obs.floor_views), obs.polar, obs.frontiers,
                       picture)  # fmt: skip


def _write_stop(writer: SessionWriter, obs: Observation) -> None:
    polar, frontiers = obs.polar, obs.frontiers
    for frame, mask in zip(obs.floor_views, obs.masks, strict=True):
        writer.write_frame(frame)
        writer.write_floor_mask(frame.stamp_ns, mask)
    t = obs.floor_views[-1].stamp_ns
    writer.write_polar(t, polar)
    writer.write_frontiers(t, [(f.bearing_rad, f.distance_m) for f in frontiers])
