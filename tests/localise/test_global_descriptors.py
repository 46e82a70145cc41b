"""Dense grid RootSIFT, the thumbnail and colour cues, and the dense retrieval index (issue 23, item 2)."""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import cv2
import h5py
import numpy as np
import pytest
from numpy.typing import NDArray

from imgnav.adapters.map_index import read_index, write_index
from imgnav.errors import LocalisationError
from imgnav.graph.features import SiftExtractor
from imgnav.graph.model import Features, MapGraph, Node, View
from imgnav.localise.global_descriptors import (
    colour_descriptor,
    dense_rootsift,
    dense_sift,
    grid_points,
    thumbnail_descriptor,
    valid_area,
    working_grey,
)
from imgnav.localise.index import QueryFeatures
from imgnav.localise.index_train import train_index
from imgnav.localise.localiser import Localiser
from imgnav.params import LocaliseParams, Params

PARAMS = LocaliseParams(dense_vocabulary_size=16, pca_dims=8)


def _scene(seed: int, size: tuple[int, int] = (320, 240)) -> NDArray[np.uint8]:
    """A textured colour image: smoothed noise blobs and a few rectangles, different for each seed."""
    rng = np.random.default_rng(seed)
    w, h = size
    img = cv2.resize(rng.integers(0, 255, (h // 8, w // 8, 3), dtype=np.uint8), (w, h), interpolation=cv2.INTER_CUBIC)
    for _ in range(6):
        x, y = int(rng.integers(0, w - 40)), int(rng.integers(0, h - 40))
        colour = tuple(int(c) for c in rng.integers(0, 255, 3))
        cv2.rectangle(img, (x, y), (x + int(rng.integers(10, 40)), y + int(rng.integers(10, 40))), colour, -1)
    return np.asarray(img, np.uint8)


def _graph(images: list[list[NDArray[np.uint8]]], jpeg: bool = True) -> MapGraph:
    sift = SiftExtractor(Params().features)
    graph = MapGraph(builder="sequence", sources=["test"])
    for n, views in enumerate(images):
        stored = []
        for j, img in enumerate(views):
            data = cv2.imencode(".jpg", img)[1].tobytes() if jpeg else b"\xff\xd8\xff\xd9"
            stored.append(View(f"f{n}-{j}", 0.8 * j, n * 10 + j, data, sift(img)))
        graph.nodes.append(Node(n, tuple(stored), None, n))
    return graph


def test_working_grey_keeps_the_aspect() -> None:
    assert working_grey(_scene(0), 160).shape == (120, 160)
    assert working_grey(_scene(0, (160, 120)), 160).shape == (120, 160)
    assert working_grey(cv2.cvtColor(_scene(0), cv2.COLOR_BGR2GRAY), 80).shape == (60, 80)


def test_valid_area_is_the_image_circle_when_the_corners_are_black() -> None:
    grey = working_grey(_scene(1), 160)
    assert valid_area(grey).all()
    fisheye = np.zeros_like(grey)
    cv2.circle(fisheye, (80, 60), 55, 255, -1)
    fisheye = np.where(fisheye > 0, np.maximum(grey, 20), 0).astype(np.uint8)
    area = valid_area(fisheye)
    assert area[60, 80] and not area[0, 0] and not area[119, 159]
    assert abs(int(area.sum()) - np.pi * 55**2) < 0.05 * np.pi * 55**2


def test_grid_points_are_spaced_inside_the_image_and_the_valid_area() -> None:
    pts = grid_points((120, 160), 4, 6.0)
    assert len(pts) == 39 * 29
    assert pts[:, 0].min() >= 3.0 and pts[:, 0].max() <= 156.0 and pts[:, 1].min() >= 3.0 and pts[:, 1].max() <= 116.0
    assert np.allclose(np.diff(np.unique(pts[:, 0])), 4.0)
    valid = np.zeros((120, 160), bool)
    valid[:, :80] = True
    assert (grid_points((120, 160), 4, 6.0, valid)[:, 0] < 80).all()
    assert len(grid_points((4, 4), 4, 6.0)) == 0


def test_dense_rootsift_is_one_unit_row_per_grid_point() -> None:
    grey = working_grey(_scene(2), 160)
    d = dense_rootsift(grey, 8, (6.0, 9.0))
    want = len(grid_points(grey.shape, 8, 6.0)) + len(grid_points(grey.shape, 8, 9.0))
    assert d.shape == (want, 128) and d.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(d, axis=1), 1.0, atol=1e-4)  # RootSIFT: sqrt of L1-normalised


def test_thumbnail_ignores_brightness_and_contrast_and_colour_is_unit() -> None:
    grey = working_grey(_scene(3), 160)
    t = thumbnail_descriptor(grey, 24, 12)
    brighter = np.clip(grey.astype(np.float32) * 0.6 + 40, 0, 255).astype(np.uint8)
    assert float(t @ thumbnail_descriptor(brighter, 24, 12)) > 0.99
    assert float(t @ thumbnail_descriptor(working_grey(_scene(4), 160), 24, 12)) < 0.5
    c = colour_descriptor(_scene(3))
    assert c.shape == (8 * 3 + 8,) and np.linalg.norm(c) == pytest.approx(1.0, abs=1e-5)


def test_dense_index_finds_a_smaller_copy_of_a_stored_view() -> None:
    images = [[_scene(10 * n + j) for j in range(2)] for n in range(4)]
    graph = _graph(images)
    index = train_index(graph, PARAMS)
    assert index.descriptor == "dense" and index.vectors.shape == (8, 8)
    for row, (n, j) in enumerate(index.keys):
        np.testing.assert_allclose(index.encode_view(graph.nodes[n].views[j]), index.vectors[row], atol=1e-4)
    loc = Localiser(graph, index, replace(Params(), localise=PARAMS))
    small = np.asarray(cv2.resize(images[2][1], (160, 120), interpolation=cv2.INTER_AREA), np.uint8)
    query = loc.features(small)
    assert isinstance(query, QueryFeatures) and loc.by_similarity(query)
    rows, sims = index.search(index.encode(query), 3)
    assert tuple(index.keys[rows[0]]) == (2, 1)  # with the centre crop's vector averaged in
    whole = replace(index, dense=replace(index.dense, query_crop=1.0))
    rows, sims = whole.search(whole.encode(query), 3)
    assert tuple(whole.keys[rows[0]]) == (2, 1) and sims[0] > 0.5 > sims[1]  # the whole image alone: near its view
    answer = loc.localise("q", query, 3)
    assert answer.best is not None and (answer.best.node, answer.best.view) == (2, 1)
    assert [c.similarity for c in answer.candidates] == sorted((c.similarity for c in answer.candidates), reverse=True)
    assert not loc.by_similarity(loc.features(images[2][1]))  # 320 wide: verified re-rank


def test_the_dense_vocabulary_learns_from_an_even_sample_of_the_views() -> None:
    graph = _graph([[_scene(n)] for n in range(4)])
    index = train_index(graph, replace(PARAMS, train_max_descriptors=200))  # 50 descriptors from each view
    assert index.descriptor == "dense" and index.centres.shape == (16, 128)
    np.testing.assert_allclose(index.encode_view(graph.nodes[3].views[0]), index.vectors[3], atol=1e-4)


def test_a_dense_index_needs_the_query_image() -> None:
    graph = _graph([[_scene(n)] for n in range(3)])
    index = train_index(graph, PARAMS)
    feats = graph.nodes[0].views[0].features
    with pytest.raises(LocalisationError, match="describes images"):
        index.encode(Features(feats.keypoints, feats.descriptors))


def test_views_without_images_fall_back_to_sift() -> None:
    graph = _graph([[_scene(n)] for n in range(3)], jpeg=False)
    index = train_index(graph, replace(PARAMS, vocabulary_size=8))
    assert index.descriptor == "sift"
    with pytest.raises(LocalisationError, match="descriptor must be one of"):
        train_index(graph, replace(PARAMS, descriptor="cnn"))


def test_the_map_file_keeps_the_descriptor_and_old_maps_read_as_sift(tmp_path: Path) -> None:
    graph = _graph([[_scene(n)] for n in range(3)])
    index = train_index(graph, replace(PARAMS, dense_vocabularies=2))
    assert index.vocabularies == 2 and index.centres.shape == (32, 128)
    for row, (n, j) in enumerate(index.keys):
        np.testing.assert_allclose(index.encode_view(graph.nodes[n].views[j]), index.vectors[row], atol=1e-4)
    path = tmp_path / "i.h5"
    with h5py.File(path, "w") as f:
        write_index(f.create_group("index"), index)
    with h5py.File(path, "r") as f:
        back = read_index(f["index"], path)
    assert back.descriptor == "dense" and back.dense == index.dense and back.vocabularies == 2
    np.testing.assert_allclose(back.vectors, index.vectors, atol=2e-3)  # stored as float16
    with h5py.File(path, "a") as f:
        del f["index"].attrs["descriptor"]
    with h5py.File(path, "r") as f:
        assert read_index(f["index"], path).descriptor == "sift"


def test_the_fast_dense_sift_is_opencvs_sift_on_the_grid() -> None:
    grey = working_grey(_scene(5), 160)
    fast, ref = dense_sift(grey, 6, (6.0, 9.0)), dense_rootsift(grey, 6, (6.0, 9.0))
    assert fast.shape == ref.shape and fast.dtype == np.float32
    np.testing.assert_allclose(np.linalg.norm(fast, axis=1), 1.0, atol=1e-4)
    assert float(np.mean(np.sum(fast * ref, axis=1))) > 0.95  # the same descriptor, up to the window's sampling
    nearest = np.argmax(fast @ ref.T, axis=1)  # RootSIFT rows are all positive: compare ranks, not cosines
    assert float(np.mean(nearest == np.arange(len(ref)))) > 0.7  # neighbours overlap: 6 px apart, 36 px cells
