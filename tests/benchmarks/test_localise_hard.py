"""The hard simulated place-recognition benchmark (``benchmarks/localise_hard.py``) runs, at a toy size.

3 reference stops of 4 views, 2 query stops of 2 views: every registered method answers every
query and its recall, PR AUC and time are in range. The figures themselves come from
``python benchmarks/run.py localise-hard``; nothing here checks them.
"""

from __future__ import annotations

import importlib.util
import sys
from pathlib import Path
from types import ModuleType
from typing import Any

import numpy as np
import pytest

from imgnav.graph.features import descriptor_matrix, ratio_matches

BENCH = Path(__file__).resolve().parents[2] / "benchmarks" / "localise_hard.py"


def _load() -> ModuleType:
    spec = importlib.util.spec_from_file_location("localise_hard", BENCH)
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    sys.modules["localise_hard"] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    return module


lh = _load()


@pytest.fixture(scope="module")
def toy() -> Any:
    """The whole benchmark at a toy size (about 2 s)."""
    return lh.bench(ref_stops=3, ref_pans=4, query_stops=2, query_pans=2)


def test_every_method_answers_the_toy_benchmark(toy: Any) -> None:
    assert len(toy.reference.graph.nodes) == 3
    assert len(toy.reference.views) == 12
    assert len(toy.queries) == 4
    assert toy.answerable == 4
    assert all(q.image.shape == (lh.QUERY_SIZE[1], lh.QUERY_SIZE[0], 3) for q in toy.queries)
    assert all(v.image.shape == (lh.REF_SIZE[1], lh.REF_SIZE[0], 3) for v in toy.reference.views)
    assert all(lh.OFFSET_M[0] - 1e-9 <= abs(q.offset_m) <= lh.OFFSET_M[1] + 1e-9 for q in toy.queries)
    assert [r.name for r in toy.results] == list(lh.METHODS)
    for r in toy.results:
        assert 0.0 <= r.recall_1 <= r.recall_5 <= 1.0, r
        assert 0.0 <= r.pr_auc <= r.recall_1 + 1e-12, r
        assert r.ms_per_query > 0.0, r
    assert toy.reference.sift_ms > 0 and toy.query_native_ms > 0 and toy.query_upsampled_ms > 0


def test_brute_force_counts_the_product_ratio_test(toy: Any) -> None:
    f = toy.reference.params.features
    for q in toy.queries:
        d = descriptor_matrix(q.features, f.root_sift)
        for v in toy.reference.views:
            s = descriptor_matrix(v.features, f.root_sift)
            assert lh.ratio_count(d, s, f.ratio) == len(ratio_matches(d, s, f.ratio))


def test_average_precision_is_the_step_area_with_ties_together() -> None:
    assert lh.average_precision([True, True, False, False], [4.0, 3.0, 2.0, 1.0]) == pytest.approx(0.5)
    assert lh.average_precision([False, True], [2.0, 1.0]) == pytest.approx(0.25)
    assert lh.average_precision([False, True], [1.0, 1.0]) == pytest.approx(0.25)
    assert lh.average_precision([], []) == 0.0


def test_motion_blur_keeps_the_mean_and_smears_along_its_direction() -> None:
    img = np.zeros((21, 21, 3), np.uint8)
    img[10, 10] = 255
    out = lh.motion_blur(img, 5.0, 0.0)
    assert abs(float(out.sum()) - float(img.sum())) < 0.05 * float(img.sum())
    assert np.count_nonzero(out[10, :, 0]) >= 4 and np.count_nonzero(out[:, 10, 0]) <= 2
