"""SeqSLAM: straight lines through a contrast-normalised difference matrix localise a repeated route.

Synthetic difference matrices (milliseconds), then one small map from lab-teach through
``localise --sequence`` (both methods give the same kind of answer).
"""

from __future__ import annotations

import dataclasses
import itertools
import json
from pathlib import Path

import numpy as np
import pytest
from cli_runner import imgnav
from numpy.typing import NDArray

from imgnav.errors import LocalisationError
from imgnav.localise.seqslam import (
    contrast_normalise,
    difference_matrix,
    frame_columns,
    line_scores,
    seqslam_nodes,
    speeds,
    window_of,
)
from imgnav.params import LocaliseParams

RUNS = Path(__file__).resolve().parents[2] / "sample_runs"
PARAMS = LocaliseParams()  # ds 10, R 10, speeds 0.5 .. 2.0 in 7 steps
F64 = NDArray[np.float64]


def _route(places: int, frames: int, speed: float, start: float, noise: float, seed: int) -> tuple[F64, F64]:
    """A query pass along the reference route at ``speed`` places per frame: D is 0.8 plus noise, 0.3 lower
    around the true place (a Gaussian of 0.7 places: neighbours look alike); returns D and the true places."""
    rng = np.random.default_rng(seed)
    truth = np.floor(start + speed * np.arange(frames) + 0.5)
    j = np.arange(places)[:, None]
    d = 0.8 + noise * rng.standard_normal((places, frames)) - 0.3 * np.exp(-0.5 * ((j - truth[None]) / 0.7) ** 2)
    return d, truth.astype(np.int64)


@pytest.mark.parametrize("speed", [1.0, 1.5])
def test_a_noisy_pass_is_localised_exactly_after_ds_frames(speed: float) -> None:
    d, truth = _route(120, 40, speed, 7.0, 0.09, seed=0)
    single = d.argmin(axis=0)
    assert (single != truth).mean() >= 0.2  # one frame alone is often wrong
    ds = PARAMS.seqslam_frames
    for causal in (True, False):
        nodes = np.array(seqslam_nodes(d, PARAMS, causal))
        np.testing.assert_array_equal(nodes[ds - 1 :], truth[ds - 1 :])
    smoothed = np.array(seqslam_nodes(d, PARAMS, causal=False))
    np.testing.assert_array_equal(smoothed, truth)  # the smoothed form sees ds frames from the start


def test_the_causal_answer_uses_only_past_frames() -> None:
    d, _truth = _route(80, 30, 1.0, 5.0, 0.09, seed=1)
    live = seqslam_nodes(d, PARAMS, causal=True)
    for k in (0, 4, 17, 29):
        assert seqslam_nodes(d[:, : k + 1], PARAMS, causal=True)[-1] == live[k]


def test_contrast_normalisation_stops_a_bright_stretch_winning() -> None:
    """References 60-79 match every query well (a feature-rich stretch); the pass itself is 10-39."""
    rng = np.random.default_rng(2)
    places, frames = 100, 30
    d = 0.8 + 0.02 * rng.standard_normal((places, frames))
    d[60:80] = 0.45 + 0.02 * rng.standard_normal((20, frames))
    truth = 10 + np.arange(frames)
    d[truth, np.arange(frames)] = 0.5
    sp, k = speeds(PARAMS), frames - 1
    centred = d - d.mean()  # a global shift only (so that off-route points, counted 0, are neutral here too)
    raw = int(np.argmin(line_scores(centred[:, k - 9 : k + 1], 9, sp)))
    assert 60 <= raw < 80  # without local normalisation the stretch wins
    normalised = line_scores(contrast_normalise(d, PARAMS.seqslam_window)[:, k - 9 : k + 1], 9, sp)
    assert int(np.argmin(normalised)) == truth[k]
    assert seqslam_nodes(d, PARAMS, causal=True)[PARAMS.seqslam_frames - 1 :] == truth[9:].tolist()


