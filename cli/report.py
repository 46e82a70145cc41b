"""``imgnav report``: a static HTML page of runs, maps and output folders (no script, readable offline).

Exit codes: 0 every input reported; 3 some inputs (or parts) could not be reported (one
``error:`` line each) but the page was written; 1 nothing could be reported.
"""

from __future__ import annotations

from pathlib import Path
from typing import Annotated

import typer
from rich.table import Table

from imgnav.errors import ExitCode

from .options import JsonFlag, ParamsFile
from .perception import _params
from .render import err, out, print_json, print_problem

Inputs = Annotated[list[Path], typer.Argument(help="Runs (.mcap), maps (.h5) and output folders; a run after a map "
                                              "is localised against it.", show_default=False)]  # fmt: skip
ReportDir = Annotated[Path, typer.Option("-o", "--output", help="Folder for index.html and its images.",
                                         show_default=False)]  # fmt: skip


def report_command(
    inputs: Inputs,
    output: ReportDir,
    overlays: Annotated[int, typer.Option("--overlays", min=0, help="Floor overlays shown per run.")] = 12,
    polar: Annotated[int, typer.Option("--polar", min=0, help="Polar plots shown per run.")] = 6,
    worst: Annotated[int, typer.Option("--worst", min=0, help="Worst frames shown per scored stage.")] = 3,
    no_eval: Annotated[bool, typer.Option("--no-eval", help="Skip the scores against ground truth.")] = False,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Summary, floor overlays, polar plots, maps, localisation, routes and scores, as one HTML page."""
    from imgnav.adapters.html_report import IMAGES_DIR, write_report
    from imgnav.api.report import ReportOptions, collect_report

    options = ReportOptions(_params(params), overlays, polar, worst, evaluate=not no_eval)
    report = collect_report(inputs, options, exclude=output / IMAGES_DIR,
                            on_step=lambda text: err.print(text) if err.is_terminal else None)  # fmt: skip
    for failure in report.failures:
        print_problem("error", failure.message)
    if not report.sections:
        raise typer.Exit(int(ExitCode.BAD_INPUT))
    page = write_report(report, output)
    if json:
        print_json({"report": page, "seconds": report.seconds, "failures": report.failures,
                    "sections": [{"kind": s.kind, "title": s.title, "summary": s.summary,
                                  "pictures": len(s.pictures)} for s in report.sections]})  # fmt: skip
    else:
        table = Table("section", "from", "result", "pictures", title=f"report of {len(report.inputs)} inputs")
        for s in report.sections:
            table.add_row(str(s.kind), s.title, s.summary, str(len(s.pictures)))
        out.print(table)
        print(f"wrote {page} ({sum(len(s.pictures) for s in report.sections)} pictures, {report.seconds:.1f} s)")
    if report.failures:
        raise typer.Exit(int(ExitCode.PARTIAL))
