"""Report sections of a run (summary, floor overlays, polar plots, world map, scores) and of an output folder."""

from __future__ import annotations

import heapq
import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.image_files import IMAGE_SUFFIXES, read_image
from imgnav.adapters.mcap import McapSession, open_session
from imgnav.adapters.world_files import load_world
from imgnav.api.evaluate import eval_horizons_session
from imgnav.api.perception import HorizonOptions, SegmentOptions, session_stops
from imgnav.api.report_model import (
    EvenSample,
    OnStep,
    Picture,
    ReportOptions,
    Section,
    SectionKind,
    Table,
    evenly,
    safe_name,
)
from imgnav.errors import ImgnavError
from imgnav.evaluation.masks import MaskScore, score_mask, summarise_masks
from imgnav.evaluation.ranges import range_errors, restricted_to
from imgnav.perception.frontier import Frontier
from imgnav.perception.horizon import merge_polar
from imgnav.perception.overlay import overlay_floor
from imgnav.perception.polar_plot import draw_polar
from imgnav.perception.stop import Observation
from imgnav.session import Frame, SessionInfo
from imgnav.session.calibration import CameraCalibration
from imgnav.sim.topdown import MapLayers, draw_map

U8 = NDArray[np.uint8]
TRUTH_EDGE_BGR = (0, 255, 255)  # the true floor boundary, yellow, as ``eval segment --worst`` draws it


def _yes(flag: bool) -> str:
    return "yes" if flag else "no"


def _calibration_text(calib: CameraCalibration | None) -> str:
    if calib is None:
        return "none"
    return (f"{calib.width_px}x{calib.height_px}, fx {calib.fx:.1f}, fy {calib.fy:.1f}, "
            f"cx {calib.cx:.1f}, cy {calib.cy:.1f}, {calib.distortion_model}")  # fmt: skip


def summary_section(info: SessionInfo, frames: int, calib: CameraCalibration | None) -> Section:
    """``session info`` as a section: file, duration, images, calibration, topics, damage."""
    size = f"{info.image_size[0]}x{info.image_size[1]}" if info.image_size else "-"
    head = (("file", info.path), ("profile", info.profile or "-"), ("duration", f"{info.duration_s:.1f} s"),
            ("messages", str(info.message_count)), ("frames", str(frames)),
            ("images", f"{info.image_topic or '-'} {size} {info.image_encoding or ''}".strip()),
            ("calibration", _calibration_text(calib) if info.has_calibration else "no"),
            ("odometry", _yes(info.has_odometry)), ("head angles", _yes(info.has_head_angles)),
            ("ground truth", _yes(info.has_ground_truth)),
            ("damage", info.damage.describe() if info.damage is not None else "none"))  # fmt: skip
    topics = tuple((t.topic, t.message_type, t.message_encoding, str(t.count), f"{t.rate_hz:.2f} Hz")
                   for t in info.topics)  # fmt: skip
    name = Path(info.path).name
    return Section(SectionKind.SUMMARY, name, f"{frames} frames, {info.duration_s:.1f} s, {len(info.topics)} topics",
                   tables=(Table(("quantity", "value"), head), Table(("topic", "type", "encoding", "count", "rate"),
                                                                      topics, "topics")))  # fmt: skip


class _Worst:
    """The ``count`` items of highest badness, with their pictures (ties: the earlier one)."""

    def __init__(self, count: int) -> None:
        self.count, self._added = count, 0
        self._heap: list[tuple[float, int, Picture]] = []

    def admits(self, badness: float) -> bool:
        return self.count > 0 and (len(self._heap) < self.count or badness > self._heap[0][0])

    def add(self, badness: float, picture: Picture) -> None:
        self._added += 1
        entry = (badness, -self._added, picture)  # equal badness: the later one goes first
        if len(self._heap) < self.count:
            heapq.heappush(self._heap, entry)
        else:
            heapq.heapreplace(self._heap, entry)

    def pictures(self) -> tuple[Picture, ...]:
        return tuple(p for _b, _k, p in sorted(self._heap, key=lambda e: -e[0]))


@dataclass
class _RunPass:
    """What one pass of segmentation and horizons over a run collected."""

    overlays: EvenSample[Picture]
    polars: EvenSample[Picture]
    worst_frames: _Worst
    worst_stops: _Worst
    scores: list[MaskScore] = field(default_factory=list)
    stops: int = 0
    frontiers: int = 0
    calibration: CameraCalibration | None = None
    blocked: int = 0


