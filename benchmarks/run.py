"""``make bench``: every benchmark table; each row's ratio is against a baseline of the same run.

Sections: the session layer (``session_io.py``), the simulator (``sim_render.py``), perception
(``perception.py``), the map file (``map_store.py``), map building (``graph_build.py``),
localisation (``localise_bench.py``; the hard simulated low-resolution set, ``localise_hard.py``),
batch processing (``batch_bench.py``) and the CLI's start-up (``cli_startup.py``);
``python benchmarks/run.py perception`` runs one section.
"""

from __future__ import annotations

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
import batch_bench
import cli_startup
import graph_build
import localise_bench
import localise_hard
import map_store
import perception
import plan_bench
import session_io
import sim_render


def main() -> None:
    print(f"{'benchmark':<28} {'variant':<36} {'value':>9} {'ratio':>7}")
    sections = {"session": session_io, "sim": sim_render, "perception": perception, "map": map_store,
                "graph": graph_build, "plan": plan_bench, "localise": localise_bench,
                "localise-hard": localise_hard, "batch": batch_bench, "cli-startup": cli_startup}  # fmt: skip
    chosen = sys.argv[1:] or list(sections)
    for name in chosen:
        section = sections[name]
        for row, variant, value, ratio in section.rows():
            print(f"{row:<28} {variant:<36} {value:>9.4f} {ratio:>7.2f}", flush=True)


if __name__ == "__main__":
    main()
