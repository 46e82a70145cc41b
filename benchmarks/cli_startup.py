"""CLI start-up: ``imgnav --help`` and ``imgnav --version`` against a bare ``python -c pass``.

Each is run as a user's shell runs it (a fresh process, output to a pipe) after one warm-up run;
the value is the median wall time of 5 runs, the ratio is against ``python -c pass`` of the same
interpreter. The command modules import only their options when loaded, so both should stay
within a few tenths of a second (issue 22: <= 0.4 s). Run alone: ``python benchmarks/run.py cli-startup``.
"""

from __future__ import annotations

import statistics
import subprocess
import sys
import time
from pathlib import Path

Row = tuple[str, str, float, float]
RUNS = 5


def _imgnav() -> list[str]:
    script = Path(sys.executable).with_name("imgnav")  # the console script, as a user calls it
    return [str(script)] if script.exists() else [sys.executable, "-m", "imgnav_cli.main"]


def _median_wall_s(command: list[str]) -> float:
    subprocess.run(command, capture_output=True, check=True)  # warm-up: bytecode and file caches
    times = []
    for _ in range(RUNS):
        t0 = time.perf_counter()
        subprocess.run(command, capture_output=True, check=True)
        times.append(time.perf_counter() - t0)
    return statistics.median(times)


def rows() -> list[Row]:
    bare = _median_wall_s([sys.executable, "-c", "pass"])
    helped = _median_wall_s([*_imgnav(), "--help"])
    version = _median_wall_s([*_imgnav(), "--version"])
    return [
        ("cli start-up", f"python -c pass, median of {RUNS}, s", bare, 1.0),
        ("cli start-up", f"imgnav --help, median of {RUNS}, s", helped, helped / bare),
        ("cli start-up", f"imgnav --version, median of {RUNS}, s", version, version / bare),
    ]
