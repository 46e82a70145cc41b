"""``imgnav drive``: run exploration live against a robot over the serial driver, recording to MCAP.

Exit codes: 0 done; 1 bad input (a port or camera that cannot be opened, a missing calibration);
the link or the camera failing mid-run is one ``error:`` line, exit 1, the robot stopped and the
recording so far finalised; 130 on Ctrl-C (the robot is stopped first).
"""

from __future__ import annotations

import math
from enum import StrEnum
from pathlib import Path
from typing import Annotated

import typer
from rich.live import Live
from rich.table import Table

from imgnav.adapters.config_files import load_calibration, load_robot_profile
from imgnav.api.drive import DriveRequest, DriveStatus, drive
from imgnav.control.explore import ExplorePolicy
from imgnav.session import RobotProfile

from .options import JsonFlag, ParamsFile
from .perception import _params
from .render import err, print_json


class Action(StrEnum):
    EXPLORE = "explore"
    GOTO = "goto"
    HOME = "home"


def _panel(status: DriveStatus | None) -> Table:
    table = Table("drive", "", title="imgnav drive", show_header=False)
    if status is None:
        table.add_row("status", "connecting")
        return table
    o = status.odom
    table.add_row("pose (odometry)", f"x {o.x_m:+.2f} m  y {o.y_m:+.2f} m  yaw {math.degrees(o.yaw_rad):+.0f} deg")
    table.add_row("action", status.action)
    table.add_row("frames", str(status.frames))
    table.add_row("motions", str(status.motions))
    table.add_row("elapsed", f"{status.elapsed_s:.0f} s")
    return table


def drive_command(
    action: Annotated[Action, typer.Argument(help="explore (goto and home: in the simulator for now).")],
    port: Annotated[str, typer.Option("--port", help="Robot serial device or pyserial URL.", show_default=False)],
    camera: Annotated[str, typer.Option("--camera", help="Camera: device index, file or URL.", show_default=False)],
    calib: Annotated[Path, typer.Option("--calib", help="Camera calibration (camera_info or OpenCV YAML).",
                                        show_default=False)],
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML (camera height).")] = None,
    map_file: Annotated[Path | None, typer.Option("--map", help="Map to write (explore).")] = None,
    record: Annotated[Path | None, typer.Option("--record", help="Record everything to this MCAP.")] = None,
    max_stops: Annotated[int | None, typer.Option("--max-stops", min=1, help="Bound the run.")] = None,
    policy: Annotated[ExplorePolicy, typer.Option("--policy", help="frontier ([S08]) or random ([M07]).")] = (
        ExplorePolicy.FRONTIER
    ),
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Explore live: [S08] Algorithm 1 over the serial driver, the map and a full MCAP recording written."""
    profile = load_robot_profile(robot) if robot is not None else RobotProfile()
    request = DriveRequest(port, camera, load_calibration(calib), profile, action.value, map_file, record, max_stops,
                           policy, _params(params))  # fmt: skip
    with Live(_panel(None), console=err, refresh_per_second=4, transient=True) as live:
        report = drive(request, on_status=lambda s: live.update(_panel(s)))
    if json:
        print_json(report)
        return
    print(f"{report.action}: {report.stops} stops, {report.nodes} nodes, {report.travelled_m:.1f} m, "
          f"{report.collisions} collisions, ended: {report.reason}; {report.frames} frames in {report.seconds:.0f} s")
    for path, what in ((report.map_path, "map"), (report.record, "recording")):
        if path is not None:
            print(f"wrote {what} {path}")
