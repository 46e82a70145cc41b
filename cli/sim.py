"""``imgnav sim``: the built-in simulator (worlds, views, maps, recordings)."""

from __future__ import annotations

import math
import signal
import sys
import threading
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from imgnav.errors import ConfigError

from .options import Blur, Exposure, JpegArtefacts, JsonFlag, Noise, OutPath, RadialK1
from .progress import progress_bar
from .render import out, print_json

if TYPE_CHECKING:
    from imgnav.api.serve import ServeAddresses
    from imgnav.session import Pose2D

app = typer.Typer(help="Simulated pan-tilt robot in indoor worlds, with ground truth.", no_args_is_help=True)

WorldArg = Annotated[str, typer.Argument(help="A built-in world (see 'imgnav sim worlds') or a world .toml file.")]


def _pose(text: str, flag: str = "--pose") -> Pose2D:
    from imgnav.session import Pose2D

    try:
        x, y, yaw = (float(v) for v in text.split(","))
    except ValueError:
        msg = f"{flag} must be X,Y,YAW_DEG (metres, metres, degrees), got '{text}'"
        raise ConfigError(msg) from None
    return Pose2D(x, y, math.radians(yaw))


@app.command("worlds")
def worlds_command(json: JsonFlag = False) -> None:
    """List the built-in worlds with their size."""
    from imgnav.api.sim import list_worlds

    rows = list_worlds()
    if json:
        print_json(rows)
        return
    table = Table("world", "size", "obstacles", "station", "description")
    for w in rows:
        table.add_row(w.name, f"{w.width_m:.1f} m x {w.depth_m:.1f} m", str(w.obstacles),
                      "yes" if w.has_station else "no", w.description)  # fmt: skip
    out.print(table)


@app.command("render")
def render_command(
    world: WorldArg,
    output: OutPath,
    pose: Annotated[str, typer.Option("--pose", help="Robot pose X,Y,YAW (m, m, deg).")] = "1,1,0",
    pan: Annotated[float, typer.Option("--pan", help="Head pan, degrees, left positive.")] = 0.0,
    tilt: Annotated[float, typer.Option("--tilt", help="Head tilt, degrees, down positive.")] = 0.0,
    size: Annotated[str, typer.Option("--size", help="Image size WxH.")] = "320x240",
    mask: Annotated[Path | None, typer.Option("--mask", help="Also write the true floor mask here.")] = None,
    exposure: Exposure = 1.0,
    noise: Noise = 1.5,
    blur: Blur = 0.0,
    jpeg: JpegArtefacts = None,
    k1: RadialK1 = 0.0,
) -> None:
    """Render what the robot's camera sees from a pose."""
    from imgnav.api.sim import RenderRequest, render_to_file
    from imgnav.sim.render import SensorEffects

    try:
        width, height = (int(v) for v in size.lower().split("x"))
    except ValueError:
        msg = f"--size must be WxH, got '{size}'"
        raise ConfigError(msg) from None
    effects = SensorEffects(exposure, noise, blur, jpeg)
    request = RenderRequest(world, _pose(pose), pan, tilt, width, height, effects=effects, radial_k1=k1)
    print(render_to_file(request, output, mask))


@app.command("map")
def map_command(
    world: WorldArg,
    output: OutPath,
    run: Annotated[Path | None, typer.Option("--run", help="Draw this recorded session's paths.")] = None,
) -> None:
    """Draw the world from above, with a run's true and odometry trajectories."""
    from imgnav.api.sim import map_to_file

    print(map_to_file(world, output, run))


@app.command("record")
def record_command(
    world: WorldArg,
    output: OutPath,
    route: Annotated[str, typer.Option("--route", help="'random' ([M07] walk) or a CSV of x_m,y_m.")] = "random",
    steps: Annotated[int, typer.Option("--steps", help="Number of stops to photograph.")] = 20,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (noise, walk).")] = 0,
    exposure: Exposure = 1.0,
    noise: Noise = 1.5,
    blur: Blur = 0.0,
    jpeg: JpegArtefacts = None,
    k1: RadialK1 = 0.0,
    json: JsonFlag = False,
) -> None:
    """Drive the simulated robot and record a session with ground truth."""
    from imgnav.api.sim import RecordRequest, record_to_file
    from imgnav.sim.render import SensorEffects

    effects = SensorEffects(exposure, noise, blur, jpeg)
    route_file = None if route == "random" else Path(route)
    request = RecordRequest(world, steps, seed, route_file, effects=effects, radial_k1=k1)
    with progress_bar("record", unit="frame") as progress:
        report = record_to_file(request, output, on_progress=progress)
    if json:
        print_json(report)
    else:
        print(f"wrote {report.frames} frames ({report.stops} stops) to {report.output}")


@app.command("serve")
def serve_command(
    world: WorldArg,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (sensor and encoder noise).")] = 0,
    port_link: Annotated[
        Path | None, typer.Option("--port-link", help="Also make this symlink to the robot's pty.")
    ] = None,
    http_port: Annotated[int, typer.Option("--http-port", help="Camera stream port on 127.0.0.1 (0: any).")] = 0,
    start: Annotated[str | None, typer.Option("--start", help="Start pose X,Y,YAW (m, m, deg; default: the world's).",
                                              show_default=False)] = None,
    camera_fails_after: Annotated[int | None, typer.Option(
        "--camera-fails-after", min=1, help="Fault test: cut the camera stream for good after N frames.")] = None,
) -> None:
    """Serve the simulated robot as a serial device (pty) and its camera as an MJPEG stream, until Ctrl-C.

    Prints 'robot: /dev/pts/N' and 'camera: http://127.0.0.1:PORT/stream.mjpg'. The robot speaks
    the line protocol in the README ('Robot line protocol'); '$STATUS' reports its state. On
    stderr: a line for every $STOP executed and for a cut camera stream; on exit, the counts and
    the simulator's ground truth ('truth: x X y Y yaw DEG', the gap to the station when it has one).
    """
    from imgnav.api.serve import ServeRequest, serve_sim

    stop = threading.Event()
    for signum in (signal.SIGINT, signal.SIGTERM):
        signal.signal(signum, lambda *_: stop.set())

    def ready(addresses: ServeAddresses) -> None:
        print(f"robot: {addresses.robot}", flush=True)
        print(f"camera: {addresses.camera}", flush=True)

    def event(line: str) -> None:
        print(line, file=sys.stderr, flush=True)

    request = ServeRequest(world, seed, http_port, port_link=port_link,
                           start=_pose(start, "--start") if start is not None else None,
                           camera_fails_after=camera_fails_after)  # fmt: skip
    report = serve_sim(request, stop, ready, event)
    print(f"stopped: {report.commands} commands, {report.rejected} rejected lines, "
          f"{report.watchdog_stops} watchdog stops, {report.stops} stop commands, "
          f"{report.travelled_m:.2f} m travelled", file=sys.stderr)  # fmt: skip
    if report.final_pose is not None:
        p = report.final_pose
        gap = f"; station gap {report.station_gap_m:.3f} m" if report.station_gap_m is not None else ""
        print(f"truth: x {p.x_m:.3f} y {p.y_m:.3f} yaw {math.degrees(p.yaw_rad):.1f}{gap}", file=sys.stderr)
