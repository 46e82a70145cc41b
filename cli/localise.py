"""``imgnav localise`` and ``imgnav plan``: place recognition on the map and routes over it.

Exit codes: 0 done; 1 bad input (a missing or foreign map, a map without an index, an unknown
node, an image that is not localised, no route); 3 some queries failed but others were answered.
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from .batch import counts_line, finish_batch, print_batch_summary
from .options import Jobs, JsonFlag, ParamsFile
from .perception import _params
from .progress import frame_counter, progress_bar
from .render import out, print_json

if TYPE_CHECKING:
    from imgnav.api.localise import LocaliseReport

MapArg = Annotated[Path, typer.Argument(help="A map from 'imgnav graph build'.", show_default=False)]
TopK = Annotated[int, typer.Option("--top-k", min=1, help="Candidates listed per query.")]
Sequence = Annotated[bool, typer.Option("--sequence", help="Use the queries' order (HMM over the graph).")]
Causal = Annotated[bool, typer.Option("--causal", help="With --sequence: only past queries (live use).")]


class SequenceMethod(StrEnum):
    HMM = "hmm"
    SEQSLAM = "seqslam"


SequenceMethodOption = Annotated[SequenceMethod, typer.Option(
    "--sequence-method", help="With --sequence: hmm (over the graph's edges) or seqslam (straight lines along the "
    "node order, for a query that retraces the map's route). The default stays hmm until the hard benchmark "
    "has measured both.")]  # fmt: skip
Panorama = Annotated[bool, typer.Option("--panorama", help="Localise each stop's views together.")]


class Weights(StrEnum):
    S08 = "s08"
    M07 = "m07"


def localise_command(
    map_file: MapArg,
    queries: Annotated[list[Path], typer.Argument(help="Query images, folders or MCAP sessions; globs are expanded.",
                                                  show_default=False)],
    top_k: TopK = 5,
    sequence: Sequence = False,
    causal: Causal = False,
    sequence_method: SequenceMethodOption = SequenceMethod.HMM,
    panorama: Panorama = False,
    png: Annotated[Path | None, typer.Option("--png", help="Folder for query|match pictures ([S08] Fig. 8).")] = None,
    params: ParamsFile = None,
    jobs: Jobs = 1,
    json: JsonFlag = False,
) -> None:
    """The stored image (and node) with most verified SIFT matches to each query ([M07] Eq. 4, [S08] II-D)."""
    from imgnav.adapters.batch_files import expand_inputs
    from imgnav.api.batch import executor_for
    from imgnav.api.localise import LocaliseOptions, localise_inputs
    from imgnav.api.localise_batch import localise_batch, runs_as_jobs

    options = LocaliseOptions(top_k, sequence, causal, panorama, _params(params), sequence_method.value)
    inputs = expand_inputs(queries)
    if runs_as_jobs(inputs, options):
        with progress_bar("localise", unit="input") as progress:
            report = localise_batch(map_file, inputs, options, png, executor_for(jobs), progress)
    else:
        with frame_counter("localise") as tick:
            report = localise_inputs(map_file, inputs, options, png, on_frame=tick)
    if json and report.answers:
        print_json(report)
    elif report.answers:
        _print_answers(report, png)
    if report.jobs and not json:
        print_batch_summary(report.jobs)
        print(counts_line(report.jobs))
    finish_batch([f.message for f in report.failures], report.exit_code)


def _print_answers(report: LocaliseReport, png: Path | None) -> None:
    table = Table("query", "node", "stored image", "score", "matches", "top candidates", title=f"{report.mode}")
    for a in report.answers:
        cands = ", ".join(f"{c.node}:{c.score}" for c in a.candidates)
        node = str(a.node) if a.localised else f"not localised ({a.score})"
        table.add_row(a.query, node, a.frame_id or "-", str(a.score), str(a.matches), cands)
    out.print(table)
    done = sum(a.localised for a in report.answers)
    print(f"{done} of {len(report.answers)} queries localised; median {report.median_latency_ms:.1f} ms "
          "per query after feature extraction")  # fmt: skip
    if report.pictures:
        print(f"wrote {len(report.pictures)} pictures to {png}")


def plan_command(
    map_file: MapArg,
    start: Annotated[str, typer.Option("--from", help="NODE id, stored frame id or image file.", show_default=False)],
    goal: Annotated[str, typer.Option("--to", help="NODE, stored frame id, image file, or 'station'.",
                                      show_default=False)],
    weights: Annotated[Weights, typer.Option("--weights", help="s08 (travel time) or m07 (learned).")] = Weights.S08,
    png: Annotated[Path | None, typer.Option("--png", help="Draw the route on the map.")] = None,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Dijkstra over the edge weights ([S08] II-D, [M07] III-C); images are localised first."""
    from imgnav.api.localise import plan_route

    report = plan_route(map_file, start, goal, weights.value, _params(params), png)
    if json:
        print_json(report)
        return
    r = report.route
    print(f"{report.start} -> {report.goal}: {len(r.nodes)} waypoints, cost {r.cost:.1f} ({r.weights}), "
          f"length {r.length_m:.2f} m, planned in {report.seconds * 1e3:.1f} ms")  # fmt: skip
    for node, frames in zip(r.nodes, report.frame_ids, strict=True):
        print(f"  node {node}: {', '.join(frames[:3])}{' ...' if len(frames) > 3 else ''}")
    if report.picture is not None:
        print(f"wrote {report.picture}")


