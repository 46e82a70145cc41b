"""Adaptation on the robot: the floor it drove over, projected back into its earlier floor views.

The network's floor is the same in every session; a session's own floor is not. The robot's
driving labels it for free: every pixel of an earlier floor view whose floor point the robot's
body later swept over was floor. Those pixels' colours, against the colours the network is
sure are not floor, give a per-session colour model conditioned on the network's output
(:class:`~imgnav.perception.floor_model.DrivenColours`, carried in ``FloorModel.driven``). The
learned method adds its log-likelihood ratio, times ``FloorParams.adapt_weight`` and clipped to
+-3, to the network's logit: with weight 1 that is the naive-Bayes posterior of two independent
cues, so where the network is confident a colour cannot overturn it, and where it hesitates the
session's own floor decides.

The stages are pure: :func:`keep_view` turns a segmented floor view into the floor points its
pixels see, :func:`learn_from_drive` learns from the views a driven segment swept over. A
session loop (``imgnav.api.evaluate``; ``drive`` later) calls them in capture order, so a frame
is only ever helped by driving that happened before it.

Geometry: the floor point of each pixel comes from
:func:`imgnav.perception.horizon.floor_points_from_pixels` ([S08] II-B), in the robot frame at
capture; poses are odometry ``T_odom_robot``.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.params import FloorParams
from imgnav.perception.floor_model import DrivenColours
from imgnav.perception.histogram import blend_histograms, histogram_from_bins, hsv_bins_from_image, n_bins
from imgnav.perception.horizon import floor_points_from_pixels
from imgnav.session import CameraCalibration, HeadAngles, Pose2D

LLR_CLIP = 3.0  # |log-likelihood ratio| cap: colour alone never counts for more than a factor e^3
GRID_WH = (80, 60)  # views are kept at this size (pixels): labels need no finer grid
SURE_NOT_FLOOR = 0.1  # network probability below which a pixel is background for the colour model


@dataclass(frozen=True, slots=True, eq=False)
class KeptView:
    """A floor view kept for adaptation, at GRID_WH.

    Attributes:
        image: (h, w, 3) uint8 BGR.
        probability: (h, w) float32 network floor probability.
        points: (h*w, 2) float64 odometry-frame floor point of each pixel (NaN at or above the horizon).
    """

    image: NDArray[np.uint8]
    probability: NDArray[np.float32]
    points: NDArray[np.float64]


def keep_view(image_bgr: NDArray[np.uint8], probability: NDArray[np.float32], calib: CameraCalibration,
              head: HeadAngles, camera_height_m: float, odom: Pose2D) -> KeptView:  # fmt: skip
    """The view shrunk to GRID_WH with the odometry-frame floor point of each of its pixels.

    Args:
        image_bgr: (H, W, 3) uint8 view, the size ``calib`` describes.
        probability: (H, W) float32 network floor probability of it.
        calib: its intrinsics.
        head: pan and tilt at capture, radians.
        camera_height_m: h, metres.
        odom: odometry pose at capture.
    """
    w, h = GRID_WH
    image = np.asarray(cv2.resize(image_bgr, (w, h), interpolation=cv2.INTER_AREA), dtype=np.uint8)
    prob = np.asarray(cv2.resize(probability, (w, h), interpolation=cv2.INTER_AREA), dtype=np.float32)
    ys, xs = np.mgrid[0:h, 0:w].astype(np.float64)
    sx, sy = calib.width_px / w, calib.height_px / h  # grid pixel centres in the full image
    xy = np.stack([(xs.ravel() + 0.5) * sx - 0.5, (ys.ravel() + 0.5) * sy - 0.5], axis=1)
    ranges, bearings = floor_points_from_pixels(xy, calib, head, camera_height_m)
    seen = np.isfinite(ranges)
    r = np.where(seen, ranges, np.nan)
    c, s = math.cos(odom.yaw_rad), math.sin(odom.yaw_rad)
    fx, fy = r * np.cos(bearings), r * np.sin(bearings)
    points = np.stack([odom.x_m + c * fx - s * fy, odom.y_m + s * fx + c * fy], axis=1)
    return KeptView(image, prob, points)


def swept_pixels(view: KeptView, start: Pose2D, end: Pose2D, half_width_m: float) -> NDArray[np.bool_]:
    """(h, w) bool: the view's pixels whose floor point lies within ``half_width_m`` of the segment start-end."""
    ax, ay, bx, by = start.x_m, start.y_m, end.x_m, end.y_m
    px, py = view.points[:, 0], view.points[:, 1]
    length2 = (bx - ax) ** 2 + (by - ay) ** 2
    with np.errstate(invalid="ignore"):
        t = np.clip(((px - ax) * (bx - ax) + (py - ay) * (by - ay)) / max(length2, 1e-12), 0.0, 1.0)
        near = np.hypot(px - (ax + t * (bx - ax)), py - (ay + t * (by - ay))) <= half_width_m
    out: NDArray[np.bool_] = near.reshape(view.probability.shape)  # NaN (unseen) compares False
    return out


def learn_driven(colours: DrivenColours | None, view: KeptView, driven: NDArray[np.bool_],
                 params: FloorParams) -> DrivenColours | None:  # fmt: skip
    """``colours`` with one view's driven-over pixels learned as floor, its sure non-floor as background.

    Returns ``colours`` unchanged when no pixel of the view was driven over.
    """
    if not driven.any():
        return colours
    size = n_bins(params)
    bins = hsv_bins_from_image(view.image, params)
    floor = histogram_from_bins(bins[driven], size)
    sure_not = (view.probability < SURE_NOT_FLOOR) & ~driven
    background = histogram_from_bins(bins[sure_not], size) if sure_not.any() else np.full(size, 1.0 / size)
    count = int(driven.sum())
    if colours is None:
        return DrivenColours(floor, background, count)
    return DrivenColours(blend_histograms(colours.floor_hist, floor, params.adapt_rate),
                         blend_histograms(colours.background_hist, background, params.adapt_rate),
                         colours.pixels + count)  # fmt: skip


def learn_from_drive(colours: DrivenColours | None, views: Sequence[KeptView], start: Pose2D, end: Pose2D,
                     half_width_m: float, params: FloorParams) -> DrivenColours | None:  # fmt: skip
    """``colours`` updated with every kept view's pixels that the drive from ``start`` to ``end`` swept over."""
    if math.hypot(end.x_m - start.x_m, end.y_m - start.y_m) < 1e-6:
        return colours  # turning on the spot sweeps no new floor worth a label
    for view in views:
        colours = learn_driven(colours, view, swept_pixels(view, start, end, half_width_m), params)
    return colours


def colour_log_odds(colours: DrivenColours, image_bgr: NDArray[np.uint8], params: FloorParams) -> NDArray[np.float32]:
    """(H, W) float32 log(p(colour | driven floor) / p(colour | background)), clipped to +-LLR_CLIP."""
    bins = hsv_bins_from_image(image_bgr, params)
    mix = params.floor_mix / n_bins(params)  # no zero likelihoods: an unseen colour is merely unlikely
    floor = colours.floor_hist * (1.0 - params.floor_mix) + mix
    background = colours.background_hist * (1.0 - params.floor_mix) + mix
    llr = np.log(floor[bins] / background[bins])
    return np.clip(llr, -LLR_CLIP, LLR_CLIP).astype(np.float32)


__all__ = ["GRID_WH", "LLR_CLIP", "KeptView", "colour_log_odds", "keep_view", "learn_driven", "learn_from_drive",
           "swept_pixels"]  # fmt: skip
