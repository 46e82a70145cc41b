"""The map file's optional ``/index`` group: the retrieval index (:class:`imgnav.localise.index.RetrievalIndex`).

Attributes: ``root_sift``, ``descriptor`` (``dense`` or ``sift``; absent in maps before issue 23: ``sift``)
and, for a dense index, its grid settings and vocabulary count. Datasets: ``centres``, ``mean``,
``components``, ``vectors``, ``keys``.
"""

from __future__ import annotations

from pathlib import Path

import h5py
import numpy as np

from imgnav.adapters.map_schema import BUILD_HINT, str_attr
from imgnav.errors import MappingError
from imgnav.localise.global_descriptors import DenseParams
from imgnav.localise.index import RetrievalIndex

INDEX_HALF = ("mean", "components", "vectors")  # stored as float16, read back as float32: half the bytes, and
# recall@1 on lab-query unchanged (0.959 both ways, 296 queries; benchmarks/localise_index_size.py)


def write_index(g: h5py.Group, index: RetrievalIndex) -> None:
    g.attrs["root_sift"] = bool(index.root_sift)
    g.attrs["descriptor"] = index.descriptor  # absent in maps before issue 23: read as "sift"
    if index.descriptor == "dense":
        g.attrs["dense_width_px"] = int(index.dense.width_px)
        g.attrs["dense_step_px"] = int(index.dense.step_px)
        g.attrs["dense_sizes_px"] = np.asarray(index.dense.sizes_px, np.float64)
        g.attrs["dense_query_crop"] = float(index.dense.query_crop)
        g.attrs["vocabularies"] = int(index.vocabularies)
    for name, data in (("centres", index.centres), ("mean", index.mean), ("components", index.components),
                       ("vectors", index.vectors), ("keys", index.keys)):  # fmt: skip
        g.create_dataset(name, data=data.astype(np.float16) if name in INDEX_HALF else data)


def read_index(g: h5py.Group, path: Path) -> RetrievalIndex:
    """The retrieval index of an ``/index`` group; MappingError when its arrays disagree."""
    descriptor = str_attr(g.attrs, "descriptor") if "descriptor" in g.attrs else "sift"  # older maps: SIFT VLAD
    if descriptor not in ("dense", "sift"):
        msg = f"{path.name}: the retrieval index's descriptor {descriptor!r} is unknown to this version; {BUILD_HINT}"
        raise MappingError(msg)
    dense, vocabularies = DenseParams(), 1
    if descriptor == "dense":
        vocabularies = int(g.attrs["vocabularies"])
        dense = DenseParams(int(g.attrs["dense_width_px"]), int(g.attrs["dense_step_px"]),
                            tuple(float(x) for x in np.atleast_1d(g.attrs["dense_sizes_px"])),
                            float(g.attrs["dense_query_crop"]))  # fmt: skip
    index = RetrievalIndex(
        np.asarray(g["centres"][()], np.float32), np.asarray(g["mean"][()], np.float32),
        np.asarray(g["components"][()], np.float32), np.asarray(g["vectors"][()], np.float32),
        np.asarray(g["keys"][()], np.int64).reshape(-1, 2), bool(g.attrs["root_sift"]), descriptor, dense,
        vocabularies,
    )  # fmt: skip
    if len(index.vectors) != len(index.keys) or index.vectors.shape[1] != index.components.shape[0]:
        msg = f"{path.name}: the retrieval index is inconsistent (vectors and keys differ); {BUILD_HINT}"
        raise MappingError(msg)
    return index


__all__ = ["INDEX_HALF", "read_index", "write_index"]
