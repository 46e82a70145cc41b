"""The stop: one stop's frames (and the carried floor model) to a stop observation ([S08] Fig. 3, II-A to II-C).

A stop is the unit of the pipeline. :func:`observe` looks at the floor views a stop needs, segments
them with the carried floor model ([S08] II-A), turns each into a polar plot at its own pan
(:func:`polar_from_mask` adds the pan, so every plot is in the robot frame), merges the plots and
scans them for frontiers ([S08] II-B), then looks at the zero-tilt panorama ([S08] II-C).

Frames come from a :data:`Look`: the robot's camera on a live run, or a recording's frames of the
same stop offline (:class:`RecordedLook`). The function is the same, so processing a recording gives
the stops the live run saw. With a previous stop, a view whose region beyond the floor boundary the
ground plane's parallax shows to be floor teaches the model that floor's colours
(:mod:`imgnav.perception.parallax`); the stop then looks all round as well (the new floor's extent is
unknown) and all its views are segmented again.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import InputError
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, FloorResult, segment_floor
from imgnav.perception.floor_model import learn_floor_region
from imgnav.perception.frontier import Frontier, detect_frontiers
from imgnav.perception.horizon import merge_polar, polar_from_mask
from imgnav.perception.parallax import GroundEvidence, ground_evidence, new_floor_region, usable_pair, view_turn_rad
from imgnav.robot import RobotModel
from imgnav.session import CameraCalibration, Frame, HeadAngles, Pose2D
from imgnav.session.polar import PolarRange

Look = Callable[[float, float], "Frame | None"]  # (pan, tilt) -> the frame taken there; None: none (offline)


@dataclass(frozen=True, slots=True)
class Observation:
    """What the robot saw at one stop.

    Attributes:
        odom: odometry pose at the stop.
        polar: merged d(theta) of the floor views, robot frame ([S08] II-B).
        frontiers: its frontiers, nearest the heading first.
        floor_views: the tilted frames (kept for evaluation; truth rides on them).
        panorama: the zero-tilt frames, the node's views ([S08] II-C).
        new_floor: the stop learned a floor of a new material from motion parallax.
        masks: each floor view's floor mask, in ``floor_views`` order.
        plots: each floor view's polar plot (robot frame), in ``floor_views`` order.
        results: each floor view's segmentation (confidence, blocked ahead), in ``floor_views`` order.
    """

    odom: Pose2D
    polar: PolarRange
    frontiers: tuple[Frontier, ...]
    floor_views: tuple[Frame, ...]
    panorama: tuple[Frame, ...]
    new_floor: bool = False
    masks: tuple[NDArray[np.bool_], ...] = ()
    plots: tuple[PolarRange, ...] = ()
    results: tuple[FloorResult, ...] = ()


def first_pans(body: RobotModel, first: bool) -> tuple[float, ...]:
    """The floor views' pans a stop looks at first: all round at a run's first stop, the front after."""
    return body.first_stop_pans_rad if first and body.first_stop_pans_rad else body.floor_pans_rad


def observe(look: Look, odom: Pose2D, calibration: CameraCalibration, model: FloorModel | None, params: Params,
            body: RobotModel, previous: Observation | None = None, checks: Sequence[Frame] = (),
            pans: tuple[float, ...] | None = None, panorama: bool = True
            ) -> tuple[Observation, FloorModel | None]:  # fmt: skip
    """One stop: floor views, their masks, plots and frontiers, then the panorama.

    Args:
        look: takes the frame at (pan, tilt); offline it serves the recording's frame, or None.
        odom: the odometry pose at the stop.
        calibration: the camera's, for frames that carry none.
        model: the floor model carried from the previous stop (None at the first).
        params: floor, parallax, horizon, frontier and explore (open-view frontiers) parameters.
        body: the robot model: camera height h, floor tilt and pans, panorama pans.
        previous: the observation of the stop before (None at the first).
        checks: the drive checks' views since then (:func:`imgnav.control.drive_check.check_drive`), partners
            for the parallax as well (with ``parallax.learn_from_checks``): a check looked straight along the
            drive from where it began, so its floor view and this stop's view ahead are a pure forward pair.
        pans: the floor views' pans (None: :func:`first_pans`); a recording of other pans gives its own.
        panorama: look at the panorama (``body.panorama_pans_rad``) as well.

    Returns:
        The observation and the floor model to carry to the next stop.
    """
    tilt = body.floor_tilt_rad
    pans = first_pans(body, previous is None) if pans is None else pans
    floor_views, pans = _looked(look, pans, tilt)
    if not floor_views:
        msg = f"no floor view at the robot model's floor tilt ({math.degrees(tilt):.1f} deg) among the stop's frames"
        raise InputError(msg)
    results, model = _segment(floor_views, model, params)
    learned = False
    evidence = (_evidence(floor_views, [r.mask for r in results], previous, checks, odom, params, body, calibration)
                if previous is not None and params.parallax.learn_new_floor else [])  # fmt: skip
    if model is not None and model.frames > 0 and any(evidence):
        taught = _learn_new_floor(floor_views, [r.mask for r in results], evidence, model, params)
        if taught is not None:  # a new floor: look all round (its extent is unknown), segment again
            more = tuple(pan for pan in body.first_stop_pans_rad if min(abs(pan - p) for p in pans) > 0.2)
            extra, more = _looked(look, more, tilt)
            floor_views, pans = floor_views + extra, (*pans, *more)
            results, model = _segment(floor_views, taught, params)
            learned = True
    masks = tuple(r.mask for r in results)
    plots = tuple(
        polar_from_mask(mask, frame.calibration or calibration, frame.head or HeadAngles(pan, tilt),
                        body.camera_height_m, params.horizon)
        for frame, mask, pan in zip(floor_views, masks, pans, strict=True)
    )  # fmt: skip
    polar = merge_polar(list(plots), params.horizon)
    frontiers = tuple(detect_frontiers(polar, params.frontier, 0.0, open_views=True))  # (what exploration drives to)
    views = _looked(look, body.panorama_pans_rad, 0.0)[0] if panorama else ()
    return Observation(odom, polar, frontiers, floor_views, views, learned, masks, plots, tuple(results)), model


def _looked(look: Look, pans: Sequence[float], tilt: float) -> tuple[tuple[Frame, ...], tuple[float, ...]]:
    """The frames ``look`` gives at ``pans`` (those it has), with their pans."""
    taken = [(frame, pan) for pan in pans if (frame := look(pan, tilt)) is not None]
    return tuple(f for f, _p in taken), tuple(p for _f, p in taken)


_SURE = 0.5  # a view segmented with less confidence (its seed's agreement with the model) is segmented again


def _segment(frames: Sequence[Frame], model: FloorModel | None,
             params: Params) -> tuple[list[FloorResult], FloorModel | None]:  # fmt: skip
    """Segment the views in turn, carrying the model; a view it found little floor in, again with the model all
    the stop's views adapted (the first view of a stop after a change of floor meets the model of the last)."""
    results = []
    for frame in frames:
        result = segment_floor(frame.image, model, params.floor)
        model = result.model
        results.append(result)
    for i, frame in enumerate(frames):
        if results[i].confidence < _SURE and model is not None and model.frames > 0:
            results[i] = replace(results[i], mask=segment_floor(frame.image, model, params.floor).mask)
    return results, model


