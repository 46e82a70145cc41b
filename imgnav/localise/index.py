"""The retrieval index: one global descriptor per stored image, searched exactly in a few milliseconds.

Each stored view becomes a VLAD vector (Jegou et al. 2010): its RootSIFT descriptors are
assigned to the nearest of ``vocabulary_size`` k-means centres, the residuals summed per centre,
each centre's block L2-normalised (intra-normalisation), signed square-rooted and the whole
L2-normalised; a PCA learned on the map's own views projects it to ``pca_dims`` dimensions
(re-normalised). A query's candidates are the stored views of highest cosine similarity: an exact
inner product over the stacked vectors (one BLAS matrix-vector product, memory-bound: a few ms
at 100k images of 192 floats on one core), so no approximate index is needed at these sizes.

Two descriptors feed the VLAD (``LocaliseParams.descriptor``, recorded in the index):

- ``"dense"`` (the default): upright RootSIFT on a regular grid of every image brought to one
  working size (:mod:`imgnav.localise.global_descriptors`), over its own vocabulary, and the PCA
  whitened (each component divided by its singular value, folded into ``components``). It is
  computed from the image (a stored view's JPEG, a query's pixels: :class:`QueryFeatures`), so it
  does not depend on where SIFT's detector fires, which a blurred 160x120 wide-angle frame changes
  (``benchmarks/localise_hard.py --validation``: localiser recall@1 0.866 against 0.425).
- ``"sift"``: the map's own detected SIFT features (each view's ``features``), as before; maps
  whose index has no ``descriptor`` attribute are read as this, and keep working.

The index grows with the map: :meth:`RetrievalIndex.add` encodes new views with the vocabulary
and PCA learned when the index was created (``train``); retraining is only needed when the place
changes a lot.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

import cv2
import numpy as np
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.graph.features import descriptor_matrix
from imgnav.graph.model import Features, MapGraph, View
from imgnav.localise.global_descriptors import DenseParams, centre_crop, dense_sift, valid_area, working_grey
from imgnav.params import LocaliseParams

F32 = NDArray[np.float32]
DESCRIPTORS = ("dense", "sift")


@dataclass(frozen=True, slots=True, eq=False)
class QueryFeatures(Features):
    """A query's SIFT features with the image they came from (a dense index encodes the image)."""

    image: NDArray[np.uint8] | None = None


def dense_params(params: LocaliseParams) -> DenseParams:
    """The dense descriptor's settings in ``params``."""
    return DenseParams(params.dense_width_px, params.dense_step_px, (params.dense_size_px,), params.dense_query_crop)


def dense_descriptors(image: NDArray[np.uint8], dense: DenseParams, crop: float = 1.0) -> F32:
    """(N, 128) grid RootSIFT of an image (or its centre ``crop``) at the working size, inside its valid area."""
    grey = working_grey(centre_crop(image, crop), dense.width_px)
    return dense_sift(grey, dense.step_px, dense.sizes_px, valid_area(grey))


def query_descriptor_sets(image: NDArray[np.uint8], dense: DenseParams) -> list[F32]:
    """A query's dense descriptors: of the whole image, and of its centre ``dense.query_crop`` (when below 1)."""
    crops = [1.0] if dense.query_crop >= 1.0 else [1.0, dense.query_crop]
    return [dense_descriptors(image, dense, c) for c in crops]


def view_image(view: View) -> NDArray[np.uint8] | None:
    """A stored view's image decoded from its JPEG; None when it does not decode."""
    if not view.jpeg:
        return None
    img = cv2.imdecode(np.frombuffer(view.jpeg, np.uint8), cv2.IMREAD_COLOR)
    return None if img is None or img.size == 0 else np.asarray(img, np.uint8)


def vlad(descriptors: F32, centres: F32) -> F32:
    """The normalised VLAD vector (K * D,) of (N, D) descriptors; zeros when there are none."""
    k, d = centres.shape
    out = np.zeros((k, d), np.float32)
    if len(descriptors):
        dist = (centres * centres).sum(1)[None, :] - 2.0 * (descriptors @ centres.T)  # + |x|^2: same argmin
        nearest = np.argmin(dist, axis=1)
        counts = np.bincount(nearest, minlength=k)
        present = counts > 0
        starts = (np.cumsum(counts) - counts)[present]  # residual sums by sorted runs: 2x np.add.at's speed
        out[present] = np.add.reduceat(descriptors[np.argsort(nearest, kind="stable")], starts, axis=0)
        out -= counts[:, None].astype(np.float32) * centres
    norms = np.linalg.norm(out, axis=1, keepdims=True)
    out = np.where(norms > 0, out / np.maximum(norms, 1e-12), 0.0)  # intra-normalisation
    flat = (np.sign(out) * np.sqrt(np.abs(out))).ravel()  # power law
    n = float(np.linalg.norm(flat))
    return (flat / n if n > 0 else flat).astype(np.float32)


def multi_vlad(descriptors: F32, centres: F32, vocabularies: int) -> F32:
    """VLAD of ``descriptors`` over each of ``vocabularies`` equal blocks of ``centres``, stacked, unit norm.

    Several vocabularies, then one whitened PCA over their stack (Jegou and Chum 2012), average
    out the quantisation noise of any one k-means (validation recall@1 of the dense index, mean
    of two seeds: 0.876 with one 128-word vocabulary, 0.876 with two, 0.890 with three).
    """
    if vocabularies <= 1:
        return vlad(descriptors, centres)
    blocks = np.split(centres, vocabularies)
    return np.concatenate([vlad(descriptors, c) for c in blocks]) / np.float32(np.sqrt(vocabularies))