def test_contrast_normalise_is_a_local_z_score() -> None:
    rng = np.random.default_rng(3)
    d = rng.random((30, 4))
    dn = contrast_normalise(d, 10)
    for i in (0, 3, 15, 29):  # the window shifted inwards at the ends
        lo = min(max(i - 5, 0), 20)
        win = d[lo : lo + 10]
        np.testing.assert_allclose(dn[i], (d[i] - win.mean(axis=0)) / win.std(axis=0))
    flat = contrast_normalise(np.full((12, 3), 0.7), 10)  # std 0: guarded, all zero
    np.testing.assert_allclose(flat, 0.0, atol=1e-12)


def test_line_scores_follow_the_speeds() -> None:
    dn = np.zeros((20, 5))
    dn[[4, 6, 8, 10, 12], np.arange(5)] = -1.0  # a line at speed 2 ending at place 12
    sp = speeds(PARAMS)
    scores = line_scores(dn, 4, sp)
    assert int(np.argmin(scores)) == 12 and scores[12] == pytest.approx(-1.0)
    scores = line_scores(dn, 4, np.array([1.0]))  # speed 1 alone misses most of it
    assert scores[12] == pytest.approx(-0.2)
    half = line_scores(dn, 4, np.array([1.5]))  # 12 - 1.5 = 10.5: interpolated between 10 and 11
    assert half[12] == pytest.approx(-(1 + 0 + 0.5 + 0 + 0) / 5)


def test_fewer_frames_than_ds_use_what_is_there() -> None:
    d, truth = _route(50, 3, 1.0, 20.0, 0.0, seed=4)  # 3 frames, ds 10
    assert window_of(2, 3, 10, causal=True) == (0, 3) and window_of(1, 3, 10, causal=False) == (0, 3)
    assert window_of(15, 40, 10, causal=True) == (6, 16) and window_of(15, 40, 10, causal=False) == (10, 20)
    for causal in (True, False):
        assert seqslam_nodes(d, PARAMS, causal) == list(truth)


def test_a_route_shorter_than_the_window() -> None:
    d = np.full((4, 6), 0.9)
    truth = [0, 1, 1, 2, 3, 3]
    d[truth, np.arange(6)] = 0.2  # speed about 0.6
    assert seqslam_nodes(d, PARAMS, causal=True)[-1] == 3
    assert seqslam_nodes(d, PARAMS, causal=False) == truth
    one = seqslam_nodes(np.array([[0.3, 0.5]]), PARAMS, causal=True)  # one place: always it
    assert one == [0, 0]
    assert seqslam_nodes(np.zeros((0, 3)), PARAMS, True) == [] and seqslam_nodes(np.zeros((5, 0)), PARAMS, True) == []


def test_bad_parameters_raise() -> None:
    d = np.zeros((5, 5))
    for bad in ({"seqslam_frames": 0}, {"seqslam_window": 0}, {"seqslam_speeds": 0},
                {"seqslam_min_speed": 3.0}):  # fmt: skip
        with pytest.raises(LocalisationError, match="seqslam"):
            seqslam_nodes(d, dataclasses.replace(PARAMS, **bad), causal=True)
    assert speeds(dataclasses.replace(PARAMS, seqslam_speeds=1)).tolist() == [0.5]
    np.testing.assert_allclose(speeds(PARAMS), [0.5, 0.75, 1.0, 1.25, 1.5, 1.75, 2.0])


def test_difference_matrix_takes_each_nodes_best_view() -> None:
    rng = np.random.default_rng(5)
    vectors = rng.standard_normal((7, 8)).astype(np.float32)
    vectors /= np.linalg.norm(vectors, axis=1, keepdims=True)
    keys = np.array([(2, 0), (0, 0), (0, 1), (2, 1), (0, 2), (3, 0), (3, 1)], np.int64)  # node 1 has no views
    queries = vectors[[1, 5]] * 0.5 + vectors[[3, 6]] * 0.5
    queries /= np.linalg.norm(queries, axis=1, keepdims=True)
    d = difference_matrix(queries, vectors, keys, 4)
    sims = vectors @ queries.T
    for node in (0, 2, 3):
        np.testing.assert_allclose(d[node], 1.0 - sims[keys[:, 0] == node].max(axis=0), atol=1e-6)
    np.testing.assert_allclose(d[1], d[[0, 2, 3]].max(axis=0))  # a node the index lacks: the worst
    np.testing.assert_allclose(frame_columns(d, [1, 1]), d)
    np.testing.assert_allclose(frame_columns(d, [2])[:, 0], d.mean(axis=1))
    assert difference_matrix(queries, vectors[:0], keys[:0], 4).shape == (4, 2)


