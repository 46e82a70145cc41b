"""The station marker's metric geometry as the simulator draws it (for homing in the simulator)."""

from __future__ import annotations

from imgnav.robot import MarkerGeometry
from imgnav.sim.world import Station

_TEXTURE_LONG_PX = 320  # imgnav.sim.decals.LONG_SIDE_PX: the station texture's long side
_ASPECT_STEP = 0.05  # imgnav.sim.decals: texture aspect ratios are rounded to this


def marker_from_station(station: Station) -> MarkerGeometry:
    """The marker's metric geometry as ``imgnav.sim`` draws it.

    The station's front face is a decal ``size_m`` wide and ``0.9 height_m`` tall, starting
    ``0.05 height_m`` above the floor (``imgnav.sim.scene``); its texture (long side 320 px,
    aspect rounded to 0.05) has a white square of 0.8 min(w, h) px holding a marker of 0.75 of that,
    both centred (``imgnav.sim.decals._paint_station``).
    """
    face_w, face_h, bottom = station.size_m, 0.9 * station.height_m, 0.05 * station.height_m
    aspect = max(_ASPECT_STEP, round(face_w / face_h / _ASPECT_STEP) * _ASPECT_STEP)
    w = _TEXTURE_LONG_PX if aspect >= 1.0 else max(8, round(_TEXTURE_LONG_PX * aspect))
    h = _TEXTURE_LONG_PX if aspect < 1.0 else max(8, round(_TEXTURE_LONG_PX / aspect))
    marker_px = int(0.75 * int(0.8 * min(w, h)))
    top_px = (h - marker_px) // 2
    centre_from_top = (top_px + marker_px / 2.0) / h
    return MarkerGeometry(marker_px / w * face_w, marker_px / h * face_h, bottom + face_h * (1.0 - centre_from_top))


__all__ = ["marker_from_station"]
