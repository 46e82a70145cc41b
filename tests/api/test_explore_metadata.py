"""A recording's camera height lives once, in its robot model's JSON (``explore --record``); ``eval explore`` reads
it there, or, for a recording made before, under the ``camera_height_m`` key it was kept in then."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from imgnav.adapters.mcap import open_session
from imgnav.adapters.recording_robot import RecordingRobot
from imgnav.adapters.world_files import load_world
from imgnav.api.explore import ExploreRequest, eval_explore_files, explore_sim
from imgnav.api.graph import params_json
from imgnav.api.replay import ROBOT_KEY, run_metadata
from imgnav.errors import InputError
from imgnav.params import Params
from imgnav.robot import RobotModel
from imgnav.sim.sim_robot import SimRobot


def _record(path: Path, meta: dict[str, str], height_m: float = 0.8) -> Path:
    """A lab recording of one stop's floor views, by a robot whose camera is ``height_m`` up, with ``meta``."""
    body = RobotModel(camera_height_m=height_m)
    with RecordingRobot(SimRobot(load_world("lab"), seed=0, model=body), path, {"world": "lab"} | meta) as robot:
        for pan in body.floor_pans_rad:
            robot.capture(pan, body.floor_tilt_rad)
    return path


def test_a_recorded_run_holds_the_camera_height_once_in_its_robot_model(tmp_path: Path) -> None:
    body = RobotModel(camera_height_m=0.55)
    report = explore_sim(ExploreRequest("lab", max_stops=1, record=tmp_path / "run.mcap", robot=body))
    meta = open_session(tmp_path / "run.mcap").metadata["imgnav"]
    assert "camera_height_m" not in meta
    assert [key for key, value in meta.items() if "camera_height_m" in value] == [ROBOT_KEY]
    assert json.loads(meta[ROBOT_KEY])["camera_height_m"] == 0.55
    (run,) = eval_explore_files([tmp_path / "run.mcap"], "lab").runs
    assert run.coverage == pytest.approx(report.coverage, abs=1e-9)  # scored with the run's 0.55 m, not 0.40 m


def test_an_old_recording_with_only_the_camera_height_key_still_scores_with_its_height(tmp_path: Path) -> None:
    old = _record(tmp_path / "old.mcap", {"camera_height_m": repr(0.8)})
    new = _record(tmp_path / "new.mcap", run_metadata(params_json(Params()), RobotModel(camera_height_m=0.8)))
    both = {"camera_height_m": "0.3"} | run_metadata(params_json(Params()), RobotModel(camera_height_m=0.8))
    neither = _record(tmp_path / "neither.mcap", {})
    runs = eval_explore_files([old, new, _record(tmp_path / "both.mcap", both), neither], "lab").runs
    old_run, new_run, both_run, default_run = (r.coverage for r in runs)
    assert old_run == new_run == both_run  # the robot model's height wins over the old key
    assert default_run < old_run  # neither: the default 0.40 m camera sees a nearer, smaller patch of floor
    assert RobotModel().camera_height_m == 0.40


@pytest.mark.parametrize(("meta", "said"), [
    ({ROBOT_KEY: '{"camera_height_m": "high"}'}, "metadata robot_json camera_height_m is 'high', not a positive"),
    ({ROBOT_KEY: '{"camera_height_m": -0.4}'}, "metadata robot_json camera_height_m is -0.4, not a positive"),
    ({ROBOT_KEY: "{camera"}, "metadata robot_json is not JSON"),
    ({ROBOT_KEY: "[0.4]"}, "metadata robot_json is list, not the robot model's table"),
    ({"camera_height_m": "abc"}, "metadata camera_height_m is 'abc', not a positive number of metres"),
])  # fmt: skip
def test_a_bad_recorded_camera_height_is_one_error_line_naming_the_run(tmp_path: Path, meta: dict[str, str],
                                                                       said: str) -> None:  # fmt: skip
    run = _record(tmp_path / "bad.mcap", meta)
    with pytest.raises(InputError) as raised:
        eval_explore_files([run], "lab")
    assert str(raised.value).startswith(f"{run}: {said}")
    assert "\n" not in str(raised.value) and str(raised.value).count(str(run)) == 1
