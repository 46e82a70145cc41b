"""``imgnav eval``: scores against ground truth."""

from __future__ import annotations

from collections.abc import Iterable
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer
from rich.table import Table

from imgnav.errors import ConfigError, ExitCode
from imgnav.params import FloorMethod

from .batch import counts_line, finish_batch, print_batch_summary
from .localise import SequenceMethod, SequenceMethodOption
from .options import Jobs, JsonFlag, ParamsFile, RobotFile, robot_model
from .perception import _params
from .progress import frame_counter, progress_bar
from .render import out, print_json, print_problem

if TYPE_CHECKING:
    from imgnav.api.evaluate import SegmentEval
    from imgnav.params import Params

app = typer.Typer(help="Score segmentation and horizons against ground truth.", no_args_is_help=True)
Method = Annotated[FloorMethod, typer.Option("--method", help="Floor segmentation: learned, classical or s08.")]


def _print_segment(result: SegmentEval) -> None:
    s = result.summary
    print(f"method {result.method}: {s.frames} frames, mean IoU {s.mean_iou:.3f}, "
          f"precision {s.mean_precision:.3f}, recall {s.mean_recall:.3f}")  # fmt: skip
    if len(s.per_clip_iou) > 1:
        table = Table("clip", "frames", "mean IoU")
        for clip, iou in s.per_clip_iou.items():
            table.add_row(clip, str(s.per_clip_frames[clip]), f"{iou:.3f}")
        out.print(table)
    for path in result.worst:
        print(f"worst: {path}")


@app.command("segment")
def segment_command(
    sessions: Annotated[list[Path] | None, typer.Argument(help="Sessions with /ground_truth/floor_mask; globs are "
                                                          "expanded.")] = None,
    images: Annotated[Path | None, typer.Option("--images", help="Folder of photos (with --masks).")] = None,
    masks: Annotated[Path | None, typer.Option("--masks", help="Folder of masks NAME.png, 255 = floor.")] = None,
    method: Method = FloorMethod.LEARNED,
    all_views: Annotated[bool, typer.Option("--all-views", help="Score zero-tilt views too.")] = False,
    adapt: Annotated[bool, typer.Option("--adapt", help="Sessions, learned method: learn the floor the robot "
                                        "drove over, as the session goes.")] = False,
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML (camera height and width, "
                                               "for --adapt).")] = None,
    worst: Annotated[int, typer.Option("--worst", help="Write overlays of the N worst frames.")] = 0,
    worst_dir: Annotated[Path, typer.Option("--worst-dir", help="Folder for those overlays.")] = Path("out/worst"),
    params: ParamsFile = None,
    jobs: Jobs = 1,
    json: JsonFlag = False,
) -> None:
    """Per-frame and mean IoU, precision and recall; per-session (or per-clip) means. One job per session."""
    from imgnav.api.batch import executor_for
    from imgnav.api.evaluate import eval_segment_images, eval_segment_sessions
    from imgnav.api.perception import SegmentOptions

    if adapt and method is not FloorMethod.LEARNED:
        msg = f"--adapt refines the learned floor only; drop it, or pass --method learned (got {method})"
        raise ConfigError(msg)
    profile = robot_model(robot)
    options = SegmentOptions(method, _params(params), floor_views_only=not all_views, adapt=adapt, robot=profile)
    worst_out = worst_dir if worst else None
    if sessions:
        with progress_bar("eval", unit="input") as progress:
            result = eval_segment_sessions(sessions, options, worst_out, worst, executor_for(jobs), progress)
    elif images is not None and masks is not None:
        with frame_counter("eval") as tick:
            result = eval_segment_images(images, masks, options, worst_out, worst, tick)
    else:
        msg = "pass a SESSION, or --images DIR and --masks DIR"
        raise ConfigError(msg)
    if json:
        print_json(result)
    else:
        if result.scores or not result.jobs:  # a session batch that scored nothing: its error lines say why
            _print_segment(result)
        if len(result.jobs) > 1:
            print_batch_summary(result.jobs)
            print(counts_line(result.jobs))
    finish_batch([f.message for f in result.failures], result.exit_code)


