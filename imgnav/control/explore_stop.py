"""One exploration stop: floor views to a merged polar plot and frontiers, then the panorama ([S08] Fig. 3)."""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from imgnav.control.robot import Robot
from imgnav.params import Params
from imgnav.perception.floor import FloorModel, segment_floor
from imgnav.perception.floor_model import learn_floor_region
from imgnav.perception.frontier import Frontier, detect_frontiers
from imgnav.perception.horizon import merge_polar, polar_from_mask
from imgnav.perception.parallax import GroundEvidence, ground_evidence, new_floor_region, usable_pair, view_turn_rad
from imgnav.session import CameraCalibration, Frame, HeadAngles, Pose2D
from imgnav.session.polar import PolarRange
from imgnav.sim.record import panorama_pans_rad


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
    """

    odom: Pose2D
    polar: PolarRange
    frontiers: tuple[Frontier, ...]
    floor_views: tuple[Frame, ...]
    panorama: tuple[Frame, ...]
    new_floor: bool = False


def observe(robot: Robot, model: FloorModel | None, params: Params, camera_height_m: float,
            previous: Observation | None = None, checks: Sequence[Frame] = ()
            ) -> tuple[Observation, FloorModel | None]:  # fmt: skip
    """Capture and process one stop: floor views, then the panorama.

    Each floor view is segmented with the carried floor model ([S08] II-A) and turned into a polar
    plot at its own pan (:func:`polar_from_mask` adds the pan, so every plot is in the robot frame);
    the plots are merged and scanned for frontiers ([S08] II-B). The first stop of a run
    (``previous`` None) looks all round (``capture.first_stop_pans_rad``), later ones at
    ``capture.floor_pans_rad``. With ``previous``, a view whose region beyond the floor boundary
    the ground plane's parallax against the previous stop's views shows to be floor teaches the
    model that floor's colours (:mod:`imgnav.perception.parallax`); the stop then looks all round
    as well (the new floor's extent is unknown) and all its views are segmented again.

    Args:
        robot: the robot, standing still.
        model: the floor model carried from the previous stop (None at the first).
        params: capture, floor, parallax, horizon and frontier parameters.
        camera_height_m: h, the camera centre above the floor, metres.
        previous: the observation of the stop before (None at the first).
        checks: the drive checks' views since then (:func:`imgnav.control.drive_check.check_drive`), partners
            for the parallax as well (with ``parallax.learn_from_checks``): a check looked straight along the
            drive from where it began, so its floor view and this stop's view ahead are a pure forward pair.

    Returns:
        The observation and the floor model to carry to the next stop.
    """
    cap = params.capture
    odom = robot.odometry()
    first = previous is None and bool(cap.first_stop_pans_rad)
    pans: tuple[float, ...] = cap.first_stop_pans_rad if first else cap.floor_pans_rad
    floor_views = tuple(robot.capture(pan, cap.floor_tilt_rad) for pan in pans)
    masks, model = _segment(floor_views, model, params)
    learned = False
    evidence = (_evidence(floor_views, masks, previous, checks, odom, params, camera_height_m, robot.calibration)
                if previous is not None and params.parallax.learn_new_floor else [])  # fmt: skip
    if model is not None and model.frames > 0 and any(evidence):
        taught = _learn_new_floor(floor_views, masks, evidence, model, params)
        if taught is not None:  # a new floor: segment again, and look all round (its extent is unknown)
            more = tuple(pan for pan in cap.first_stop_pans_rad if min(abs(pan - p) for p in pans) > 0.2)
            pans = (*pans, *more)
            floor_views = floor_views + tuple(robot.capture(pan, cap.floor_tilt_rad) for pan in more)
            masks, model = _segment(floor_views, taught, params)
            learned = True
    calibs = [frame.calibration or robot.calibration for frame in floor_views]
    plots = [
        polar_from_mask(mask, calib, HeadAngles(pan, cap.floor_tilt_rad), camera_height_m, params.horizon)
        for calib, mask, pan in zip(calibs, masks, pans, strict=True)
    ]
    polar = merge_polar(plots, params.horizon)
    frontiers = tuple(detect_frontiers(polar, params.frontier, 0.0, params.explore.open_view_frontiers))
    panorama = tuple(robot.capture(pan, 0.0) for pan in panorama_pans_rad(cap.panorama_pans))
    return Observation(odom, polar, frontiers, floor_views, panorama, learned), model


_SURE = 0.5  # a view segmented with less confidence (its seed's agreement with the model) is segmented again


def _segment(frames: Sequence[Frame], model: FloorModel | None,
             params: Params) -> tuple[list[NDArray[np.bool_]], FloorModel | None]:  # fmt: skip
    """Segment the views in turn, carrying the model; a view it found little floor in, again with the model all
    the stop's views adapted (the first view of a stop after a change of floor meets the model of the last)."""
    masks, sure = [], []
    for frame in frames:
        result = segment_floor(frame.image, model, params.floor)
        model = result.model
        masks.append(result.mask)
        sure.append(result.confidence >= _SURE)
    for i, frame in enumerate(frames):
        if not sure[i] and model is not None and model.frames > 0:
            masks[i] = segment_floor(frame.image, model, params.floor).mask
    return masks, model


def _evidence(frames: Sequence[Frame], masks: Sequence[NDArray[np.bool_]], previous: Observation,
              checks: Sequence[Frame], odom: Pose2D, params: Params, camera_height_m: float,
              calibration: CameraCalibration) -> list[GroundEvidence | None]:  # fmt: skip
    """Each view's ground-plane parallax against the earlier view facing most alike among those far enough
    apart (the previous stop's, and the checks' at the floor tilt since; None: no usable pair)."""
    p = params.parallax
    partners = [(f, f.head, previous.odom) for f in previous.floor_views if f.head is not None]
    if p.learn_from_checks:
        tilt = params.capture.floor_tilt_rad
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
                                   camera_height_m, mask, p))  # fmt: skip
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


__all__ = ["Observation", "observe"]
