"""What every batch command prints at the end: the summary table, the error lines, the exit code."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import typer
from rich.table import Table

from imgnav.errors import ExitCode

from .render import out, print_problem

if TYPE_CHECKING:
    from imgnav.api.batch_runner import JobRow


def print_batch_summary(rows: Sequence[JobRow]) -> None:
    """One row per input: status (done, skipped, failed), frames, seconds and the reason."""
    from imgnav.api.batch import JobStatus

    style = {JobStatus.DONE: "green", JobStatus.SKIPPED: "dim", JobStatus.FAILED: "bold red"}
    table = Table("input", "status", "frames", "seconds", "reason", title="batch", title_justify="left")
    for row in rows:
        status = f"[{style[row.status]}]{row.status}[/]"
        table.add_row(row.source, status, str(row.frames), f"{row.seconds:.1f}", row.reason)
    out.print(table)


def counts_line(rows: Sequence[JobRow]) -> str:
    """``8 inputs: 5 done, 2 skipped (finished before), 1 failed``."""
    from imgnav.api.batch import JobStatus

    n = {s: sum(r.status is s for r in rows) for s in JobStatus}
    return (f"{len(rows)} inputs: {n[JobStatus.DONE]} done, {n[JobStatus.SKIPPED]} skipped (finished before), "
            f"{n[JobStatus.FAILED]} failed")  # fmt: skip


def finish_batch(failure_lines: Sequence[str], code: ExitCode) -> None:
    """One ``error:`` line per failure on stderr, then exit with the batch's code (0: return)."""
    for line in failure_lines:
        print_problem("error", line)
    if code is not ExitCode.OK:
        raise typer.Exit(int(code))
