"""``imgnav explore``: autonomous exploration ([S08] Alg. 1, or [M07]'s random walk) that builds a map."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

from imgnav.errors import InputError

from .options import JsonFlag, ParamsFile, Policy, RobotFile, robot_model
from .perception import _params
from .render import print_json

if TYPE_CHECKING:
    from imgnav.api.explore import ExploreReport

SimWorld = Annotated[str | None, typer.Option("--sim", help="Explore this simulated world (built-in name or TOML).")]
PolicyOption = Annotated[Policy, typer.Option("--policy", help="frontier ([S08] Alg. 1) or random ([M07]).")]
Seed = Annotated[int, typer.Option("--seed", help="Random seed (sensor and encoder noise, random walk).")]
MaxStops = Annotated[int | None, typer.Option("--max-stops", help="Stop after this many stops (nodes).")]


def print_explore(report: ExploreReport) -> None:
    """One line per run: coverage, distance, nodes, collisions and why it ended."""
    to_target = "never" if report.metres_to_target == float("inf") else f"{report.metres_to_target:.1f} m"
    print(f"{report.world} {report.policy}: coverage {report.coverage:.1%} (reachable floor "
          f"{report.coverage_reachable:.1%}), {report.travelled_m:.1f} m, {report.nodes} nodes, {report.edges} edges, "
          f"{report.collisions} collisions, ended: {report.reason}; "
          f"{report.target:.0%} coverage after {to_target}")  # fmt: skip
    if report.record is not None:
        print(f"recorded {report.record} ({report.frames_recorded} frames)")
    if report.output is not None:
        print(f"wrote {report.output} ({report.index_note})")
    if report.picture is not None:
        print(f"drew the coverage in {report.picture}")


def explore_command(
    sim: SimWorld = None,
    policy: PolicyOption = Policy.FRONTIER,
    seed: Seed = 0,
    max_stops: MaxStops = None,
    output: Annotated[Path | None, typer.Option("-o", "--output", help="Map file to write (HDF5).")] = None,
    record: Annotated[
        Path | None, typer.Option("--record", help="Record every frame (with ground truth) and command to MCAP.")
    ] = None,
    picture: Annotated[Path | None, typer.Option(
        "--picture", help="Draw the coverage (floor seen, missed, the path) to this PNG.")] = None,
    params: ParamsFile = None,
    robot: RobotFile = None,
    json: JsonFlag = False,
) -> None:
    """Explore autonomously, building the map on-line; report coverage (simulator ground truth).

    With --record RUN.mcap the run can be scored again later: imgnav eval explore RUN.mcap --world WORLD.
    """
    from imgnav.api.explore import ExploreRequest, explore_sim
    from imgnav.control.explore import ExplorePolicy

    if sim is None:
        msg = "explore needs a robot: pass --sim WORLD (a built-in world or a world .toml)"
        raise InputError(msg)
    request = ExploreRequest(sim, ExplorePolicy(policy), seed, max_stops, _params(params), output, record, picture,
                             robot_model(robot))
    report = explore_sim(request)
    if json:
        print_json(report)
    else:
        print_explore(report)
