"""SIGKILL a process that is saving a map: the map file must still open, holding the old or the new map whole."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import pytest
from graph_fixtures import assert_graphs_equal, descriptor_digest, synthetic_graph

from imgnav.adapters.map_store import load_map, save_map

TESTS = Path(__file__).resolve().parents[1]
MAP_A = {"n_nodes": 300, "n_views": 1, "n_kp": 300, "seed": 11}
MAP_B = {"n_nodes": 500, "n_views": 2, "n_kp": 300, "seed": 12}  # ~45 MB: a write takes ~0.1 s

# The child builds map B once, then saves it over and over, saying so before each save.
CHILD = """
import json
import sys
sys.path.insert(0, sys.argv[1])
from pathlib import Path
from graph_fixtures import synthetic_graph
from imgnav.adapters.map_store import save_map
graph = synthetic_graph(**json.loads(sys.argv[3]))
while True:
    print("writing", flush=True)
    save_map(graph, Path(sys.argv[2]))
"""

pytestmark = pytest.mark.skipif(sys.platform == "win32", reason="SIGKILL is POSIX")


def _kill_while_saving(path: Path, delay_s: float) -> int:
    child = subprocess.Popen(
        [sys.executable, "-c", CHILD, str(TESTS), str(path), json.dumps(MAP_B)],
        stdout=subprocess.PIPE,
        env={**os.environ, "OMP_NUM_THREADS": "1", "OPENBLAS_NUM_THREADS": "1"},
    )
    try:
        assert child.stdout is not None
        assert child.stdout.readline() == b"writing\n", "the child died before its first save"
        time.sleep(delay_s)
    finally:
        child.send_signal(signal.SIGKILL)
        child.wait(timeout=10)
        if child.stdout is not None:
            child.stdout.close()
    assert child.returncode == -signal.SIGKILL
    return child.pid


def test_sigkill_during_save_leaves_a_whole_map(tmp_path: Path) -> None:
    graph_a, graph_b = synthetic_graph(**MAP_A), synthetic_graph(**MAP_B)
    wanted = {(len(g.nodes), descriptor_digest(g)): g for g in (graph_a, graph_b)}
    path = tmp_path / "map.h5"
    rng = np.random.default_rng(2024)
    torn_writes = 0
    for delay_s in rng.uniform(0.0, 0.15, 5).tolist():
        save_map(graph_a, path)  # each round starts from A: an early kill must leave A
        pid = _kill_while_saving(path, delay_s)
        got = load_map(path)
        key = (len(got.nodes), descriptor_digest(got))
        assert key in wanted, f"killed after {delay_s:.3f} s: the map is neither A nor B"
        assert_graphs_equal(got, wanted[key])
        leftovers = {p.name for p in tmp_path.iterdir()} - {"map.h5"}
        assert leftovers <= {f".map.h5.tmp-{pid}"}, leftovers
        torn_writes += bool(leftovers)
        for name in leftovers:
            (tmp_path / name).unlink()
    assert torn_writes >= 1, "no kill landed inside a write; the test proved nothing"
