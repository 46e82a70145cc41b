"""``imgnav segment`` and ``imgnav horizons``: floor masks, polar plots and frontiers.

Batch commands: every input (path or glob) is one job with its own folder OUT/<input-stem>/,
``--jobs N`` runs N at once, a finished output is skipped unless its input or params changed.
Exit codes: 0 all inputs done or skipped; 3 some inputs failed (one line each on stderr) but
others were processed; 1 nothing could be processed; 70 a bug in one of the jobs.
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from imgnav.params import FloorMethod, Params

from .batch import counts_line, finish_batch, print_batch_summary
from .options import Force, ImageTopic, Jobs, JsonFlag, ParamsFile, robot_model
from .progress import progress_bar
from .render import print_json

if TYPE_CHECKING:
    from imgnav.api.batch_runner import JobRow

Inputs = Annotated[
    list[Path], typer.Argument(help="MCAP sessions, folders of images and image files; globs are expanded.")
]
OutDir = Annotated[
    Path, typer.Option("-o", "--output", help="Folder for the results, OUT/<input-stem>/ each.", show_default=False)
]
Method = Annotated[FloorMethod, typer.Option("--method", help="Floor segmentation: learned (the network), classical "
                                             "(colour and edges), or s08 (the paper's).")]
Independent = Annotated[bool, typer.Option("--independent", help="A fresh floor model per frame (unrelated photos).")]
ResultsMcap = Annotated[
    Path | None,
    typer.Option("--mcap", help="Also write results into this MCAP (Foxglove); with several inputs, its name "
                 "in each OUT/<input-stem>/."),
]  # fmt: skip


def _params(path: Path | None) -> Params:
    from imgnav.adapters.world_files import load_params

    return load_params(path) if path is not None else Params()


def _folder(output: Path, jobs: tuple[JobRow, ...]) -> Path:
    # one input: name its own folder, OUT/<input-stem>/
    return jobs[0].output if len(jobs) == 1 and jobs[0].output is not None else output


def segment_command(
    inputs: Inputs,
    output: OutDir,
    method: Method = FloorMethod.LEARNED,
    independent: Independent = False,
    floor_views: Annotated[bool, typer.Option("--floor-views", help="Only frames with the head tilted down.")] = False,
    mcap: ResultsMcap = None,
    image_topic: ImageTopic = None,
    params: ParamsFile = None,
    jobs: Jobs = 1,
    force: Force = False,
    json: JsonFlag = False,
) -> None:
    """Segment the floor ([S08] II-A): OUT/<input>/masks/FRAME.png (255 floor), OUT/<input>/overlays/FRAME.jpg."""
    from imgnav.adapters.mcap import TopicSelection
    from imgnav.api.batch import executor_for
    from imgnav.api.perception import SegmentOptions
    from imgnav.api.perception_batch import segment_batch

    options = SegmentOptions(method, _params(params), independent, floor_views, TopicSelection(image=image_topic), mcap)
    with progress_bar("segment", unit="input") as progress:
        report = segment_batch(inputs, output, options, executor_for(jobs), force, progress)
    if json:
        print_json(report)
    else:
        if len(report.jobs) > 1:
            print_batch_summary(report.jobs)
            print(counts_line(report.jobs))
        blocked, folder = sum(f.blocked for f in report.frames), _folder(report.output, report.jobs)
        print(f"segmented {len(report.frames)} frames ({blocked} blocked ahead) into {folder}")
    finish_batch([f.message for f in report.failures], report.exit_code)


def horizons_command(
    inputs: Inputs,
    output: OutDir,
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML (camera height, tilt).")] = None,
    calib: Annotated[Path | None, typer.Option("--calib", help="Calibration for image inputs.")] = None,
    method: Method = FloorMethod.LEARNED,
    independent: Independent = False,
    mcap: ResultsMcap = None,
    params: ParamsFile = None,
    jobs: Jobs = 1,
    force: Force = False,
    json: JsonFlag = False,
) -> None:
    """Polar plot d(theta) per stop and its frontiers ([S08] II-B), as JSON and OUT/<input>/polar/STOP.png."""
    from imgnav.adapters.config_files import load_calibration
    from imgnav.api.batch import executor_for
    from imgnav.api.perception import HorizonOptions, SegmentOptions
    from imgnav.api.perception_batch import horizons_batch

    profile = robot_model(robot)
    calibration = load_calibration(calib) if calib is not None else None
    seg = SegmentOptions(method, _params(params), independent=independent, floor_views_only=True, results_mcap=mcap)
    options = HorizonOptions(profile, calibration, seg)
    with progress_bar("horizons", unit="input") as progress:
        report = horizons_batch(inputs, output, options, executor_for(jobs), force, progress)
    if json:
        print_json(report)
    else:
        for stop in report.stops:
            fronts = ", ".join(
                f"{math.degrees(f.bearing_rad):+.0f} deg at {f.distance_m:.2f} m" for f in stop.frontiers
            )
            where = f"{Path(stop.source).stem} " if len(report.jobs) > 1 else ""
            views = len(stop.frame_ids)
            print(f"{where}stop {stop.stop:04d} ({views} views): {len(stop.frontiers)} frontiers {fronts}")
        if len(report.jobs) > 1:
            print_batch_summary(report.jobs)
            print(counts_line(report.jobs))
        print(f"wrote {len(report.stops)} polar plots to {_folder(report.output, report.jobs)}")
    finish_batch([f.message for f in report.failures], report.exit_code)
