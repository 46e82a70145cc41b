"""Batch processing: ``imgnav segment --floor-views`` over 8 sessions, ``--jobs 1`` against ``--jobs 2``.

The 8 sessions are copies of the 4 sample runs under two names each, one of them cut at 60%
(a truncated log): it must be reported and the other 7 complete. A second ``--jobs 2`` run into
the same folder must skip all 7 finished ones. Wall time of the whole command (start-up, the
pool's workers, writing every mask and overlay), as a user sees it; the ratio is against
``--jobs 1``. Run alone: ``python benchmarks/run.py batch``.
"""

from __future__ import annotations

import json
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path
from typing import Any

Row = tuple[str, str, float, float]
SAMPLES = Path(__file__).resolve().parents[1] / "sample_runs"
CUT = "corridor-t-2.mcap"  # the truncated one


def _sessions(folder: Path) -> None:
    for run in sorted(SAMPLES.glob("*.mcap")):
        for copy in (1, 2):
            target = folder / f"{run.stem}-{copy}.mcap"
            if target.name == CUT:
                data = run.read_bytes()
                target.write_bytes(data[: int(len(data) * 0.6)])
            else:
                shutil.copyfile(run, target)


def _children_cpu_s() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)  # the CLI and its pool's workers, once ended
    return usage.ru_utime + usage.ru_stime


def _segment(logs: Path, out: Path, jobs: int) -> tuple[float, float, dict[str, Any], int]:
    command = [sys.executable, "-m", "imgnav_cli.main", "segment", str(logs / "*.mcap"), "--floor-views",
               "-o", str(out), "--jobs", str(jobs), "--json"]  # fmt: skip
    cpu0, t0 = _children_cpu_s(), time.perf_counter()
    r = subprocess.run(command, capture_output=True, text=True, check=False)
    seconds, cpu = time.perf_counter() - t0, _children_cpu_s() - cpu0
    if r.returncode not in (0, 3):
        raise RuntimeError(r.stderr)
    return seconds, cpu, json.loads(r.stdout), r.returncode


def _machine_speedup() -> float:
    """How much faster two busy processes finish together than one after the other, right now.

    About 2 on an idle 2-core machine; near 1 when other work already takes the second core.
    """
    burn = [sys.executable, "-c", "sum(i * i for i in range(12_000_000))"]
    t0 = time.perf_counter()
    for _ in range(2):
        subprocess.run(burn, check=True)
    t1 = time.perf_counter()
    procs = [subprocess.Popen(burn) for _ in range(2)]
    for proc in procs:
        proc.wait()
    return (t1 - t0) / (time.perf_counter() - t1)


def _tally(report: dict[str, Any]) -> str:
    n = Counter(job["status"] for job in report["jobs"])
    return ", ".join(f"{n[s]} {s}" for s in ("done", "skipped", "failed") if n[s])


def _same_outputs(a: Path, b: Path) -> bool:
    def files(root: Path) -> dict[str, bytes]:
        return {str(p.relative_to(root)): p.read_bytes() for p in root.rglob("*.png")}

    return files(a) == files(b)


def rows() -> list[Row]:
    with tempfile.TemporaryDirectory(prefix="imgnav-batch-") as tmp:
        logs = Path(tmp) / "logs"
        logs.mkdir()
        _sessions(logs)
        machine = _machine_speedup()
        t1, cpu1, serial, _ = _segment(logs, Path(tmp) / "jobs1", 1)
        t2, cpu2, pooled, code = _segment(logs, Path(tmp) / "jobs2", 2)
        t3, _, rerun, _ = _segment(logs, Path(tmp) / "jobs2", 2)
        same = _same_outputs(Path(tmp) / "jobs1", Path(tmp) / "jobs2")
    failed = [job for job in pooled["jobs"] if job["status"] == "failed"]
    why = "truncated" if failed and "truncated" in failed[0]["reason"] else "?"
    reported = f"exit {code}: {Path(failed[0]['source']).name} {why}" if failed else "none failed"
    skipped = float(sum(job["status"] == "skipped" for job in rerun["jobs"]))
    frames = len(serial["frames"])
    return [
        ("batch segment 8 sessions", f"--jobs 1 wall s ({_tally(serial)})", t1, 1.0),
        ("batch segment 8 sessions", f"--jobs 2 wall s ({_tally(pooled)})", t2, t2 / t1),
        ("batch speed-up jobs 1 / 2", f"{t1:.1f} s / {t2:.1f} s, {frames} frames", t1 / t2, t2 / t1),
        ("batch cores busy", "--jobs 1: CPU s / wall s", cpu1 / t1, 1.0),
        ("batch cores busy", "--jobs 2: CPU s / wall s", cpu2 / t2, (cpu2 / t2) / (cpu1 / t1)),
        ("batch machine check", "2 busy procs: serial / together", machine, 1.0),
        ("batch failed inputs", reported, float(len(failed)), 1.0),
        ("batch rerun --jobs 2", f"skipped ({_tally(rerun)})", skipped, 1.0),
        ("batch rerun --jobs 2", "wall s", t3, t3 / t1),
        ("batch jobs 2 == jobs 1", "masks byte-identical (1: yes)", float(same), 1.0),
    ]
