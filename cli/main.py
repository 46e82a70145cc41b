"""The ``imgnav`` entry point: sub-command groups, --debug, logging, and error -> exit code mapping.

Exit codes: 0 ok; 1 bad input (one line on stderr); 2 usage; 3 partial data (the job finished
but data was lost or damaged); 70 a bug (traceback with --debug); 130 interrupted.

Start-up stays in tenths of a second: the command modules import only typer, the standard library
and light parts of imgnav when they are loaded (every ``--help`` and ``--version`` loads them all);
each command imports its own stack (OpenCV, numpy, networkx, h5py, mcap, ...) when it runs.

Logging (:mod:`imgnav_cli.logs`): warnings by default, ``-v`` info, ``-vv`` debug, or
``--log-level LEVEL``; on stderr, beside the progress bars.
"""

from __future__ import annotations

import sys
import traceback
from typing import Annotated

import typer

from imgnav import __version__
from imgnav.errors import ExitCode, ImgnavError

from .drive import drive_command
from .evaluate import app as eval_app
from .explore import explore_command
from .graph import app as graph_app
from .localise import localise_command, plan_command
from .logs import LEVELS, LogLevelError, configure_logging, level_from_options
from .perception import horizons_command, segment_command
from .render import err, print_problem
from .report import report_command
from .session import app as session_app
from .sim import app as sim_app

app = typer.Typer(
    name="imgnav",
    help="Image-based robot navigation: segment, horizons, graph, localise, plan and drive.",
    no_args_is_help=True,
    pretty_exceptions_enable=False,
    add_completion=False,
)
app.add_typer(session_app, name="session")
app.add_typer(sim_app, name="sim")
app.add_typer(graph_app, name="graph")
app.add_typer(eval_app, name="eval")
app.command("segment")(segment_command)
app.command("horizons")(horizons_command)
app.command("localise")(localise_command)
app.command("plan")(plan_command)
app.command("drive")(drive_command)
app.command("explore")(explore_command)
app.command("report")(report_command)

Verbose = Annotated[
    int,
    typer.Option("-v", "--verbose", count=True, show_default=False,
                 help="Log more on stderr: -v info, -vv debug (every robot line)."),
]  # fmt: skip
LogLevel = Annotated[
    str | None,
    typer.Option("--log-level", metavar="<level>", help=f"Log level by name ({', '.join(LEVELS)}; default warning); "
                 "wins over -v."),
]  # fmt: skip


def _version(value: bool) -> None:
    if value:
        print(f"imgnav {__version__}")
        raise typer.Exit()


@app.callback()
def _root(
    debug: Annotated[bool, typer.Option("--debug", help="Show tracebacks of unexpected errors.")] = False,
    version: Annotated[
        bool, typer.Option("--version", callback=_version, is_eager=True, help="Print the version and exit.")
    ] = False,
    verbose: Verbose = 0,
    log_level: LogLevel = None,
) -> None:
    """imgnav: free space, maps, localisation and homing from one pan-tilt camera and odometry."""
    try:
        level = level_from_options(verbose, log_level)
    except LogLevelError as error:
        print_problem("error", str(error))
        raise typer.Exit(int(ExitCode.USAGE)) from None
    configure_logging(level)


def main(argv: list[str] | None = None) -> None:
    """Run the CLI; every ImgnavError becomes one stderr line and its exit code."""
    args = sys.argv[1:] if argv is None else argv
    debug = "--debug" in args
    try:
        app(args=args, prog_name="imgnav")
    except ImgnavError as error:
        if debug:
            traceback.print_exc()
        print_problem("error", str(error))
        sys.exit(int(error.exit_code))
    except KeyboardInterrupt:
        err.print("interrupted")
        sys.exit(int(ExitCode.INTERRUPTED))
    except Exception as error:  # noqa: BLE001 - anything else is a bug: say so, one line or a traceback
        if debug:
            traceback.print_exc()
        else:
            name = type(error).__name__
            print_problem("internal error", f"{name}: {error} (a bug: rerun with --debug for a traceback)")
        sys.exit(int(ExitCode.BUG))


if __name__ == "__main__":
    main()
