"""The retrieval index: VLAD vectors, exact search, and growing with the map."""

from __future__ import annotations

import numpy as np
import pytest
from graph_fixtures import sift_like_descriptors, sift_like_keypoints, synthetic_graph
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.graph.features import descriptor_matrix
from imgnav.graph.model import Features
from imgnav.localise.index import RetrievalIndex, vlad
from imgnav.localise.index_train import train_index
from imgnav.params import LocaliseParams

PARAMS = LocaliseParams(vocabulary_size=8, pca_dims=16)


def _rootsift(rng: np.random.Generator, n: int) -> NDArray[np.float32]:
    """(n, 128) RootSIFT rows of SIFT-like descriptors, as the index sees them."""
    return descriptor_matrix(Features(sift_like_keypoints(rng, n), sift_like_descriptors(rng, n)), True)


def _empty_index(vectors: NDArray[np.float32] | None = None) -> RetrievalIndex:
    """A 16-dimensional index holding ``vectors`` (none by default), vocabulary and PCA unused."""
    centres, mean = np.zeros((8, 128), np.float32), np.zeros(1024, np.float32)
    components = np.zeros((16, 1024), np.float32)
    if vectors is None:
        return RetrievalIndex(centres, mean, components)
    return RetrievalIndex(centres, mean, components, vectors, np.zeros((len(vectors), 2), np.int64))


def test_vlad_of_no_descriptors_is_zeros() -> None:
    centres = _rootsift(np.random.default_rng(0), 8)
    v = vlad(np.zeros((0, 128), np.float32), centres)
    assert v.shape == (8 * 128,) and v.dtype == np.float32
    assert not v.any()


def test_vlad_is_unit_norm() -> None:
    rng = np.random.default_rng(1)
    v = vlad(_rootsift(rng, 50), _rootsift(rng, 8))
    assert v.shape == (8 * 128,) and v.dtype == np.float32
    assert np.linalg.norm(v) == pytest.approx(1.0, abs=1e-5)


def test_vlad_of_the_centres_themselves_is_zero() -> None:
    centres = _rootsift(np.random.default_rng(2), 8)
    v = vlad(centres.copy(), centres)  # every residual is zero
    assert not v.any()


def test_search_returns_the_exact_best_rows() -> None:
    rng = np.random.default_rng(3)
    vectors = rng.standard_normal((500, 16)).astype(np.float32)
    vectors /= np.linalg.norm(vectors, axis=1, keepdims=True)
    index = _empty_index(vectors)
    rows, sims = index.search(vectors[123], 5)
    assert rows[0] == 123 and sims[0] == pytest.approx(1.0, abs=1e-5)
    query = rng.standard_normal(16).astype(np.float32)
    rows, sims = index.search(query, 5)
    want = np.argsort(-(vectors @ query), kind="stable")[:5]
    np.testing.assert_array_equal(rows, want)
    assert np.all(np.diff(sims) <= 0)
    assert len(index.search(query, 1000)[0]) == 500  # k beyond the size: every row


def test_an_empty_index_finds_nothing() -> None:
    index = _empty_index()
    rows, sims = index.search(np.ones(16, np.float32), 3)
    assert len(index) == 0 and rows.shape == (0,) and sims.shape == (0,)


def test_train_time_vectors_equal_encode() -> None:
    graph = synthetic_graph(6, 3, 40, seed=0)
    index = train_index(graph, PARAMS)
    assert index.vectors.shape == (18, 16) and index.vectors.dtype == np.float32
    np.testing.assert_array_equal(index.keys, [(n, v) for n in range(6) for v in range(3)])
    for row, (n, v) in enumerate(index.keys):
        np.testing.assert_allclose(index.encode(graph.nodes[n].views[v].features), index.vectors[row], atol=1e-5)


def test_sync_adds_exactly_the_new_nodes_views() -> None:
    graph = synthetic_graph(6, 3, 40, seed=0)
    full = train_index(graph, PARAMS)
    grown = RetrievalIndex(full.centres, full.mean, full.components, full.vectors[:12].copy(), full.keys[:12].copy())
    assert grown.sync(graph) == 6  # nodes 4 and 5, three views each
    np.testing.assert_array_equal(grown.keys, full.keys)
    np.testing.assert_allclose(grown.vectors, full.vectors, atol=1e-5)
    assert grown.sync(graph) == 0  # nothing new


def test_training_needs_enough_descriptors() -> None:
    with pytest.raises(LocalisationError, match="too few"):
        train_index(synthetic_graph(2, 1, 10, seed=1), LocaliseParams(vocabulary_size=64))
