"""Logging for the ``imgnav`` command: the standard library's ``logging``, shown by rich on stderr.

The library logs through ``logging.getLogger(__name__)`` and never configures it; this module is
the one place that does, from the root options:

* default: warnings and errors only;
* ``-v``: also INFO; ``-vv`` (or more): also DEBUG, e.g. every line exchanged with the robot;
* ``--log-level LEVEL`` (debug, info, warning, error, critical; any case) sets the level by name
  and wins over ``-v``.

The level applies to imgnav's own loggers (``imgnav.*``, ``imgnav_cli.*``); other libraries show
their warnings and above. Log lines are written between tqdm's redraws, so a progress bar is not
torn by them, and through ``sys.stderr`` as it is when written, so that ``drive``'s live panel
(which takes over stderr) shows them above itself.
"""

from __future__ import annotations

import logging
import sys
from typing import IO, cast

LEVELS = ("debug", "info", "warning", "error", "critical")
_OWN_LOGGERS = ("imgnav", "imgnav_cli")


class LogLevelError(ValueError):
    """``--log-level`` names no level."""


def level_from_options(verbose: int, level_name: str | None) -> int:
    """The logging level the root options ask for.

    Args:
        verbose: how often ``-v`` was given (0: WARNING, 1: INFO, 2 or more: DEBUG).
        level_name: ``--log-level``'s value, or None; it wins over ``verbose``.

    Raises:
        LogLevelError: ``level_name`` is not one of :data:`LEVELS`.
    """
    if level_name is None:
        return (logging.WARNING, logging.INFO)[verbose] if verbose < 2 else logging.DEBUG
    if level_name.lower() not in LEVELS:
        msg = f"--log-level must be one of {', '.join(LEVELS)}; got '{level_name}'"
        raise LogLevelError(msg)
    return logging.getLevelNamesMapping()[level_name.upper()]


class _BarSafeStderr:
    """A text stream onto the current ``sys.stderr`` that writes between tqdm's redraws."""

    def write(self, text: str) -> int:
        from tqdm import tqdm

        tqdm.write(text, file=sys.stderr, end="")
        return len(text)

    def flush(self) -> None:
        sys.stderr.flush()

    def isatty(self) -> bool:
        return sys.stderr.isatty()


def configure_logging(level: int) -> None:
    """Send every log record at ``level`` or above (imgnav's; WARNING for other libraries) to stderr."""
    from rich.console import Console
    from rich.logging import RichHandler

    stream = _BarSafeStderr()
    # wide lines when stderr is a file or a pipe (CI logs), the terminal's width otherwise
    console = Console(file=cast(IO[str], stream), width=None if stream.isatty() else 160, highlight=False)
    handler = RichHandler(console=console, show_path=False, markup=False, rich_tracebacks=False, log_time_format="[%X]")
    handler.setFormatter(logging.Formatter("%(name)s: %(message)s"))
    logging.basicConfig(level=max(level, logging.WARNING), handlers=[handler], force=True)
    for name in _OWN_LOGGERS:
        logging.getLogger(name).setLevel(level)