@dataclass(slots=True, eq=False)
class RetrievalIndex:
    """Vocabulary, PCA and the stacked, projected VLAD vectors of every stored view.

    Attributes:
        centres: (K, 128) float32 k-means centres of RootSIFT descriptors; (M K, 128) for M
            vocabularies (``vocabularies``), each learned from another sample and seed.
        mean: (K * 128,) float32 PCA mean.
        components: (P, K * 128) float32 PCA basis (rows).
        vectors: (V, P) float32 unit vectors, one per stored view.
        keys: (V, 2) int64 (node id, view index) of each vector.
        root_sift: whether descriptors were RootSIFT-transformed (must match at query time).
        descriptor: "dense" (grid RootSIFT of the image) or "sift" (the view's detected SIFT).
        dense: the dense descriptor's settings (unused for "sift").
    """

    centres: F32
    mean: F32
    components: F32
    vectors: F32 = field(default_factory=lambda: np.zeros((0, 0), np.float32))
    keys: NDArray[np.int64] = field(default_factory=lambda: np.zeros((0, 2), np.int64))
    root_sift: bool = True
    descriptor: str = "sift"
    dense: DenseParams = field(default_factory=DenseParams)
    vocabularies: int = 1

    def __post_init__(self) -> None:
        if self.vectors.size == 0:
            self.vectors = np.zeros((0, self.components.shape[0]), np.float32)

    def __len__(self) -> int:
        return int(self.vectors.shape[0])

    def encode_descriptors(self, descriptors: F32) -> F32:
        """The projected unit vector of one image's (N, 128) float descriptors (RootSIFT, detected or dense)."""
        v = multi_vlad(descriptors, self.centres, self.vocabularies)
        p = self.components @ (v - self.mean)
        n = float(np.linalg.norm(p))
        return (p / n if n > 0 else p).astype(np.float32)

    def encode(self, features: Features) -> F32:
        """The projected unit vector of one query: its SIFT, or (dense) the image a :class:`QueryFeatures` carries.

        Raises:
            LocalisationError: a dense index given features without their image.
        """
        if self.descriptor == "sift":
            return self.encode_descriptors(descriptor_matrix(features, self.root_sift))
        image = features.image if isinstance(features, QueryFeatures) else None
        if image is None:
            msg = ("the map's retrieval index describes images (dense descriptors), and this query has SIFT "
                   "features only; extract them with Localiser.features(image)")  # fmt: skip
            raise LocalisationError(msg)
        return self.encode_image(image)

    def encode_image(self, image: NDArray[np.uint8]) -> F32:
        """The projected unit vector of a query image (the index must be dense).

        The normalised sum of the vectors of the whole image and of its centre ``dense.query_crop``:
        a query camera wider than the map's sees more at its borders than any stored view (the
        hard benchmark's 61 deg lens against the map's 50), and the sum's cosine is the mean of the
        two cosines, one search.
        """
        if self.descriptor != "dense":
            msg = "encode_image needs a dense index; a SIFT index encodes features (encode)"
            raise LocalisationError(msg)
        return self.encode_sets(query_descriptor_sets(image, self.dense))

    def encode_sets(self, sets: Sequence[F32]) -> F32:
        """The normalised sum of the projected unit vectors of several descriptor sets of one query."""
        raw = np.stack([multi_vlad(d, self.centres, self.vocabularies) for d in sets])
        proj = (raw - self.mean) @ self.components.T  # one pass over the basis for every set
        proj /= np.maximum(np.linalg.norm(proj, axis=1, keepdims=True), 1e-12)
        total = proj.sum(axis=0)
        n = float(np.linalg.norm(total))
        return np.asarray(total / n if n > 0 else total, np.float32)

    def encode_view(self, view: View) -> F32:
        """The projected unit vector of a stored view (dense: from its JPEG).

        Raises:
            LocalisationError: a dense index and a view whose image does not decode.
        """
        if self.descriptor == "sift":
            return self.encode(view.features)
        image = view_image(view)
        if image is None:
            msg = f"view {view.frame_id}: its stored image does not decode, and the dense index needs it"
            raise LocalisationError(msg)
        return self.encode_descriptors(dense_descriptors(image, self.dense))

    def add(self, node_id: int, views: Sequence[View]) -> None:
        """Append a node's views (the index grows as the map does)."""
        if not views:
            return
        vecs = np.stack([self.encode_view(v) for v in views])
        keys = np.array([(node_id, i) for i in range(len(views))], np.int64)
        self.vectors = np.vstack([self.vectors, vecs])
        self.keys = np.vstack([self.keys, keys])

    def sync(self, graph: MapGraph) -> int:
        """Index the views of nodes added to the map since the index was last updated; returns how many."""
        done = int(self.keys[:, 0].max()) + 1 if len(self.keys) else 0
        before = len(self)
        for node in graph.nodes[done:]:
            self.add(node.node_id, node.views)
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


__all__ = ["DESCRIPTORS", "F32", "QueryFeatures", "RetrievalIndex", "dense_descriptors", "dense_params", "multi_vlad",
           "query_descriptor_sets", "view_image", "vlad"]  # fmt: skip
