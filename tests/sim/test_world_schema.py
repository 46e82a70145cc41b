"""World files: the built-in worlds load, and bad files fail with one line naming the field."""

from __future__ import annotations

import math
from pathlib import Path

import pytest

from imgnav.adapters.world_files import builtin_worlds, load_world
from imgnav.errors import ConfigError
from imgnav.sim.world import MaterialKind, World

_GOOD = """\
name = "tiny"
description = "a 4 m x 3 m box"
ceiling_m = 2.5
start = [1.0, 1.0, 90.0]
floor = "tiles"
ceiling = "panels"

[materials.tiles]
kind = "tiles"
color = [0.6, 0.6, 0.6]

[materials.panels]
kind = "ceiling"
color = [0.9, 0.9, 0.9]

[materials.paint]
kind = "paint"
color = [0.8, 0.8, 0.8]

[[walls]]
points = [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]
material = "paint"

[[obstacles]]
name = "crate"
box = [2.0, 1.5, 0.4, 0.4, 30.0]
height_m = 0.5
material = "paint"

[station]
position = [3.5, 0.5]
yaw_deg = 90.0
"""


def _write(tmp_path: Path, text: str) -> Path:
    path = tmp_path / "world.toml"
    path.write_text(text, encoding="utf-8")
    return path


def _error(path: str | Path) -> str:
    with pytest.raises(ConfigError) as info:
        load_world(path)
    message = str(info.value)
    assert "\n" not in message
    assert message.strip() == message
    return message


# --- the built-in worlds ----------------------------------------------------------------------


def test_the_three_built_in_worlds_are_listed() -> None:
    assert set(builtin_worlds()) >= {"lab", "corridor-t", "aibo-arena"}


@pytest.mark.parametrize("name", builtin_worlds())
def test_every_built_in_world_loads_with_a_station(name: str) -> None:
    world = load_world(name)
    assert isinstance(world, World)
    assert world.name == name
    assert world.walls
    assert world.station is not None
    assert world.description
    x0, y0, x1, y1 = world.bounds()
    sx, sy, _yaw = world.start
    assert x0 < sx < x1
    assert y0 < sy < y1
    assert x0 <= world.station.position[0] <= x1
    assert y0 <= world.station.position[1] <= y1


def _size(name: str) -> tuple[float, float]:
    x0, y0, x1, y1 = load_world(name).bounds()
    return (x1 - x0, y1 - y0)


def test_built_in_world_sizes_match_the_issue() -> None:
    width, depth = _size("lab")
    assert width == pytest.approx(11.0, abs=0.5)
    assert depth == pytest.approx(6.0, abs=0.5)
    width, depth = _size("corridor-t")
    assert width <= 15.0
    assert depth <= 12.0
    assert max(width, depth) > 8.0  # a corridor, not a room
    width, depth = _size("aibo-arena")
    assert max(width, depth) <= 6.0  # the room around the arena
    pen = [o for o in load_world("aibo-arena").obstacles if o.name.startswith("pen ")]
    xs = [x for o in pen for x, _ in o.polygon]
    ys = [y for o in pen for _, y in o.polygon]
    assert max(xs) - min(xs) == pytest.approx(3.7, abs=0.01)  # the arena: 3.6 m x 2.8 m inside its boards
    assert max(ys) - min(ys) == pytest.approx(2.9, abs=0.01)


def test_a_world_file_by_path_loads(tmp_path: Path) -> None:
    world = load_world(_write(tmp_path, _GOOD))
    assert world.name == "tiny"
    assert world.bounds() == (0.0, 0.0, 4.0, 3.0)
    assert world.start == pytest.approx((1.0, 1.0, math.pi / 2))
    assert world.floor.kind is MaterialKind.TILES
    assert len(world.obstacles) == 1
    assert len(world.obstacles[0].polygon) == 4
    assert world.station is not None
    assert world.station.yaw_rad == pytest.approx(math.pi / 2)


# --- bad world files --------------------------------------------------------------------------


@pytest.mark.parametrize(
    ("old", "new", "names"),
    [
        ('name = "tiny"', 'name = "tiny"\nwals = []', ["'wals'", "walls"]),
        ('kind = "paint"', 'kind = "glitter"', ["materials.paint.kind", "glitter", "paint"]),
        ('material = "paint"\n\n[[obstacles]]', 'material = "brick"\n\n[[obstacles]]', ["walls[0].material", "brick"]),
        ("color = [0.8, 0.8, 0.8]", "color = [0.8, 1.5, 0.8]", ["materials.paint.color", "[0, 1]"]),
        ("height_m = 0.5", "height_m = 0.5\npolygon = [[0, 0], [1, 0], [1, 1]]", ["obstacles[0]", "polygon", "box"]),
        ("yaw_deg = 90.0", "yaw_deg = 90.0\ncolour = 3", ["station.colour"]),
        ("height_m = 0.5", "height_m = -0.5", ["obstacles[0].height_m"]),
        ('floor = "tiles"', 'floor = "marble"', ["floor", "marble"]),
        ("start = [1.0, 1.0, 90.0]", "start = [1.0, 1.0]", ["start"]),
    ],
)
def test_a_bad_field_is_named(tmp_path: Path, old: str, new: str, names: list[str]) -> None:
    assert old in _GOOD
    path = _write(tmp_path, _GOOD.replace(old, new, 1))
    message = _error(path)
    assert str(path) in message
    for name in names:
        assert name in message


def test_missing_walls_are_an_error(tmp_path: Path) -> None:
    text = _GOOD.replace('[[walls]]\npoints = [[0, 0], [4, 0], [4, 3], [0, 3], [0, 0]]\nmaterial = "paint"\n', "")
    assert "[[walls]]" not in text
    message = _error(_write(tmp_path, text))
    assert "'walls'" in message


def test_a_toml_syntax_error_is_one_line(tmp_path: Path) -> None:
    path = _write(tmp_path, _GOOD.replace("ceiling_m = 2.5", "ceiling_m = = 2.5"))
    message = _error(path)
    assert "TOML syntax error" in message
    assert "line 3" in message


def test_a_missing_file_names_the_built_in_worlds(tmp_path: Path) -> None:
    message = _error(tmp_path / "nowhere.toml")
    assert "nowhere.toml" in message
    for name in builtin_worlds():
        assert name in message


def test_an_unknown_world_name_names_the_built_in_worlds() -> None:
    message = _error("moonbase")
    assert "moonbase" in message
    assert "lab" in message
    assert "aibo-arena" in message
