"""``imgnav session``: inspect, import and recover MCAP sessions.

``session info`` is a batch command: many sessions (paths or globs), ``--jobs N``, a summary.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from imgnav.errors import ExitCode

from .batch import finish_batch, print_batch_summary
from .options import CalibTopic, HeadTopic, ImageTopic, Jobs, JsonFlag, McapPath, OdomTopic, OutPath
from .progress import progress_bar
from .render import err, print_json, print_session_info

if TYPE_CHECKING:
    from imgnav.adapters.mcap import TopicSelection

app = typer.Typer(help="Inspect, import and recover MCAP sessions.", no_args_is_help=True)


@app.command("info")
def info_command(
    paths: Annotated[list[Path], typer.Argument(help="MCAP sessions (paths or globs).", show_default=False)],
    json: JsonFlag = False,
    image_topic: ImageTopic = None,
    calib_topic: CalibTopic = None,
    odom_topic: OdomTopic = None,
    head_topic: HeadTopic = None,
    jobs: Jobs = 1,
) -> None:
    """Summarise logs: duration, topics with type, count and rate, images, calibration, damage.

    Exits 3 when a file is truncated or corrupt (what is damaged is said on stderr). With several
    sessions, a summary table follows their summaries.
    """
    from imgnav.adapters.batch_files import expand_inputs
    from imgnav.adapters.mcap import TopicSelection
    from imgnav.api.batch import executor_for
    from imgnav.api.session import session_info_batch

    selection = TopicSelection(image_topic, calib_topic, odom_topic, head_topic)
    expanded = expand_inputs(paths)
    if len(expanded) == 1:
        _info_one(expanded[0], selection, json)
        return
    with progress_bar("check", unit="session") as progress:
        report = session_info_batch(expanded, selection, executor_for(jobs), progress)
    if json:
        print_json(report)
    else:
        for info in report.sessions:
            print_session_info(info)
        print_batch_summary(report.jobs)
    if any(info.damage is not None for info in report.sessions):
        err.print("run 'imgnav session recover DAMAGED.mcap -o FIXED.mcap' to salvage the intact chunks")
    finish_batch(report.unreadable, report.exit_code)


def _info_one(path: Path, selection: TopicSelection, json: bool) -> None:
    from imgnav.api.session import session_info

    with progress_bar("check") as progress:
        info = session_info(path, selection, on_progress=progress)
    if json:
        print_json(info)
    else:
        print_session_info(info)
    if info.damage is not None:
        if json:
            err.print(f"damaged: {info.damage.describe()}")
        err.print(f"run 'imgnav session recover {path} -o FIXED.mcap' to salvage the intact chunks")
        raise typer.Exit(int(ExitCode.PARTIAL))


@app.command("import")
def import_command(
    folder: Annotated[Path, typer.Argument(help="Folder of images, taken in name order.", show_default=False)],
    output: OutPath,
    calib: Annotated[Path | None, typer.Option("--calib", help="ROS camera_info YAML or OpenCV YAML.")] = None,
    poses: Annotated[
        Path | None, typer.Option("--poses", help="CSV: frame_id,x_m,y_m,yaw_rad[,stamp_ns,pan_rad,tilt_rad].")
    ] = None,
    rate: Annotated[float, typer.Option("--rate", help="Frame rate (Hz) when the CSV gives no stamps.")] = 10.0,
    json: JsonFlag = False,
) -> None:
    """Turn a folder of images into a session; each frame keeps its file stem as frame id."""
    from imgnav.api.session import import_session

    with progress_bar("import", unit="frame") as progress:
        report = import_session(folder, output, calib, poses, rate, on_progress=progress)
    if json:
        print_json(report)
        return
    print(f"wrote {report.frames} frames ({report.with_pose} with a pose) to {report.output}")
    if report.unmatched_pose_rows:
        rows = report.unmatched_pose_rows
        err.print(f"warning: {len(rows)} pose rows name no image, e.g. '{rows[0]}'")


@app.command("recover")
def recover_command(broken: McapPath, output: OutPath, json: JsonFlag = False) -> None:
    """Salvage every message of every intact chunk of a truncated or corrupt file.

    Rebuilds the index and summary. Exits 3 when any message was lost.
    """
    from imgnav.api.session import recover

    with progress_bar("recover") as progress:
        report = recover(broken, output, on_progress=progress)
    if json:
        print_json(report)
    elif report.damage is None:
        print(f"{broken} is intact; copied {report.messages_written} messages to {report.output}")
    else:
        print(f"recovered {report.messages_written} messages to {report.output}")
        err.print(f"damage: {report.damage.describe()}")
    if report.anything_lost:
        raise typer.Exit(int(ExitCode.PARTIAL))
