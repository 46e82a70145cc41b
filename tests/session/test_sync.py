"""Pairing samples with images by timestamp: ``nearest_within`` and ``latest_at_or_before``."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from imgnav.errors import ShapeError
from imgnav.session.sync import latest_at_or_before, nearest_within


def _ns(*values: int) -> np.ndarray:
    return np.array(values, dtype=np.int64)


# --- nearest_within ---------------------------------------------------------------------------


def test_nearest_within_hand_computed() -> None:
    stamps = _ns(100, 200, 300)
    query = _ns(90, 140, 160, 260, 340, 1000, 0)
    # 90 -> 100 (d 10); 140 -> 100 (d 40); 160 -> 200 (d 40); 260 -> 300 (d 40); 340 -> 300 (d 40);
    # 1000 and 0 are farther than 50 from every stamp.
    got = nearest_within(query, stamps, tolerance_ns=50)
    np.testing.assert_array_equal(got, [0, 0, 1, 2, 2, -1, -1])
    assert got.dtype == np.intp
    assert got.shape == query.shape


def test_nearest_within_exact_hit() -> None:
    np.testing.assert_array_equal(nearest_within(_ns(200), _ns(100, 200, 300), 0), [1])


def test_nearest_within_accepts_exactly_the_tolerance_and_rejects_one_ns_more() -> None:
    stamps = _ns(1_000)
    np.testing.assert_array_equal(nearest_within(_ns(1_050, 950), stamps, 50), [0, 0])
    np.testing.assert_array_equal(nearest_within(_ns(1_051, 949), stamps, 50), [-1, -1])


def test_nearest_within_tie_goes_to_the_earlier_sample() -> None:
    # 150 is 50 from both 100 and 200
    np.testing.assert_array_equal(nearest_within(_ns(150), _ns(100, 200), 50), [0])
    # equal stamps: the first of them
    np.testing.assert_array_equal(nearest_within(_ns(200, 210), _ns(100, 200, 200, 200), 20), [1, 1])


def test_nearest_within_queries_in_any_order() -> None:
    stamps = _ns(10, 20, 30)
    np.testing.assert_array_equal(nearest_within(_ns(31, 9, 21), stamps, 2), [2, 0, 1])


def test_nearest_within_nanosecond_epoch_stamps_are_exact() -> None:
    base = 1_700_000_000_000_000_000
    stamps = _ns(base, base + 100_000_000)
    got = nearest_within(_ns(base + 50_000_000, base + 50_000_001), stamps, 50_000_000)
    np.testing.assert_array_equal(got, [0, 1])


def test_nearest_within_no_stamps_gives_minus_one() -> None:
    got = nearest_within(_ns(1, 2, 3), _ns(), 10)
    np.testing.assert_array_equal(got, [-1, -1, -1])
    assert got.dtype == np.intp


def test_nearest_within_no_queries() -> None:
    assert nearest_within(_ns(), _ns(1, 2), 10).shape == (0,)


def test_nearest_within_rejects_unsorted_stamps() -> None:
    with pytest.raises(ValueError, match="sorted ascending"):
        nearest_within(_ns(5), _ns(10, 5, 20), 10)


@pytest.mark.parametrize("which", ["query_ns", "stamps_ns"])
def test_nearest_within_rejects_2d_input(which: str) -> None:
    two_d = np.zeros((2, 2), dtype=np.int64)
    args = {"query_ns": _ns(1), "stamps_ns": _ns(1, 2)} | {which: two_d}
    with pytest.raises(ShapeError, match=which):
        nearest_within(args["query_ns"], args["stamps_ns"], 10)


def test_nearest_within_rejects_negative_tolerance() -> None:
    with pytest.raises(ValueError, match="tolerance_ns"):
        nearest_within(_ns(1), _ns(1), -1)


_STAMP = st.integers(min_value=0, max_value=2_000_000_000_000_000_000)


@settings(max_examples=200, deadline=None)
@given(
    stamps=st.lists(_STAMP, max_size=30),
    query=st.lists(_STAMP, max_size=30),
    tolerance_ns=st.integers(min_value=0, max_value=500_000_000_000_000_000),
)
def test_nearest_within_is_the_argmin_within_tolerance(stamps: list[int], query: list[int], tolerance_ns: int) -> None:
    s = np.array(sorted(stamps), dtype=np.int64)
    q = np.array(query, dtype=np.int64)
    got = nearest_within(q, s, tolerance_ns)
    assert got.shape == q.shape
    for qi, idx in zip(query, got.tolist(), strict=True):
        distances = [abs(qi - si) for si in s.tolist()]  # Python ints: no overflow
        if idx == -1:
            assert all(d > tolerance_ns for d in distances)
        else:
            assert idx == int(np.argmin(distances)), "not the nearest (or not the earlier on a tie)"
            assert distances[idx] <= tolerance_ns


# --- latest_at_or_before ----------------------------------------------------------------------


def test_latest_at_or_before_hand_computed() -> None:
    stamps = _ns(100, 200, 300)
    # 50 is before every sample -> the first; 100 -> itself; 199 -> 100; 200 -> itself; 1000 -> last
    got = latest_at_or_before(_ns(50, 100, 199, 200, 299, 1000), stamps)
    np.testing.assert_array_equal(got, [0, 0, 0, 1, 1, 2])
    assert got.dtype == np.intp


def test_latest_at_or_before_equal_stamps_take_the_last_of_them() -> None:
    np.testing.assert_array_equal(latest_at_or_before(_ns(200), _ns(100, 200, 200)), [2])


def test_latest_at_or_before_no_stamps_gives_minus_one() -> None:
    np.testing.assert_array_equal(latest_at_or_before(_ns(1, 2), _ns()), [-1, -1])


def test_latest_at_or_before_rejects_unsorted_stamps() -> None:
    with pytest.raises(ValueError, match="sorted ascending"):
        latest_at_or_before(_ns(150), _ns(300, 100, 200))


@pytest.mark.parametrize("which", ["query_ns", "stamps_ns"])
def test_latest_at_or_before_rejects_2d_input(which: str) -> None:
    two_d = np.zeros((1, 3), dtype=np.int64)
    args = {"query_ns": _ns(1), "stamps_ns": _ns(1, 2)} | {which: two_d}
    with pytest.raises(ShapeError, match=which):
        latest_at_or_before(args["query_ns"], args["stamps_ns"])


@settings(max_examples=200, deadline=None)
@given(stamps=st.lists(_STAMP, min_size=1, max_size=30), query=st.lists(_STAMP, max_size=30))
def test_latest_at_or_before_is_the_last_sample_not_after_the_query(stamps: list[int], query: list[int]) -> None:
    s = sorted(stamps)
    got = latest_at_or_before(np.array(query, dtype=np.int64), np.array(s, dtype=np.int64))
    for qi, idx in zip(query, got.tolist(), strict=True):
        at_or_before = [i for i, si in enumerate(s) if si <= qi]
        assert idx == (at_or_before[-1] if at_or_before else 0)