def _worst_overlay(frame: Frame, mask: NDArray[np.bool_], truth: NDArray[np.bool_], score: MaskScore,
                   stem: str) -> Picture:  # fmt: skip
    picture = overlay_floor(frame.image, mask, label=f"{frame.frame_id} IoU {score.iou:.2f}")
    picture[truth ^ np.roll(truth, 1, axis=0)] = TRUTH_EDGE_BGR
    return Picture(safe_name(f"{stem}-worst-floor-{frame.frame_id}"), picture,
                   f"{frame.frame_id}: IoU {score.iou:.2f} (yellow: true floor boundary)")  # fmt: skip


def _tap(obs: Observation, state: _RunPass, stem: str) -> None:
    """Score and picture each floor view of a stop."""
    for frame, result in zip(obs.floor_views, obs.results, strict=True):
        state.calibration = state.calibration or frame.calibration
        state.blocked += result.blocked
        if state.overlays.wants():
            picture = overlay_floor(frame.image, result.mask, result.blocked, frame.frame_id)
            state.overlays.add(Picture(safe_name(f"{stem}-floor-{frame.frame_id}"), picture,
                                       f"{frame.frame_id}: confidence {result.confidence:.2f}"))  # fmt: skip
        else:
            state.overlays.add(None)
        truth = frame.truth.floor_mask if frame.truth is not None else None
        if truth is not None:
            score = score_mask(result.mask, truth, frame.frame_id)
            state.scores.append(score)
            if state.worst_frames.admits(1.0 - score.iou):
                state.worst_frames.add(1.0 - score.iou, _worst_overlay(frame, result.mask, truth, score, stem))


def _frontier_text(frontiers: tuple[Frontier, ...]) -> str:
    return ", ".join(f"{math.degrees(f.bearing_rad):+.0f} deg at {f.distance_m:.2f} m" for f in frontiers) or "none"


def _run_pass(path: Path, opts: ReportOptions, failures: list[InputFailure]) -> _RunPass:
    """One pass over the run's floor views: overlays, polar plots, frontiers, per-frame and per-stop scores."""
    params = opts.params
    state = _RunPass(EvenSample(opts.overlays), EvenSample(opts.polar_plots), _Worst(opts.worst), _Worst(opts.worst))
    options = HorizonOptions(segment=SegmentOptions(params=params, floor_views_only=True))
    stem = safe_name(path.stem)
    for stop in session_stops([path], options, failures, None):
        obs = stop.observation
        _tap(obs, state, stem)
        polar, frontiers = obs.polar, obs.frontiers
        state.stops += 1
        state.frontiers += len(frontiers)
        index = state.stops - 1
        if state.polars.wants():
            ids = ", ".join(f.frame_id for f in obs.floor_views)
            caption = f"stop {index:04d} ({ids}): {_frontier_text(frontiers)}"
            state.polars.add(Picture(f"{stem}-polar-{index:04d}", draw_polar(polar, frontiers), caption))
        else:
            state.polars.add(None)
        truths = [f.truth.ranges for f in obs.floor_views if f.truth is not None and f.truth.ranges is not None]
        if truths and len(truths) == len(obs.floor_views):
            truth = merge_polar(truths, params.horizon)
            errors = range_errors(restricted_to(polar, truth), truth).absolute_m
            error = float(np.median(errors)) if errors.size else 0.0
            if state.worst_stops.admits(error):
                picture = draw_polar(polar, frontiers, truth=truth)
                state.worst_stops.add(error, Picture(f"{stem}-worst-polar-{index:04d}", picture,
                                                     f"stop {index:04d}: median |range error| {error:.3f} m "
                                                     "(grey: true ranges)"))  # fmt: skip
    return state


def _floor_sections(path: Path, state: _RunPass, frames: int) -> list[Section]:
    name = path.name
    views = state.overlays.seen
    floor = Section(SectionKind.FLOOR, name, f"{views} floor views, {state.blocked} blocked ahead",
                    (f"{len(state.overlays.items())} of {views} floor views (tilted down) of {frames} frames, "
                     "as 'imgnav segment' draws them: floor tinted green, its boundary red.",),
                    pictures=state.overlays.items())  # fmt: skip
    polar = Section(SectionKind.POLAR, name, f"{state.stops} stops, {state.frontiers} frontiers",
                    (f"{len(state.polars.items())} of {state.stops} stops, as 'imgnav horizons' draws them: "
                     "d(theta) of the merged floor views, frontiers as numbered crosses.",),
                    pictures=state.polars.items())  # fmt: skip
    return [floor, polar]


def _world_section(session: McapSession, path: Path) -> list[Section]:
    """The simulated world from above with the run's true (blue) and odometry (red) paths, as ``sim map``."""
    world_name = session.metadata.get("imgnav", {}).get("world")
    if not world_name:
        return []
    try:
        world = load_world(world_name)
    except ImgnavError:
        return []  # a world file that is not here any more: the map is optional
    truth, odom = session.trajectories()
    picture = draw_map(world, MapLayers(truth=truth, odometry=odom, robot=truth[-1] if truth else None))
    caption = f"world '{world_name}': true path blue, odometry red"
    return [Section(SectionKind.MAP, f"{path.name} in the simulated world", f"world {world_name}",
                    pictures=(Picture(f"{safe_name(path.stem)}-world", picture, caption),))]  # fmt: skip


