"""TOML files: simulator worlds (built in, or a user's own) and stage parameters (``--params``)."""

from __future__ import annotations

import tomllib
from importlib import resources
from pathlib import Path

from imgnav.errors import ConfigError
from imgnav.params import Params
from imgnav.params_schema import params_from_dict
from imgnav.sim.world import World
from imgnav.sim.world_schema import world_from_dict

_BUILTIN = resources.files("imgnav.sim") / "worlds"


def builtin_worlds() -> list[str]:
    """Names of the worlds that ship with imgnav."""
    return sorted(e.name.removesuffix(".toml") for e in _BUILTIN.iterdir() if e.name.endswith(".toml"))


def load_world(name_or_path: str | Path) -> World:
    """A built-in world by name (``lab``), or a world TOML file by path.

    Raises:
        ConfigError: no such world or file, bad TOML, or a field is wrong (the message names it).
    """
    text_path = str(name_or_path)
    builtin = _BUILTIN / f"{text_path}.toml"
    if "/" not in text_path and not text_path.endswith(".toml") and builtin.is_file():
        source = f"{text_path} (built-in)"
        return world_from_dict(_parse_toml(builtin.read_text(encoding="utf-8"), source), source)
    hint = f"pass a built-in world ({', '.join(builtin_worlds())}) or a world .toml file"
    return world_from_dict(_read_toml(Path(name_or_path), hint), str(name_or_path))


def load_params(path: Path) -> Params:
    """Stage parameters from a TOML file (``[floor]``, ``[horizon]``, ``[frontier]``, ...)."""
    return params_from_dict(_read_toml(Path(path), "pass --params with a TOML file of [stage] tables"), str(path))


def _read_toml(path: Path, hint: str) -> dict[str, object]:
    """A TOML file's table; a missing, unreadable or malformed file is one ConfigError line."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as err:
        reason = getattr(err, "strerror", None) or "not a UTF-8 text file"
        msg = f"{path}: {reason}; {hint}"
        raise ConfigError(msg) from err
    return _parse_toml(text, str(path))


def _parse_toml(text: str, source: str) -> dict[str, object]:
    try:
        return tomllib.loads(text)
    except tomllib.TOMLDecodeError as err:
        msg = f"{source}: TOML syntax error: {err}; fix the file"
        raise ConfigError(msg) from err
