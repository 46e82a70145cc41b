"""``imgnav graph``: build the topological map from sessions, inspect it, export it.

Exit codes: 0 done; 1 bad input (a missing or foreign map, a session without panoramas or
calibration); 3 a session is damaged (run ``imgnav session recover``).
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import Annotated, Any

import typer
from rich.table import Table

from .options import JsonFlag, ParamsFile, RobotFile, robot_model
from .perception import _params
from .progress import frame_counter
from .render import out, print_json

app = typer.Typer(help="Build, inspect and export the topological map ([S08] II-C, [M07] III).", no_args_is_help=True)
MapArg = Annotated[Path, typer.Argument(help="A map file written by 'imgnav graph build'.", show_default=False)]


class Builder(StrEnum):
    SEQUENCE = "sequence"
    INCREMENTAL = "incremental"


class ExportFormat(StrEnum):
    GRAPHML = "graphml"
    JSON = "json"
    MCAP = "mcap"


@app.command("build")
def build_command(
    runs: Annotated[list[Path], typer.Argument(help="MCAP sessions with zero-tilt panoramas, or folders of images "
                                               "(each image a node, in name order).", show_default=False)],
    output: Annotated[Path, typer.Option("-o", "--output", help="The map file (HDF5).", show_default=False)],
    builder: Annotated[Builder, typer.Option("--builder", help="sequence ([S08]) or incremental ([M07]).")] = (
        Builder.SEQUENCE
    ),
    calib: Annotated[Path | None, typer.Option("--calib", help="Calibration for sessions without one.")] = None,
    fov: Annotated[float | None, typer.Option("--fov", help="No calibration: take the camera for an ideal pinhole "
                                              "of this horizontal field of view, degrees.", show_default=False)] = None,
    params: ParamsFile = None,
    robot: RobotFile = None,
    json: JsonFlag = False,
) -> None:
    """Build a map: a node per panorama, edges with five-point relative poses and odometry scale."""
    from imgnav.adapters.batch_files import expand_inputs
    from imgnav.adapters.config_files import load_calibration
    from imgnav.api.graph import BuildOptions, build_map

    options = BuildOptions(builder.value, _params(params), load_calibration(calib) if calib is not None else None,
                           robot_model(robot), fov)
    with frame_counter("graph build") as tick:
        report = build_map(expand_inputs(runs), output, options, on_frame=tick)
    if json:
        print_json({k: v for k, v in _plain_report(report).items() if k != "events"})
        return
    print(f"built {report.nodes} nodes, {report.edges} edges ({report.stations} station nodes) from "
          f"{report.stops} panoramas, {report.frames} frames in {report.seconds:.1f} s "
          f"({report.frames_per_s:.1f} frames/s), {report.index_note} -> {report.output}")  # fmt: skip
    if report.replayed:
        print("an exploration's recording: its stop log replayed with the run's params and robot model")
    if report.pose_note:
        print(report.pose_note)


def _plain_report(report: Any) -> dict[str, Any]:
    fields = ("output", "builder", "sessions", "frames", "stops", "nodes", "edges", "stations", "seconds", "index_note",
              "replayed", "pose_note")
    plain = {name: getattr(report, name) for name in fields}
    plain["output"] = str(plain["output"])
    plain["frames_per_s"] = report.frames_per_s
    return plain


@app.command("inspect")
def inspect_command(
    map_file: MapArg,
    png: Annotated[Path | None, typer.Option("--png", help="Draw the map (nodes by odometry) to this PNG.")] = None,
    node: Annotated[int | None, typer.Option("--node", help="Also draw this node's panorama and neighbours.")] = None,
    growth: Annotated[
        Path | None, typer.Option("--growth-png", help="Plot vertices and edges against time ([M07] Fig. 7).")
    ] = None,
    json: JsonFlag = False,
) -> None:
    """Counts, degrees, components and edge pose statistics of a map; pictures on request."""
    from imgnav.api.graph import format_stat, inspect_map

    report = inspect_map(map_file, png, node, growth)
    if json:
        print_json({"path": str(report.path), **report.stats, "pictures": [str(p) for p in report.pictures]})
        return
    table = Table("quantity", "value", title=str(map_file))
    for key, value in report.stats.items():
        table.add_row(key, format_stat(value))
    out.print(table)
    for picture in report.pictures:
        print(f"wrote {picture}")


@app.command("export")
def export_command(
    map_file: MapArg,
    fmt: Annotated[ExportFormat, typer.Option("--format", help="graphml, json or mcap (Foxglove SceneUpdate).")],
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Default: MAP with the format's suffix.")] = (
        None
    ),
) -> None:
    """Export the graph for other tools: GraphML (networkx, Gephi), JSON, or MCAP for Foxglove."""
    from imgnav.api.graph import export_map

    print(f"wrote {export_map(map_file, fmt.value, output)}")