def _evaluation_section(path: Path, state: _RunPass, opts: ReportOptions) -> list[Section]:
    if not state.scores:
        return []
    s = summarise_masks(state.scores)
    rows = [("segment", "frames", str(s.frames)), ("segment", "mean IoU", f"{s.mean_iou:.3f}"),
            ("segment", "mean precision", f"{s.mean_precision:.3f}"),
            ("segment", "mean recall", f"{s.mean_recall:.3f}")]  # fmt: skip
    notes = []
    try:
        h = eval_horizons_session(path, HorizonOptions(segment=SegmentOptions(params=opts.params,
                                                                              floor_views_only=True)))  # fmt: skip
        rows += [("horizons", "stops", str(h.stops)),
                 ("horizons", "median |range error|", f"{h.median_abs_error_m:.3f} m"),
                 ("horizons", f"median relative error within {h.near_m:.0f} m", f"{h.median_rel_error_near:.1%}"),
                 ("horizons", "frontier precision", f"{h.frontier_precision:.2f}"),
                 ("horizons", "frontier recall", f"{h.frontier_recall:.2f}"),
                 ("horizons", "frontiers found / true",
                  f"{h.frontiers_predicted} / {h.frontiers_expected}")]  # fmt: skip
    except ImgnavError as err:
        notes.append(f"horizons not scored: {err}")
    notes.append(f"worst {opts.worst} floor views by IoU and worst {opts.worst} stops by median range error below.")
    return [Section(SectionKind.EVALUATION, f"{path.name}: segment and horizons",
                    f"mean IoU {s.mean_iou:.3f}", tuple(notes), (Table(("stage", "score", "value"), tuple(rows),
                                                                  "as 'imgnav eval segment' and 'eval horizons'"),),
                    state.worst_frames.pictures() + state.worst_stops.pictures())]  # fmt: skip


def run_sections(path: Path, opts: ReportOptions, failures: list[InputFailure], step: OnStep) -> list[Section]:
    """Summary, floor overlays, polar plots, world map and scores of one run.

    A damaged run gets its summary (with the damage) and one failure; nothing else is read from it.
    """
    step(f"{path.name}: summary")
    session = open_session(path)
    info = session.info()
    if info.damage is not None:
        failures.append(InputFailure(str(path), f"{path.name} is damaged ({info.damage.describe()}); run "
                                     f"'imgnav session recover {path} -o FIXED.mcap'"))  # fmt: skip
        return [summary_section(info, len(session), None)]
    step(f"{path.name}: floor and horizons")
    state = _run_pass(path, opts, failures)
    sections = [summary_section(info, len(session), state.calibration), *_floor_sections(path, state, len(session))]
    sections += _world_section(session, path)
    if opts.evaluate and state.scores:
        step(f"{path.name}: scores")
        sections += _evaluation_section(path, state, opts)
    return sections


def folder_sections(folder: Path, opts: ReportOptions, exclude: Path | None, step: OnStep) -> list[Section]:
    """The pictures an imgnav command wrote into ``folder`` and its sub-folders (a few of each)."""
    step(f"{folder.name}: pictures")
    skip = exclude.resolve() if exclude is not None else None
    groups: dict[str, list[Path]] = {}
    for path in sorted(folder.rglob("*")):
        parts = path.relative_to(folder).parts
        if not path.is_file() or path.suffix.lower() not in IMAGE_SUFFIXES or "masks" in parts[:-1]:
            continue
        if any(part.startswith(".") for part in parts):  # hidden, e.g. a report being written
            continue
        if skip is not None and skip in path.resolve().parents:
            continue
        groups.setdefault(str(path.parent.relative_to(folder)), []).append(path)
    rows, pictures = [], []
    for sub, paths in groups.items():
        shown = evenly(paths, opts.overlays)
        rows.append((sub, str(len(paths)), str(len(shown))))
        for p in shown:
            stem = safe_name(f"{folder.name}-{sub}-{p.stem}")
            pictures.append(Picture(stem, read_image(p).image, str(p.relative_to(folder))))
    notes = () if groups else (f"{folder} holds no pictures.",)
    return [Section(SectionKind.PICTURES, str(folder), f"{sum(len(p) for p in groups.values())} pictures", notes,
                    (Table(("folder", "pictures", "shown"), tuple(rows)),) if rows else (), tuple(pictures))]