@pytest.fixture(scope="module")
def small_map(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path]:
    """A map of the first 6 stops of lab-teach (their zero-tilt panoramas, 48 views; about 8 s), and a query
    run of two views a stop (pano0 and pano4, the stop's odometry: one SeqSLAM frame) from the same stops."""
    from imgnav.adapters.mcap import ImageFormat, SessionWriter, open_session
    from imgnav.api.graph import build_map

    folder = tmp_path_factory.mktemp("seqslam")
    run, queries = folder / "lab-6.mcap", folder / "lab-6-queries.mcap"
    frames = itertools.islice(open_session(RUNS / "lab-teach.mcap").frames(), 66)
    with SessionWriter(run, image_format=ImageFormat.JPEG) as out, SessionWriter(queries) as q:
        for f in frames:
            if f.head is not None and abs(f.head.tilt_rad) < 0.01:
                out.write_frame(f)
                if f.frame_id.endswith(("pano0", "pano4")):
                    q.write_frame(f)
    report = build_map([run], folder / "lab-6.h5")
    assert report.nodes == 6, report
    return report.output, queries


def test_seqslam_answers_like_the_hmm_on_a_real_map(small_map: tuple[Path, Path]) -> None:
    """The map's own stops as the query pass: both methods answer each view with its stop's node."""
    from imgnav.api.localise import LocaliseOptions, QueryAnswer, localise_with, open_localiser

    map_path, run = small_map
    loc = open_localiser(map_path)
    reports = {(m, c): localise_with(loc, map_path, [run], LocaliseOptions(sequence=True, causal=c, sequence_method=m))
               for m in ("hmm", "seqslam") for c in (False, True)}  # fmt: skip
    hmm = reports["hmm", False]
    assert len(hmm.answers) == 12
    for (method, causal), rep in reports.items():
        assert rep.mode == "image + sequence" + {("hmm", False): "", ("hmm", True): " (causal)",
                                                 ("seqslam", False): " (seqslam)",
                                                 ("seqslam", True): " (seqslam, causal)"}[method, causal]  # fmt: skip
        assert [type(a) for a in rep.answers] == [QueryAnswer] * 12
        assert [a.node for a in rep.answers] == [i // 2 for i in range(12)], (method, causal)
        for a, h in zip(rep.answers, hmm.answers, strict=True):
            assert a.query == h.query and a.localised and a.frame_id is not None
            assert (a.frame_id, a.score, a.candidates) == (h.frame_id, h.score, h.candidates)  # the same answer
            assert a.frame_id.startswith(f"{a.node:04d}-pano") and a.candidates[0].frame_id == a.frame_id
            assert a.latency_ms > 0
    with pytest.raises(LocalisationError, match="sequence method"):
        localise_with(loc, map_path, [run], LocaliseOptions(sequence=True, sequence_method="viterbi"))


def test_the_cli_option(small_map: tuple[Path, Path]) -> None:
    map_path, run = small_map
    r = imgnav("localise", map_path, run, "--sequence", "--sequence-method", "seqslam", "--causal", "--json")
    assert r.returncode == 0, r.stderr
    report = json.loads(r.stdout)
    assert report["mode"] == "image + sequence (seqslam, causal)"
    assert [a["node"] for a in report["answers"]] == [i // 2 for i in range(12)]
    bad = imgnav("localise", map_path, run, "--sequence", "--sequence-method", "viterbi")
    assert bad.returncode == 2 and "viterbi" in bad.stderr
