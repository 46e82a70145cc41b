"""The retrieval index's size against its recall: vocabulary words x PCA dimensions x float16 storage.

``python benchmarks/localise_index_size.py`` builds the lab-teach map (45 nodes x 8 views), trains
one index per variant and localises every zero-tilt lab-query frame (296) with
:meth:`Localiser.localise` (single image, verified shortlist), scored as ``benchmarks/localise_bench.py``
scores (the stored view within 1 m and 45 deg of the query's true camera). For each variant it
prints recall@1, the global descriptor's own recall@1 (the index's top hit, before verification),
the index's fixed bytes (vocabulary, PCA mean and basis) and its bytes per stored view. float16
variants round the stored arrays through float16, as the map file stores them
(:data:`imgnav.adapters.map_index.INDEX_HALF`). Slow (about a minute a variant): not in ``make bench``.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
import localise_bench as lb

from imgnav.api.graph import build_graph
from imgnav.localise.index import RetrievalIndex
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import Params

VARIANTS = ((256, 192, False), (256, 192, True), (128, 192, True), (64, 192, True), (64, 128, True), (32, 128, True))


def _half(index: RetrievalIndex) -> RetrievalIndex:
    def r(a: np.ndarray) -> np.ndarray:
        return a.astype(np.float16).astype(np.float32)

    return RetrievalIndex(index.centres, r(index.mean), r(index.components), r(index.vectors), index.keys,
                          index.root_sift, index.descriptor, index.dense, index.vocabularies)  # fmt: skip


def main() -> None:
    base = Params()
    teach, _ = build_graph([lb.TEACH])
    truth = lb._teach_truth(teach)
    frames = [f for f in lb._zero_tilt(lb.QUERY, base) if f.truth is not None and f.head is not None]
    extract = Localiser(teach, train_index(teach, base.localise), base)
    queries = [(f.frame_id, extract.features(f.image), lb.Place(f.truth.pose.x_m, f.truth.pose.y_m,
                                                                f.truth.pose.yaw_rad + f.head.pan_rad))
               for f in frames if f.truth is not None and f.truth.pose is not None and f.head is not None]  # fmt: skip
    print(f"{len(queries)} queries, {sum(len(n.views) for n in teach.nodes)} stored views, {len(teach.nodes)} nodes")
    print(f"{'words':>5} {'dims':>4} {'f16':>5} {'recall@1':>8} {'global':>6} {'fixed MB':>8} {'B/view':>6} "
          f"{'train s':>7}")
    for words, dims, half in VARIANTS:
        lp = dataclasses.replace(base.localise, vocabulary_size=words, pca_dims=dims)
        params = dataclasses.replace(base, localise=lp)
        t0 = time.perf_counter()
        index = train_index(teach, lp)
        train_s = time.perf_counter() - t0
        index = _half(index) if half else index
        localiser, hits, global_hits = Localiser(teach, index, params), 0, 0
        for frame_id, features, place in queries:
            best = localiser.localise(frame_id, features).best
            hits += best is not None and (t := truth.get((best.node, best.view))) is not None and t.near(place)
            rows, _ = index.search(index.encode(features), 1)
            key = (int(index.keys[rows[0]][0]), int(index.keys[rows[0]][1]))
            global_hits += (t := truth.get(key)) is not None and t.near(place)
        size = 2 if half else 4
        fixed = (index.components.size + index.mean.size) * size + index.centres.nbytes
        print(f"{words:>5} {dims:>4} {half!s:>5} {hits / len(queries):>8.3f} {global_hits / len(queries):>6.3f} "
              f"{fixed / 1e6:>8.2f} {index.vectors.shape[1] * size:>6} {train_s:>7.1f}", flush=True)


if __name__ == "__main__":
    main()