@app.command("horizons")
def horizons_command(
    session: Annotated[Path, typer.Argument(help="A session with /ground_truth/range.")],
    robot: Annotated[Path | None, typer.Option("--robot", help="Robot profile TOML.")] = None,
    method: Method = FloorMethod.LEARNED,
    near: Annotated[float, typer.Option("--near", help="Relative errors within this range, m.")] = 3.0,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Range error (median absolute, relative within 3 m) and frontier precision/recall vs the truth."""
    from imgnav.api.evaluate import eval_horizons_session
    from imgnav.api.perception import HorizonOptions, SegmentOptions

    profile = robot_model(robot)
    options = HorizonOptions(profile, None, SegmentOptions(method, _params(params), floor_views_only=True))
    with frame_counter("eval") as tick:
        result = eval_horizons_session(session, options, near, tick)
    if json:
        print_json(result)
        return
    print(f"{result.stops} stops: median |range error| {result.median_abs_error_m:.3f} m, "
          f"median relative error within {result.near_m:.0f} m {result.median_rel_error_near:.1%}, "
          f"frontier precision {result.frontier_precision:.2f} recall {result.frontier_recall:.2f} "
          f"({result.frontiers_predicted} found, {result.frontiers_expected} true)")  # fmt: skip


@app.command("relpose")
def relpose_command(
    map_file: Annotated[Path, typer.Argument(help="A map from 'imgnav graph build'.", show_default=False)],
    truth: Annotated[Path, typer.Option("--truth", help="The run with ground-truth poses.", show_default=False)],
    json: JsonFlag = False,
) -> None:
    """Edge relative poses against ground truth: rotation, translation direction and scale errors."""
    from imgnav.api.evaluate import eval_relpose

    result = eval_relpose(map_file, truth)
    if json:
        print_json(result)
        return
    s = result.summary
    print(f"{s.edges} edges ({s.essential_share:.0%} from the essential matrix, "
          f"{result.unmatched_edges} without truth): "
          f"rotation error median {s.median_rotation_deg:.2f} deg (p90 {s.p90_rotation_deg:.2f}), "
          f"translation direction error median {s.median_direction_deg:.2f} deg (p90 {s.p90_direction_deg:.2f}, "
          f"{s.scored_directions} edges), scale error median {s.median_abs_scale_m * 100:.1f} cm "
          f"({s.median_rel_scale:.1%})")  # fmt: skip


@app.command("localise")
def localise_command(
    map_file: Annotated[Path, typer.Argument(help="A map from 'imgnav graph build'.", show_default=False)],
    queries: Annotated[Path, typer.Argument(help="A query session with ground truth, or an image folder.",
                                            show_default=False)],
    truth: Annotated[Path | None, typer.Option("--truth", help="For an image folder: CSV 'query,positives' (the stored "
                                               "frame ids that count as correct, space-separated) or 'query,node'.")
                     ] = None,
    map_truth: Annotated[
        Path | None, typer.Option("--map-truth", help="The map's run with ground truth (default: its sources).")
    ] = None,
    sequence: Annotated[bool, typer.Option("--sequence", help="HMM over the query order.")] = False,
    causal: Annotated[bool, typer.Option("--causal", help="With --sequence: past queries only.")] = False,
    sequence_method: SequenceMethodOption = SequenceMethod.HMM,
    panorama: Annotated[bool, typer.Option("--panorama", help="Localise each stop's views together.")] = False,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Recall@1 and @5, precision-recall AUC and latency of localisation against ground truth."""
    from imgnav.api.localise import LocaliseOptions, eval_localise

    options = LocaliseOptions(5, sequence, causal, panorama, _params(params), sequence_method.value)
    with frame_counter("eval localise") as tick:
        result = eval_localise(map_file, queries, options, map_truth, truth, on_frame=tick)
    if json:
        print_json(result)
    else:
        print(f"{result.queries} queries ({result.mode}; correct = {result.criterion}): "
              f"recall@1 {result.recall_at_1:.3f}, recall@5 {result.recall_at_5:.3f}, PR AUC {result.pr_auc:.3f}, "
              f"{result.localised} localised, median {result.median_latency_ms:.1f} ms per query "
              "after feature extraction")  # fmt: skip
    for failure in result.failures:
        print_problem("error", failure.message)
    if result.failures:
        raise typer.Exit(int(ExitCode.PARTIAL))


# --- ``imgnav eval explore``: recorded runs or maps, or [S08] frontiers vs [M07]'s random walk
# (owned by imgnav/api/explore.py) ---
@app.command("explore")
def explore_command(
    inputs: Annotated[
        list[Path] | None, typer.Argument(help="Runs recorded with explore --record (RUN.mcap) or maps (MAP.h5).")
    ] = None,
    world: Annotated[str | None, typer.Option("--world", help="The world the runs were recorded in.")] = None,
    sim: Annotated[list[str] | None, typer.Option("--sim", help="World(s) to explore (repeat for several).")] = None,
    seed: Annotated[int, typer.Option("--seed", help="Random seed (noise, random walk).")] = 0,
    max_stops: Annotated[int | None, typer.Option("--max-stops", help="Stop each run after this many stops.")] = None,
    pictures: Annotated[Path | None, typer.Option(
        "--pictures", help="Folder to draw each run's coverage in (floor seen, missed, the path).")] = None,
    params: ParamsFile = None,
    json: JsonFlag = False,
) -> None:
    """Score explorations: RUN.mcap or MAP.h5 against --world, or explore each --sim world with both policies.

    One table: coverage (all free floor), reachable (the floor the robot's body can reach), metres, nodes,
    collisions.
    """
    if inputs:
        if sim:
            msg = "eval explore takes RUN.mcap / MAP.h5 inputs (with --world) or --sim WORLD, not both"
            raise ConfigError(msg)
        if world is None:
            msg = "eval explore RUN.mcap / MAP.h5 needs --world WORLD: the world the run was recorded in"
            raise ConfigError(msg)
        _eval_explore_files(inputs, world, _params(params), json, pictures)
        return
    if not sim or world is not None:
        msg = ("eval explore needs RUN.mcap or MAP.h5 inputs with --world WORLD, or --sim WORLD "
               "(which explores it with both policies)")  # fmt: skip
        raise ConfigError(msg)
    from imgnav.api.explore import compare_policies

    reports = [r for name in sim for r in compare_policies(name, seed, max_stops, _params(params), pictures)]
    if json:
        print_json(reports)
        return
    table = Table("world", "policy", "coverage", "reachable", "metres", "metres to 95%", "nodes", "collisions",
                  "ended")  # fmt: skip
    for r in reports:
        table.add_row(r.world, r.policy, f"{r.coverage:.1%}", f"{r.coverage_reachable:.1%}", f"{r.travelled_m:.1f}",
                      _to_target(r.metres_to_target), str(r.nodes), str(r.collisions), str(r.reason))  # fmt: skip
    out.print(table)
    _print_pictures(r.picture for r in reports)


def _print_pictures(pictures: Iterable[Path | None]) -> None:
    drawn = [str(p) for p in pictures if p is not None]
    if drawn:
        print(f"drew the coverage in {', '.join(drawn)}")


def _to_target(metres: float) -> str:
    return "never" if metres == float("inf") else f"{metres:.1f}"


def _eval_explore_files(inputs: list[Path], world: str, params: Params, json: bool, pictures: Path | None) -> None:
    from imgnav.api.explore import eval_explore_files

    result = eval_explore_files(inputs, world, params, pictures)
    if json:
        print_json(result)
    else:
        for m in result.maps:
            print(f"{m.path}: {m.nodes} nodes, {m.edges} edges; scored through {', '.join(map(str, m.runs))}")
        table = Table("run", "world", "policy", "coverage", "reachable", "metres", "metres to 95%", "stops", "nodes",
                      "collisions")  # fmt: skip
        for r in result.runs:
            table.add_row(str(r.source), r.world, r.policy or "-", f"{r.coverage:.1%}", f"{r.coverage_reachable:.1%}",
                          f"{r.travelled_m:.1f}", _to_target(r.metres_to_target), str(r.stops), str(r.nodes),
                          str(r.collisions))  # fmt: skip
        if result.runs:
            out.print(table)
        _print_pictures(r.picture for r in result.runs)
    for failure in result.failures:
        print_problem("error", failure.message)
    if result.exit_code is not ExitCode.OK:
        raise typer.Exit(int(result.exit_code))


# --- eval home ([M07] III-C homing in the simulator); owned by imgnav/api/home.py ---
@app.command("home")
def home_command(
    sim: Annotated[str, typer.Option("--sim", help="The simulated world (with a station).")] = "aibo-arena",
    starts: Annotated[int, typer.Option("--starts", help="Random collision-free starts.")] = 20,
    seed: Annotated[int, typer.Option("--seed", help="Seed of the starts (and of the map's run).")] = 0,
    map_file: Annotated[Path | None, typer.Option("--map", help="A map (default: record and build one).")] = None,
    params: ParamsFile = None,
    robot: RobotFile = None,
    json: JsonFlag = False,
) -> None:
    """Homing success: from random starts, localise, plan to the station, servo, dock; final gap <= 0.3 m."""
    from imgnav.api.home import HomeRequest, eval_home

    report = eval_home(HomeRequest(sim, starts, seed, map_file, params=_params(params), robot=robot_model(robot)))
    if json:
        print_json(report)
        return
    ev = report.evaluation
    print(f"{ev.world}: {sum(t.success for t in ev.trials)}/{len(ev.trials)} starts within 0.3 m of the station "
          f"({ev.success_rate:.0%}); median gap {ev.median_gap_m:.3f} m; map {report.nodes} nodes, "
          f"{report.station_nodes} station nodes ({report.map_source}); {report.seconds:.0f} s")  # fmt: skip
    for i, t in enumerate(ev.trials):
        print(f"  start {i:2d} ({t.start.x_m:.2f}, {t.start.y_m:.2f}): gap {t.gap_m:.3f} m "
              f"{'ok' if t.success else 'FAIL'} route {list(t.route)} {t.reason}")  # fmt: skip
