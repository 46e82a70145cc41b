"""Turn reports into rich tables (stdout) or JSON; diagnostics go to stderr."""

from __future__ import annotations

import dataclasses
import enum
import json
import math
import sys
from datetime import UTC, datetime
from pathlib import Path
from typing import TYPE_CHECKING, Any

from rich.console import Console
from rich.table import Table
from rich.text import Text

if TYPE_CHECKING:
    from imgnav.session import SessionInfo

# wide tables when piped (CI logs, files); the terminal's width otherwise
out = Console(highlight=False, width=None if sys.stdout.isatty() else 160)
# messages carry paths and topics that may contain [brackets]: no markup on stderr
err = Console(stderr=True, highlight=False, soft_wrap=True, markup=False)


def print_problem(label: str, text: str) -> None:
    """One diagnostic line on stderr: a red label, then the message as it is."""
    err.print(Text.assemble((f"{label}: ", "bold red"), text))


def _plain(value: Any) -> Any:
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return {f.name: _plain(getattr(value, f.name)) for f in dataclasses.fields(value)}
    if isinstance(value, enum.Enum):
        return value.value
    if isinstance(value, dict):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, Path):
        return str(value)
    np = sys.modules.get("numpy")  # not imported yet: no value can be an array (and start-up stays fast)
    if np is not None and isinstance(value, np.ndarray):
        return value.tolist()
    if np is not None and isinstance(value, np.generic):
        return value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def print_json(value: Any) -> None:
    """Print a report as JSON (dataclasses, enums, paths and arrays converted)."""
    print(json.dumps(_plain(value), indent=2))


def _time(stamp_ns: int | None) -> str:
    if stamp_ns is None:
        return "-"
    return datetime.fromtimestamp(stamp_ns / 1e9, tz=UTC).isoformat(timespec="milliseconds")


def _yes(flag: bool) -> str:
    return "[green]yes[/]" if flag else "[dim]no[/]"


def print_session_info(info: SessionInfo) -> None:
    """A ``ros2 bag info``-like summary of a log."""
    head = Table.grid(padding=(0, 2))
    head.add_column(style="bold")
    head.add_column()
    size = f"{info.image_size[0]}x{info.image_size[1]}" if info.image_size else "-"
    for label, value in (
        ("File", info.path),
        ("Profile", info.profile or "-"),
        ("Library", info.library or "-"),
        ("Duration", f"{info.duration_s:.3f} s"),
        ("Start", _time(info.start_ns)),
        ("End", _time(info.end_ns)),
        ("Messages", str(info.message_count)),
        ("Chunks", f"{info.chunk_count} ({', '.join(c or 'none' for c in info.compression) or 'unchunked'})"),
        ("Images", f"{info.image_topic or '-'}  {size}  {info.image_encoding or ''}".rstrip()),
        ("Calibration", _yes(info.has_calibration)),
        ("Odometry", _yes(info.has_odometry)),
        ("Head angles", _yes(info.has_head_angles)),
        ("Ground truth", _yes(info.has_ground_truth)),
    ):
        head.add_row(label, value)
    out.print(head)
    table = Table(title="Topics", title_justify="left")
    for col in ("topic", "type", "encoding"):
        table.add_column(col)
    for col in ("count", "rate"):
        table.add_column(col, justify="right")
    for t in info.topics:
        table.add_row(t.topic, t.message_type, t.message_encoding, str(t.count), f"{t.rate_hz:.2f} Hz")
    out.print(table)
    if info.damage is not None:
        print_problem("damaged", info.damage.describe())
