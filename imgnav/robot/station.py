"""The station's marker: its metric size, which homing's final approach ([M07] III-C) needs."""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True, slots=True)
class MarkerGeometry:
    """The marker's metric size and where its centre sits.

    Attributes:
        width_m, height_m: the marker's outer black square, metres (the texture may stretch it a little).
        centre_height_m: the marker centre's height above the floor.
    """

    width_m: float
    height_m: float
    centre_height_m: float


__all__ = ["MarkerGeometry"]
