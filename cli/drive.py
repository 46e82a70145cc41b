"""``imgnav drive``: explore, go to a place, or home, live against a robot over the serial driver.

``imgnav drive ACTION [TARGET] --port PORT --camera SOURCE --calib CALIB [--robot PROFILE] [--map MAP.h5]
[--record RUN.mcap]``:

* ``explore``: [S08] Alg. 1; writes the map to ``--map`` (optional) and stops after ``--max-stops``.
* ``goto TARGET --map MAP.h5``: TARGET is a node id of the map or an image of the place (localised
  against the map first); localise, plan, servo along the route ([S08] II-D).
* ``home --map MAP.h5``: [M07] III-C homing to the station nodes and the marker; the map is saved
  back (atomically) with the edge weights learned on the way.

A live status panel on stderr (when it is a terminal) shows the pose, the current action (goto and
home: the waypoint, k of n), the nodes and, exploring, the frontiers left.

Exit codes: 0 done (explored, arrived, docked); 1 bad input (a port or camera that cannot be opened,
a missing calibration or map, an image not on the map); the link or the camera failing mid-run is
one ``error:`` line, exit 1, the robot stopped and the recording so far finalised; 2 usage (goto
without a TARGET, a TARGET for explore or home, goto or home without ``--map``); 4 stopped short of
the goal (goto: not arrived, home: not docked; the result and the reason on stdout, home's map still
saved); 130 on Ctrl-C (the robot is stopped first).
"""

from __future__ import annotations

import math
from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from imgnav.errors import ExitCode

from .options import JsonFlag, ParamsFile, Policy, robot_model
from .perception import _params
from .render import err, print_json

if TYPE_CHECKING:
    from imgnav.api.drive import DriveReport, DriveStatus

# imgnav.api.drive.DEFAULT_MARKER, copied so that the option needs no import of the drive stack
# (tests/cli/test_startup.py keeps the two equal)
DEFAULT_MARKER = "aibo-arena"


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
    table.add_row("nodes", "-" if status.nodes is None else str(status.nodes))
    if status.frontiers_left is not None:
        table.add_row("frontiers left", str(status.frontiers_left))
    table.add_row("frames", str(status.frames))
    table.add_row("motions", str(status.motions))
    table.add_row("elapsed", f"{status.elapsed_s:.0f} s")
    return table


def _check_usage(action: Action, target: str | None, map_file: Path | None) -> None:
    if action is Action.GOTO and target is None:
        raise typer.BadParameter("goto needs a TARGET: a node id of the map or an image", param_hint="TARGET")
    if action is not Action.GOTO and target is not None:
        raise typer.BadParameter(f"{action.value} takes no TARGET (only goto does)", param_hint="TARGET")
    if action is not Action.EXPLORE and map_file is None:
        raise typer.BadParameter(f"{action.value} needs the map to drive on", param_hint="--map")


def _print_route(report: DriveReport) -> None:
    route = " -> ".join(map(str, report.route)) or "none"
    done = "arrived" if report.arrived else "stopped short"
    if report.docked is not None:
        done += ", docked" if report.docked else ", not docked"
    print(f"{report.action} {report.goal}: {done}; route {route} ({report.reached} waypoints reached), "
          f"{report.travelled_m:.1f} m, {report.collisions} collisions; {report.frames} frames in "
          f"{report.seconds:.0f} s")
    if report.reason:
        print(f"stopped: {report.reason}")
    if report.removed_edges:
        print(f"removed edges (weight above the threshold): {', '.join(f'{a}-{b}' for a, b in report.removed_edges)}")


def drive_command(
    action: Annotated[Action, typer.Argument(help="explore, goto TARGET or home.", show_default=False)],
    port: Annotated[str, typer.Option("--port", help="Robot serial device or pyserial URL.", show_default=False)],
    camera: Annotated[str, typer.Option("--camera", help="Camera: device index, file or URL.", show_default=False)],
    calib: Annotated[Path, typer.Option("--calib", help="Camera calibration (camera_info or OpenCV YAML).",
                                        show_default=False)],
    target: Annotated[str | None, typer.Argument(help="goto: a node id of the map, or an image of the place.",
                                                 show_default=False)] = None,
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML (camera height).")] = None,
    map_file: Annotated[Path | None, typer.Option(
        "--map", help="explore: the map to write; goto, home: the map to drive on (home saves it back).")] = None,
    record: Annotated[Path | None, typer.Option("--record", help="Record everything to this MCAP.")] = None,
    max_stops: Annotated[int | None, typer.Option("--max-stops", min=1, help="Bound the run (explore).")] = None,
    policy: Annotated[Policy, typer.Option("--policy", help="frontier ([S08]) or random ([M07]).")] = Policy.FRONTIER,
    marker: Annotated[str, typer.Option("--marker", help="home: the station marker, W,H,Z metres (width, height, "
                                        "centre height) or a world whose station it is.")] = DEFAULT_MARKER,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Explore, go to a node or an image's place, or home, live over the serial driver, recording to MCAP."""
    from rich.live import Live

    from imgnav.adapters.config_files import load_calibration
    from imgnav.api.drive import DriveRequest, drive
    from imgnav.control.explore import ExplorePolicy

    _check_usage(action, target, map_file)
    profile = robot_model(robot)
    request = DriveRequest(port, camera, load_calibration(calib), profile, action.value, map_file, record, max_stops,
                           ExplorePolicy(policy), _params(params), target, marker)  # fmt: skip
    with Live(_panel(None), console=err, refresh_per_second=4, transient=True) as live:
        report = drive(request, on_status=lambda s: live.update(_panel(s)))
    if json:
        print_json(report)
    elif action is Action.EXPLORE:
        print(f"{report.action}: {report.stops} stops, {report.nodes} nodes, {report.travelled_m:.1f} m, "
              f"{report.collisions} collisions, ended: {report.reason}; {report.frames} frames in "
              f"{report.seconds:.0f} s")
    else:
        _print_route(report)
    if not json:
        for path, what in ((report.map_path, "map"), (report.record, "recording")):
            if path is not None:
                print(f"wrote {what} {path}")
    if not report.arrived or report.docked is False:
        raise typer.Exit(int(ExitCode.NOT_REACHED))