def _evidence(frames: Sequence[Frame], masks: Sequence[NDArray[np.bool_]], previous: Observation,
              checks: Sequence[Frame], odom: Pose2D, params: Params, body: RobotModel,
              calibration: CameraCalibration) -> list[GroundEvidence | None]:  # fmt: skip
    """Each view's ground-plane parallax against the earlier view facing most alike among those far enough
    apart (the previous stop's, and the checks' at the floor tilt since; None: no usable pair)."""
    p = params.parallax
    partners = [(f, f.head, previous.odom) for f in previous.floor_views if f.head is not None]
    if p.learn_from_checks:
        tilt = body.floor_tilt_rad
        partners += [(f, f.head, f.odom) for f in checks
                     if f.head is not None and f.odom is not None and abs(f.head.tilt_rad - tilt) < 1e-6]  # fmt: skip
    out: list[GroundEvidence | None] = []
    for frame, mask in zip(frames, masks, strict=True):
        head, calib = frame.head, frame.calibration or calibration
        usable = [] if head is None else [(f, h, at) for f, h, at in partners if usable_pair(at, h, odom, head, p)]
        if head is None or not usable:
            out.append(None)
            continue
        partner, partner_head, at = min(usable, key=lambda fh: abs(view_turn_rad(fh[2], fh[1], odom, head)))
        out.append(ground_evidence(frame.image, partner.image, calib, head, partner_head, odom.relative_to(at),
                                   body.camera_height_m, mask, p))  # fmt: skip
    return out


def _learn_new_floor(frames: Sequence[Frame], masks: Sequence[NDArray[np.bool_]],
                     evidence: Sequence[GroundEvidence | None], model: FloorModel,
                     params: Params) -> FloorModel | None:  # fmt: skip
    """The model taught the first new-floor region the views' parallax shows, or None."""
    for frame, mask, seen in zip(frames, masks, evidence, strict=True):
        region = None if seen is None else new_floor_region(mask, seen, params.parallax)
        if region is not None:
            return learn_floor_region(model, frame.image, region, params.floor)
    return None


class RecordedLook:
    """A :data:`Look` over a recording's frames of one stop: the frame at the pan and tilt asked for.

    Each frame is served once: the live run looked in the order :func:`observe` asks, so the replay
    gets the frames the robot got. With ``by_angles`` False the frames are served in their order
    whatever is asked (a stop grouped from a recording without a stop log, its pans given to
    :func:`observe`).
    """

    def __init__(self, frames: Sequence[Frame], tolerance_rad: float = 1e-4, by_angles: bool = True) -> None:
        self._frames = list(frames)
        self._tolerance = tolerance_rad
        self._by_angles = by_angles

    def __call__(self, pan_rad: float, tilt_rad: float) -> Frame | None:
        if not self._by_angles:
            return self._frames.pop(0) if self._frames else None
        for i, frame in enumerate(self._frames):
            head = frame.head
            if head is not None and abs(head.pan_rad - pan_rad) < self._tolerance \
                    and abs(head.tilt_rad - tilt_rad) < self._tolerance:  # fmt: skip
                return self._frames.pop(i)
        return None

    @property
    def left(self) -> tuple[Frame, ...]:
        """The frames not asked for."""
        return tuple(self._frames)


def moved_observation(obs: Observation, change: Callable[[Frame], Frame], odom: Pose2D) -> Observation:
    """``obs`` re-anchored: its pose ``odom``, and each frame through ``change``."""
    return replace(obs, odom=odom, floor_views=tuple(change(f) for f in obs.floor_views),
                   panorama=tuple(change(f) for f in obs.panorama))  # fmt: skip


__all__ = ["Look", "Observation", "RecordedLook", "first_pans", "moved_observation", "observe"]
