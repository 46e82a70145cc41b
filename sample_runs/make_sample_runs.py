"""Regenerate the recorded sample runs bit for bit: ``make sample-runs``.

Each run is ``imgnav sim record`` with a fixed world, route and seed; the table in
``sample_runs/README.md`` lists them. Run from the repository root.
"""

from __future__ import annotations

import sys
from pathlib import Path

from imgnav.api.sim import RecordRequest, record_to_file
from imgnav.sim.render import SensorEffects

HERE = Path(__file__).resolve().parent
ROUTES = HERE / "routes"

DARKER = SensorEffects(exposure=0.75)  # the query run: same lab, other lighting
RUNS: dict[str, RecordRequest] = {
    "lab-teach": RecordRequest("lab", stops=200, seed=1, route=ROUTES / "lab-teach.csv"),
    "lab-query": RecordRequest("lab", stops=200, seed=2, route=ROUTES / "lab-query.csv", effects=DARKER),
    "corridor-t": RecordRequest("corridor-t", stops=200, seed=3, route=ROUTES / "corridor-t.csv"),
    "aibo-arena": RecordRequest("aibo-arena", stops=30, seed=4),
}


def main(names: list[str]) -> None:
    for name in names or list(RUNS):
        report = record_to_file(RUNS[name], HERE / f"{name}.mcap")
        size_mb = report.output.stat().st_size / 1e6
        print(f"{name}: {report.frames} frames, {report.stops} stops, {size_mb:.1f} MB -> {report.output.name}")


if __name__ == "__main__":
    main(sys.argv[1:])
