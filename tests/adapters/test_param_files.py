"""The parameter files under docs/params (the closed-loop runs the README reports) load, and each changes only
what its comment says: the learned floor, plus the special cases it switches off."""

from __future__ import annotations

import dataclasses
import tomllib
from pathlib import Path

import pytest

from imgnav.adapters.world_files import load_params
from imgnav.params import FloorMethod, Params

FILES = sorted((Path(__file__).parents[2] / "docs" / "params").glob("*.toml"))


def _changed(params: Params) -> dict[str, object]:
    """stage.field -> value for every field that differs from the defaults."""
    default, out = Params(), {}
    for stage in dataclasses.fields(Params):
        ours, theirs = getattr(params, stage.name), getattr(default, stage.name)
        for f in dataclasses.fields(ours):
            if getattr(ours, f.name) != getattr(theirs, f.name):
                out[f"{stage.name}.{f.name}"] = getattr(ours, f.name)
    return out


def test_there_are_parameter_files() -> None:
    assert any(f.name == "learned-floor.toml" for f in FILES)


@pytest.mark.parametrize("path", FILES, ids=[f.stem for f in FILES])
def test_a_parameter_file_changes_only_what_it_names(path: Path) -> None:
    params = load_params(path)
    assert params.floor.method is FloorMethod.LEARNED
    named = {f"{stage}.{key}" for stage, table in tomllib.loads(path.read_text()).items() for key in table}
    changed = _changed(params)
    assert set(changed) <= named  # nothing else moved
    assert set(changed) | {"floor.method"} == named | {"floor.method"}  # every key it names is a change...
    if path.stem != "learned-floor":
        assert len(changed) >= 2  # ...and an ablation switches at least one special case off beside the floor
