"""The retrieval index: one global descriptor per stored image, searched exactly in a few milliseconds.

Each stored view becomes a VLAD vector (Jegou et al. 2010): its RootSIFT descriptors are
assigned to the nearest of ``vocabulary_size`` k-means centres, the residuals summed per centre,
each centre's block L2-normalised (intra-normalisation), signed square-rooted and the whole
L2-normalised; a PCA learned on the map's own views projects it to ``pca_dims`` dimensions
(re-normalised). A query's candidates are the stored views of highest cosine similarity: an exact
inner product over the stacked vectors (one BLAS matrix-vector product, memory-bound: a few ms
at 100k images of 192 floats on one core), so no approximate index is needed at these sizes.

The index grows with the map: :meth:`RetrievalIndex.add` encodes new views with the vocabulary
and PCA learned when the index was created (``train``); retraining is only needed when the place
changes a lot.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.graph.features import descriptor_matrix
from imgnav.graph.model import Features, MapGraph
from imgnav.params import LocaliseParams

F32 = NDArray[np.float32]


def vlad(descriptors: F32, centres: F32) -> F32:
    """The normalised VLAD vector (K * D,) of (N, D) descriptors; zeros when there are none."""
    k, d = centres.shape
    out = np.zeros((k, d), np.float32)
    if len(descriptors):
        dist = (descriptors * descriptors).sum(1, keepdims=True) - 2.0 * descriptors @ centres.T
        dist += (centres * centres).sum(1)[None, :]
        nearest = np.argmin(dist, axis=1)
        np.add.at(out, nearest, descriptors - centres[nearest])
    norms = np.linalg.norm(out, axis=1, keepdims=True)
    out = np.where(norms > 0, out / np.maximum(norms, 1e-12), 0.0)  # intra-normalisation
    flat = (np.sign(out) * np.sqrt(np.abs(out))).ravel()  # power law
    n = float(np.linalg.norm(flat))
    return (flat / n if n > 0 else flat).astype(np.float32)


@dataclass(slots=True, eq=False)
class RetrievalIndex:
    """Vocabulary, PCA and the stacked, projected VLAD vectors of every stored view.

    Attributes:
        centres: (K, 128) float32 k-means centres of RootSIFT descriptors.
        mean: (K * 128,) float32 PCA mean.
        components: (P, K * 128) float32 PCA basis (rows).
        vectors: (V, P) float32 unit vectors, one per stored view.
        keys: (V, 2) int64 (node id, view index) of each vector.
        root_sift: whether descriptors were RootSIFT-transformed (must match at query time).
    """

    centres: F32
    mean: F32
    components: F32
    vectors: F32 = field(default_factory=lambda: np.zeros((0, 0), np.float32))
    keys: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    root_sift: bool = True

    def __post_init__(self) -> None:
        if self.vectors.size == 0:
            self.vectors = np.zeros((0, self.components.shape[0]), np.float32)

    def __len__(self) -> int:
        return int(self.vectors.shape[0])

    def encode(self, features: Features) -> F32:
        """The projected unit vector of one image's features."""
        v = vlad(descriptor_matrix(features, self.root_sift), self.centres)
        p = self.components @ (v - self.mean)
        n = float(np.linalg.norm(p))
        return (p / n if n > 0 else p).astype(np.float32)

    def add(self, node_id: int, views: list[Features]) -> None:
        """Append a node's views (the index grows as the map does)."""
        if not views:
            return
        vecs = np.stack([self.encode(f) for f in views])
        keys = np.array([(node_id, i) for i in range(len(views))], np.int64)
        self.vectors = np.vstack([self.vectors, vecs])
        self.keys = np.vstack([self.keys, keys])

    def sync(self, graph: MapGraph) -> int:
        """Index the views of nodes added to the map since the index was last updated; returns how many."""
        done = int(self.keys[:, 0].max()) + 1 if len(self.keys) else 0
        before = len(self)
        for node in graph.nodes[done:]:
            self.add(node.node_id, [v.features for v in node.views])
        return len(self) - before

    def search(self, query: F32, k: int) -> tuple[NDArray[np.int64], F32]:
        """Row indices and cosine similarities of the ``k`` most similar stored views, best first."""
        if len(self) == 0:
            return np.zeros(0, np.int64), np.zeros(0, np.float32)
        sims = self.vectors @ query
        k = min(k, len(sims))
        top = np.argpartition(-sims, k - 1)[:k]
        order = top[np.argsort(-sims[top], kind="stable")]
        return order.astype(np.int64), sims[order]


def train_index(graph: MapGraph, params: LocaliseParams, root_sift: bool = True, seed: int = 0) -> RetrievalIndex:
    """Learn the vocabulary and PCA from the map's own views, then index every view.

    Raises:
        LocalisationError: the map has too few descriptors for the vocabulary.
    """
    views = [(n.node_id, i, v.features) for n in graph.nodes for i, v in enumerate(n.views)]
    descs = [descriptor_matrix(f, root_sift) for _n, _i, f in views if len(f)]
    total = sum(len(d) for d in descs)
    if total < params.vocabulary_size * 4:
        msg = (f"the map has {total} descriptors, too few for a {params.vocabulary_size}-word vocabulary; "
               "map more of the place first")  # fmt: skip
        raise LocalisationError(msg)
    rng = np.random.default_rng(seed)
    pool = np.vstack(descs)
    if len(pool) > params.train_max_descriptors:
        pool = pool[rng.choice(len(pool), params.train_max_descriptors, replace=False)]
    cv2.setRNGSeed(seed)
    criteria = (cv2.TERM_CRITERIA_EPS + cv2.TERM_CRITERIA_MAX_ITER, 20, 1e-4)
    _compact, _labels, centres = cv2.kmeans(pool, params.vocabulary_size, None, criteria, 1,  # type: ignore[call-overload]
                                            cv2.KMEANS_PP_CENTERS)  # fmt: skip
    centres = np.asarray(centres, np.float32)
    raw = np.stack([vlad(descriptor_matrix(f, root_sift), centres) for _n, _i, f in views])
    mean = raw.mean(axis=0)
    _u, _s, vt = np.linalg.svd(raw - mean, full_matrices=False)
    components = vt[: min(params.pca_dims, vt.shape[0])].astype(np.float32)
    index = RetrievalIndex(centres, mean.astype(np.float32), components, root_sift=root_sift)
    proj = (raw - mean) @ components.T
    proj /= np.maximum(np.linalg.norm(proj, axis=1, keepdims=True), 1e-12)
    index.vectors = proj.astype(np.float32)
    index.keys = np.array([(n, i) for n, i, _f in views], np.int64).reshape(-1, 2)
    return index


__all__ = ["RetrievalIndex", "train_index", "vlad"]
