"""Training a retrieval index on a map's own views: the vocabulary (k-means) and the PCA, then every view encoded.

The index itself, and how a query is encoded and searched, are :mod:`imgnav.localise.index`.
"""

from __future__ import annotations

from collections.abc import Sequence

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.graph.features import descriptor_matrix
from imgnav.graph.model import MapGraph, View
from imgnav.localise.global_descriptors import DenseParams
from imgnav.localise.index import (
    DESCRIPTORS,
    F32,
    RetrievalIndex,
    dense_descriptors,
    dense_params,
    multi_vlad,
    view_image,
    vlad,
)
from imgnav.params import LocaliseParams


def _dense_pools(views: Sequence[View], dense: DenseParams, limit: int, count: int, rng: np.random.Generator
                 ) -> tuple[list[F32], int] | None:  # fmt: skip
    """``count`` random samples of about ``limit`` dense descriptors each, drawn evenly over the views, and the
    views' total; None when a view's image does not decode. Only the samples are kept (a dense view
    holds about 1,100 descriptors: the whole map's would not fit in memory for large maps)."""
    per_view = max(1, -(-limit // max(len(views), 1)))
    samples: list[list[F32]] = [[] for _ in range(count)]
    total = 0
    for v in views:
        image = view_image(v)
        if image is None:
            return None
        d = dense_descriptors(image, dense)
        total += len(d)
        for sample in samples:
            sample.append(d[rng.choice(len(d), per_view, replace=False)] if len(d) > per_view else d)
    return [np.vstack(sample) for sample in samples], total


def train_index(graph: MapGraph, params: LocaliseParams, root_sift: bool = True, seed: int = 0) -> RetrievalIndex:
    """Learn the vocabulary and PCA from the map's own views, then index every view.

    ``params.descriptor`` picks the descriptor; "dense" falls back to "sift" when a view's stored
    image does not decode (a map saved without images), which the index's ``descriptor`` says.
    Dense: two passes over the views' images (sample the descriptors, then encode each view).

    Raises:
        LocalisationError: the map has too few descriptors for the vocabulary, or an unknown descriptor.
    """
    if params.descriptor not in DESCRIPTORS:
        msg = f"localise.descriptor must be one of {', '.join(DESCRIPTORS)}, got {params.descriptor!r}"
        raise LocalisationError(msg)
    views = [(n.node_id, i, v) for n in graph.nodes for i, v in enumerate(n.views)]
    descriptor, dense = params.descriptor, dense_params(params)
    vocabularies = params.dense_vocabularies if descriptor == "dense" else 1
    rng = np.random.default_rng(seed)
    got = None
    if descriptor == "dense":
        got = _dense_pools([v for _n, _i, v in views], dense, params.train_max_descriptors, vocabularies, rng)
        if got is None:
            descriptor, vocabularies = "sift", 1
    sets: list[F32] = []
    if got is not None:
        pools, total = got
    else:
        sets = [descriptor_matrix(v.features, root_sift) for _n, _i, v in views]
        total = sum(len(d) for d in sets)
    words = params.vocabulary_size if descriptor == "sift" else params.dense_vocabulary_size
    if total < words * 4:
        msg = (f"the map has {total} descriptors, too few for a {words}-word vocabulary; "
               "map more of the place first")  # fmt: skip
        raise LocalisationError(msg)
    if got is None:
        pool = np.vstack([d for d in sets if len(d)])
        if len(pool) > params.train_max_descriptors:
            pool = pool[rng.choice(len(pool), params.train_max_descriptors, replace=False)]
        pools = [pool]
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 1e-4)
    blocks = []
    for m, pool in enumerate(pools):  # several vocabularies: each from its own sample and seed
        cv2.setRNGSeed(seed + m)
        _compact, _labels, centres = cv2.kmeans(pool, words, None, criteria, 1,  # type: ignore[call-overload]
                                                cv2.KMEANS_PP_CENTERS)  # fmt: skip
        blocks.append(np.asarray(centres, np.float32))
    centres = np.vstack(blocks)
    if got is None:
        raw = np.stack([vlad(d, centres) for d in sets])
    else:  # the second pass: each view's descriptors again, encoded and dropped
        raw = np.stack([multi_vlad(dense_descriptors(_decoded(v), dense), centres, vocabularies)
                        for _n, _i, v in views])  # fmt: skip
    mean = raw.mean(axis=0)
    _u, s, vt = np.linalg.svd(raw - mean, full_matrices=False)
    dims = min(params.pca_dims, vt.shape[0])
    components = vt[:dims].astype(np.float32)
    if descriptor == "dense":  # whitened: each component over its singular value (floored: rank-deficient stay finite)
        components = (components / np.maximum(s[:dims], 1e-3 * s[0])[:, None]).astype(np.float32)
    index = RetrievalIndex(centres, mean.astype(np.float32), components, root_sift=root_sift, descriptor=descriptor,
                           dense=dense, vocabularies=vocabularies)  # fmt: skip
    proj = (raw - mean) @ components.T
    proj /= np.maximum(np.linalg.norm(proj, axis=1, keepdims=True), 1e-12)
    index.vectors = proj.astype(np.float32)
    index.keys = np.array([(n, i) for n, i, _v in views], np.int64).reshape(-1, 2)
    return index


def _decoded(view: View) -> NDArray[np.uint8]:
    image = view_image(view)
    if image is None:  # it decoded in the first pass
        msg = f"view {view.frame_id}: its stored image does not decode"
        raise LocalisationError(msg)
    return image


__all__ = ["train_index"]
