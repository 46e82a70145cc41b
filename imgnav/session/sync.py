"""Attach odometry, head angles and calibration to images by timestamp."""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from imgnav.errors import ShapeError


def _as_stamps(name: str, stamps_ns: NDArray[np.int64]) -> NDArray[np.int64]:
    arr = np.asarray(stamps_ns, dtype=np.int64)
    if arr.ndim != 1:
        msg = f"{name} must be a 1-D array of nanosecond stamps, got shape {arr.shape}"
        raise ShapeError(msg)
    return arr


def nearest_within(query_ns: NDArray[np.int64], stamps_ns: NDArray[np.int64], tolerance_ns: int) -> NDArray[np.intp]:
    """Index of the nearest stamp to each query, or -1 when none lies within the tolerance.

    Args:
        query_ns: (Q,) int64 query times, ns (any order).
        stamps_ns: (N,) int64 sample times, ns, sorted ascending.
        tolerance_ns: largest accepted |query - stamp|, ns (>= 0).

    Returns:
        (Q,) intp indices into ``stamps_ns``; ties go to the earlier sample.
    """
    query = _as_stamps("query_ns", query_ns)
    stamps = _as_stamps("stamps_ns", stamps_ns)
    if tolerance_ns < 0:
        msg = f"tolerance_ns must be >= 0, got {tolerance_ns}"
        raise ValueError(msg)
    if stamps.size == 0:
        return np.full(query.shape, -1, dtype=np.intp)
    if np.any(np.diff(stamps) < 0):
        msg = "stamps_ns must be sorted ascending"
        raise ValueError(msg)
    right = np.clip(np.searchsorted(stamps, query, side="left"), 0, stamps.size - 1)
    left = np.clip(right - 1, 0, stamps.size - 1)
    # among equal stamps the first is the earlier sample
    left = np.searchsorted(stamps, stamps[left], side="left")
    d_left = np.abs(query - stamps[left])
    d_right = np.abs(stamps[right] - query)
    best = np.where(d_left <= d_right, left, right)
    best_d = np.minimum(d_left, d_right)
    return np.where(best_d <= tolerance_ns, best, -1).astype(np.intp)


def latest_at_or_before(query_ns: NDArray[np.int64], stamps_ns: NDArray[np.int64]) -> NDArray[np.intp]:
    """Index of the last sample at or before each query; the first sample for earlier queries.

    Calibrations are published on change (or, by ROS drivers, just after the first image), so
    a query before every sample takes the first one. Returns -1 only when there are no samples.
    """
    query = _as_stamps("query_ns", query_ns)
    stamps = _as_stamps("stamps_ns", stamps_ns)
    if stamps.size == 0:
        return np.full(query.shape, -1, dtype=np.intp)
    if np.any(np.diff(stamps) < 0):
        msg = "stamps_ns must be sorted ascending"
        raise ValueError(msg)
    idx = np.searchsorted(stamps, query, side="right") - 1
    return np.clip(idx, 0, stamps.size - 1).astype(np.intp)
