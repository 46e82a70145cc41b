"""``imgnav segment`` and ``imgnav horizons``: floor masks, polar plots and frontiers.

Exit codes: 0 all inputs done; 3 some inputs failed (one line each on stderr) but others were
processed; 1 nothing could be processed.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Annotated

import typer

from imgnav.adapters.config_files import load_calibration, load_robot_profile
from imgnav.adapters.frame_sources import InputFailure
from imgnav.adapters.mcap import TopicSelection
from imgnav.adapters.world_files import load_params
from imgnav.api.perception import HorizonOptions, SegmentOptions, horizons_inputs, segment_inputs
from imgnav.errors import ExitCode
from imgnav.params import Params
from imgnav.perception.floor import FloorMethod
from imgnav.session import RobotProfile

from .options import ImageTopic, JsonFlag, ParamsFile
from .progress import frame_counter
from .render import print_json, print_problem

Inputs = Annotated[list[Path], typer.Argument(help="Image files, folders of images and MCAP sessions.")]
OutDir = Annotated[Path, typer.Option("-o", "--output", help="Folder for the results.", show_default=False)]
Method = Annotated[FloorMethod, typer.Option("--method", help="Floor segmentation: default, or s08 (the paper's).")]
Independent = Annotated[bool, typer.Option("--independent", help="A fresh floor model per frame (unrelated photos).")]
ResultsMcap = Annotated[Path | None, typer.Option("--mcap", help="Also write results into this MCAP (Foxglove).")]


def _params(path: Path | None) -> Params:
    return load_params(path) if path is not None else Params()


def _finish(failures: tuple[InputFailure, ...], done: int) -> None:
    for failure in failures:
        print_problem("error", failure.message)
    if failures:
        raise typer.Exit(int(ExitCode.PARTIAL if done else ExitCode.BAD_INPUT))


def segment_command(
    inputs: Inputs,
    output: OutDir,
    method: Method = FloorMethod.DEFAULT,
    independent: Independent = False,
    floor_views: Annotated[bool, typer.Option("--floor-views", help="Only frames with the head tilted down.")] = False,
    mcap: ResultsMcap = None,
    image_topic: ImageTopic = None,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Segment the floor ([S08] II-A): OUT/masks/FRAME.png (255 floor) and OUT/overlays/FRAME.jpg."""
    options = SegmentOptions(method, _params(params), independent, floor_views, TopicSelection(image=image_topic), mcap)
    with frame_counter("segment") as tick:
        report = segment_inputs(inputs, output, options, on_frame=tick)
    if json:
        print_json(report)
    else:
        blocked = sum(f.blocked for f in report.frames)
        print(f"segmented {len(report.frames)} frames ({blocked} blocked ahead) into {report.output}")
    _finish(report.failures, len(report.frames))


def horizons_command(
    inputs: Inputs,
    output: OutDir,
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML (camera height, tilt).")] = None,
    calib: Annotated[Path | None, typer.Option("--calib", help="Calibration for image inputs.")] = None,
    method: Method = FloorMethod.DEFAULT,
    independent: Independent = False,
    mcap: ResultsMcap = None,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Polar plot d(theta) per stop and its frontiers ([S08] II-B), as JSON and OUT/polar/STOP.png."""
    profile = load_robot_profile(robot) if robot is not None else RobotProfile()
    calibration = load_calibration(calib) if calib is not None else None
    seg = SegmentOptions(method, _params(params), independent=independent, floor_views_only=True, results_mcap=mcap)
    options = HorizonOptions(profile, calibration, seg)
    with frame_counter("horizons") as tick:
        report = horizons_inputs(inputs, output, options, on_frame=tick)
    if json:
        print_json(report)
    else:
        for stop in report.stops:
            fronts = ", ".join(
                f"{math.degrees(f.bearing_rad):+.0f} deg at {f.distance_m:.2f} m" for f in stop.frontiers
            )
            print(f"stop {stop.stop:04d} ({len(stop.frame_ids)} views): {len(stop.frontiers)} frontiers {fronts}")
        print(f"wrote {len(report.stops)} polar plots to {report.output / 'polar'}")
    _finish(report.failures, len(report.stops))
