"""Option types shared by several commands.

Only light imports here (typer, the standard library): every command module builds its options
from these when ``imgnav --help`` starts, before any command's own stack is imported.
"""

from __future__ import annotations

from enum import StrEnum
from pathlib import Path
from typing import TYPE_CHECKING, Annotated

import typer

if TYPE_CHECKING:
    from imgnav.robot import RobotModel

JsonFlag = Annotated[bool, typer.Option("--json", help="Print the result as JSON on stdout.")]
McapPath = Annotated[Path, typer.Argument(help="An MCAP session (ROS 2 or Foxglove schemas).", show_default=False)]
OutPath = Annotated[Path, typer.Option("-o", "--output", help="File to write.", show_default=False)]
ImageTopic = Annotated[str | None, typer.Option("--image-topic", help="Image topic (default: found by type).")]
CalibTopic = Annotated[str | None, typer.Option("--calib-topic", help="CameraInfo topic (default: by type).")]
OdomTopic = Annotated[str | None, typer.Option("--odom-topic", help="Odometry topic (default: by type, else /tf).")]
HeadTopic = Annotated[str | None, typer.Option("--head-topic", help="JointState topic with pan/tilt.")]
ParamsFile = Annotated[
    Path | None,
    typer.Option("--params", help="TOML of stage parameters, one table per stage (floor, horizon, explore, ...)."),
]
RobotFile = Annotated[
    Path | None,
    typer.Option("--robot", help="Robot profile TOML: camera height, floor tilt and pans, width, head limits, "
                 "station marker id (default: the simulator's robot)."),
]
Exposure = Annotated[float, typer.Option("--exposure", help="Global exposure gain (lighting change).")]
Noise = Annotated[float, typer.Option("--noise", help="Gaussian pixel noise, 8-bit units.")]
Blur = Annotated[float, typer.Option("--blur", help="Gaussian blur sigma, pixels (0: none).")]
JpegArtefacts = Annotated[int | None, typer.Option("--jpeg", help="JPEG round trip at this quality (artefacts).")]
RadialK1 = Annotated[float, typer.Option("--k1", help="Radial lens distortion k1 (plumb_bob; 0: none).")]
Jobs = Annotated[int, typer.Option("--jobs", "-j", min=1, help="Inputs processed at once (worker processes).")]
Force = Annotated[bool, typer.Option("--force", help="Redo outputs already finished from the same input and params.")]


class Policy(StrEnum):
    """The exploration policies, as :class:`imgnav.control.explore.ExplorePolicy` names them.

    A copy of its values, so that ``--policy`` can be declared without importing the control stack
    (tests/cli/test_startup.py keeps the two equal); commands convert with ``ExplorePolicy(policy)``.
    """

    FRONTIER = "frontier"  # [S08] Alg. 1
    RANDOM = "random"  # [M07] III-A


def robot_model(path: Path | None) -> RobotModel:
    """The robot model from ``--robot`` (or the defaults)."""
    from imgnav.adapters.config_files import load_robot_profile
    from imgnav.robot import RobotModel

    return load_robot_profile(path) if path is not None else RobotModel()
