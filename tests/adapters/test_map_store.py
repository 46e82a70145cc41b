"""The HDF5 map store: exact round trips, the schema-1 layout, atomic writes and one-line errors."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import h5py
import numpy as np
import pytest
from graph_fixtures import assert_graphs_equal, descriptor_digest, synthetic_graph

from imgnav import __version__
from imgnav.adapters import map_schema, map_store
from imgnav.adapters.map_store import FeatureCompression, load_map, map_info, save_map
from imgnav.errors import MappingError
from imgnav.graph.model import Features, MapGraph, Node, NodeFlag, View


@pytest.fixture
def small_map(tmp_path: Path) -> tuple[MapGraph, Path]:
    graph = synthetic_graph(6, 3, 40, seed=5, n_edges=9)
    return graph, save_map(graph, tmp_path / "map.h5", tool_version="9.9.9")


def test_round_trip_is_exact(small_map: tuple[MapGraph, Path]) -> None:
    graph, path = small_map
    assert graph.nodes[1].odom is None and any(n.flags for n in graph.nodes)
    assert {e.kind for e in graph.edges.values()} == {"route", "loop", "recognised"}
    assert_graphs_equal(load_map(path), graph)


def test_round_trip_of_odd_values(tmp_path: Path) -> None:
    graph = synthetic_graph(3, 2, 5, seed=2)
    empty = Features(np.zeros((0, 6), np.float32), np.zeros((0, 128), np.uint8))
    odd_view = View("ünïcode/фрейм 1", -0.0, -5, b"", empty)
    graph.nodes[2] = Node(2, (odd_view, graph.nodes[2].views[0]), None, 2**62, source=1, flags={NodeFlag.STATION})
    graph.nodes[0] = Node(0, (), graph.nodes[0].odom, 0, source=0)
    graph.sources = []
    assert_graphs_equal(load_map(save_map(graph, tmp_path / "odd.h5")), graph)


@pytest.mark.parametrize("compression", list(FeatureCompression))
def test_every_compression_round_trips(tmp_path: Path, compression: FeatureCompression) -> None:
    graph = synthetic_graph(4, 2, 30, seed=1)
    assert_graphs_equal(load_map(save_map(graph, tmp_path / "m.h5", compression=compression)), graph)


def test_empty_graph_round_trips(tmp_path: Path) -> None:
    graph = MapGraph(builder="incremental", params_json='{"a": 1}')
    path = save_map(graph, tmp_path / "empty.h5")
    assert_graphs_equal(load_map(path), graph)
    info = map_info(path)
    assert (info.node_count, info.view_count, info.keypoint_count, info.edge_count) == (0, 0, 0, 0)


def test_layout_is_schema_1(small_map: tuple[MapGraph, Path]) -> None:
    graph, path = small_map
    n, v = len(graph.nodes), graph.view_count
    k = sum(n.keypoint_count for n in graph.nodes)
    with h5py.File(path, "r") as f:
        assert f.attrs["format"] == "imgnav-map" and f.attrs["schema_version"] == 1
        assert f.attrs["tool_version"] == "9.9.9" and json.loads(f.attrs["sources"]) == graph.sources
        assert f.attrs["params"] == graph.params_json and f.attrs["builder"] == graph.builder
        assert set(f) == {"nodes", "views", "features", "edges"}
        assert f["nodes/odom"].shape == (n, 3) and np.isnan(f["nodes/odom"][1]).all()
        assert f["nodes/node_id"].dtype == np.int32 and f["nodes/view_start"].dtype == np.int64
        assert f["views/jpeg"].shape == (v,) and f["views/kp_count"][()].sum() == k
        kp, desc = f["features/keypoints"], f["features/descriptors"]
        assert (kp.shape, kp.dtype, desc.shape, desc.dtype) == ((k, 6), np.float32, (k, 128), np.uint8)
        assert desc.chunks is not None and desc.compression is None
        assert f["edges/a"].shape == (len(graph.edges),)
        assert set(f["edges/kind"].asstr()[()]) == {"route", "loop", "recognised"}


def test_map_info_reads_the_header(small_map: tuple[MapGraph, Path]) -> None:
    graph, path = small_map
    info = map_info(path)
    assert info.schema_version == 1 and info.tool_version == "9.9.9" and info.builder == graph.builder
    assert info.sources == graph.sources and info.created_utc.endswith("Z")
    assert (info.node_count, info.view_count, info.edge_count) == (6, 18, len(graph.edges))
    assert info.keypoint_count == sum(n.keypoint_count for n in graph.nodes)
    assert info.file_size_bytes == path.stat().st_size


def test_tool_version_defaults_to_imgnav(tmp_path: Path) -> None:
    assert map_info(save_map(MapGraph(), tmp_path / "m.h5")).tool_version == __version__


def test_save_replaces_an_old_map(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    other = synthetic_graph(3, 1, 10, seed=8)
    save_map(other, path)
    assert descriptor_digest(load_map(path)) == descriptor_digest(other)
    assert sorted(p.name for p in path.parent.iterdir()) == ["map.h5"]


def test_old_map_survives_a_failed_write(small_map: tuple[MapGraph, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    graph, path = small_map
    before = path.read_bytes()

    def explode(*_args: object) -> None:
        raise RuntimeError("disk on fire")

    monkeypatch.setattr(map_schema, "_write_edges", explode)
    with pytest.raises(RuntimeError, match="disk on fire"):
        save_map(synthetic_graph(3, 1, 10, seed=9), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["map.h5"]
    assert_graphs_equal(load_map(path), graph)


def test_old_map_survives_a_failed_fsync(small_map: tuple[MapGraph, Path], monkeypatch: pytest.MonkeyPatch) -> None:
    _graph, path = small_map
    before = path.read_bytes()

    def refuse(*_args: object) -> None:
        raise OSError(5, "Input/output error")

    monkeypatch.setattr(map_store.os, "fsync", refuse)
    with pytest.raises(MappingError, match=r"cannot write map .*Input/output error; check the folder"):
        save_map(synthetic_graph(3, 1, 10, seed=9), path)
    assert path.read_bytes() == before
    assert sorted(p.name for p in path.parent.iterdir()) == ["map.h5"]


def test_save_into_a_missing_folder(tmp_path: Path) -> None:
    with pytest.raises(MappingError, match=r"cannot write map .*check the folder exists"):
        save_map(MapGraph(), tmp_path / "nope" / "m.h5")


def test_missing_file(tmp_path: Path) -> None:
    with pytest.raises(MappingError, match=r"map file .*gone\.h5 does not exist; .*'imgnav graph build'"):
        load_map(tmp_path / "gone.h5")
    with pytest.raises(MappingError, match="does not exist"):
        map_info(tmp_path / "gone.h5")
    with pytest.raises(MappingError, match="is a folder, not a map file"):
        load_map(tmp_path)


@pytest.mark.parametrize("content", [b"nodes,edges\n1,2\n", b""])
def test_not_an_hdf5_file(tmp_path: Path, content: bytes) -> None:
    path = tmp_path / "map.txt"
    path.write_bytes(content)
    for read in (load_map, map_info):
        with pytest.raises(MappingError, match=r"is not an HDF5 file; pass a map written by 'imgnav graph build'"):
            read(path)


@pytest.mark.parametrize(("attrs", "found"), [({}, "no 'format' attribute"), ({"format": "hloc"}, "format 'hloc'")])
def test_foreign_hdf5_file(tmp_path: Path, attrs: dict[str, str], found: str) -> None:
    path = tmp_path / "features.h5"
    with h5py.File(path, "w") as f:
        f.attrs.update(attrs)
        f["img_0001/keypoints"] = np.zeros((3, 2), np.float32)
    for read in (load_map, map_info):
        with pytest.raises(MappingError, match=f"is an HDF5 file but not an imgnav map \\({found}\\)") as err:
            read(path)
        assert "\n" not in str(err.value)


def test_other_schema_version(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    with h5py.File(path, "r+") as f:
        f.attrs["schema_version"] = 2
    want = ("schema version 2, this imgnav reads version 1; rebuild it with 'imgnav graph build' "
            "or upgrade imgnav")  # fmt: skip
    for read in (load_map, map_info):
        with pytest.raises(MappingError, match=want):
            read(path)


@pytest.mark.parametrize("fraction", [0.5, 0.9, 0.999])
def test_truncated_map(small_map: tuple[MapGraph, Path], fraction: float) -> None:
    _graph, path = small_map
    cut = path.with_name("cut.h5")
    data = path.read_bytes()
    cut.write_bytes(data[: int(len(data) * fraction)])
    with pytest.raises(MappingError, match=r"is truncated or corrupt \(.+\); rebuild it") as err:
        load_map(cut)
    assert "\n" not in str(err.value)


def test_missing_dataset_is_corrupt(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    with h5py.File(path, "r+") as f:
        del f["views/jpeg"]
    with pytest.raises(MappingError, match="is truncated or corrupt"):
        load_map(path)


def test_inconsistent_lengths_are_corrupt(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    with h5py.File(path, "r+") as f:
        short = f["edges/inliers"][:-1]
        del f["edges/inliers"]
        f["edges/inliers"] = short
    with pytest.raises(MappingError, match=r"/edges datasets disagree in length"):
        load_map(path)


def test_offsets_that_miss_the_features_are_corrupt(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    with h5py.File(path, "r+") as f:
        f["views/kp_count"][0] += 1
    with pytest.raises(MappingError, match="keypoint offsets do not cover"):
        load_map(path)


def test_unknown_edge_kind_asks_for_an_upgrade(small_map: tuple[MapGraph, Path]) -> None:
    _graph, path = small_map
    with h5py.File(path, "r+") as f:
        f["edges/kind"][0] = "teleport"
    with pytest.raises(MappingError, match=r"edge kind or pose source this imgnav does not know.*upgrade imgnav"):
        load_map(path)


def test_copy_of_a_map_loads(small_map: tuple[MapGraph, Path], tmp_path: Path) -> None:
    graph, path = small_map
    copy = shutil.copy(path, tmp_path / "copy.h5")
    assert_graphs_equal(load_map(Path(copy)), graph)
