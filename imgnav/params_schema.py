"""Load :class:`imgnav.params.Params` from a parsed TOML table: one table per stage, unknown keys rejected.

::

    [floor]
    prior_strength = 1.5
    [frontier]
    min_width_deg = 30      # angles may be given in degrees with a ``_deg`` key for a ``_rad`` field
"""

from __future__ import annotations

import dataclasses
import enum
import math
from collections.abc import Mapping
from typing import Any

from imgnav.errors import ConfigError
from imgnav.params import Params
from imgnav.session.config_values import describe, reject_unknown


def _keys(stage: Any) -> list[str]:
    names = [f.name for f in dataclasses.fields(stage)]
    return names + [n.removesuffix("_rad") + "_deg" for n in names if n.endswith("_rad")]


def _value(current: Any, value: object, key: str, source: str) -> Any:
    """``value`` converted to the type of the field's current value, or a ConfigError naming the key."""
    if isinstance(current, bool):
        if isinstance(value, bool):
            return value
    elif isinstance(current, enum.Enum):
        try:
            return type(current)(value)
        except ValueError:
            pass
    elif isinstance(current, int):
        if isinstance(value, int) and not isinstance(value, bool):
            return value
    elif isinstance(current, float):
        if isinstance(value, int | float) and not isinstance(value, bool) and math.isfinite(value):
            return float(value)
    elif isinstance(current, str):
        if isinstance(value, str):
            return value
    elif isinstance(current, tuple) and isinstance(value, list) and all(isinstance(v, int | float) for v in value):
        return tuple(float(v) for v in value)
    msg = f"{source}: '{key}' must be like {current!r}, got {describe(value)}"
    raise ConfigError(msg)


def _stage(stage: Any, table: object, name: str, source: str) -> Any:
    if not isinstance(table, Mapping):
        msg = f"{source}: [{name}] must be a table, got {describe(table)}"
        raise ConfigError(msg)
    reject_unknown(table, _keys(stage), source, prefix=f"{name}.", error=ConfigError)
    changes: dict[str, Any] = {}
    for key, value in table.items():
        field_name, to_rad = (key.removesuffix("_deg") + "_rad", True) if key.endswith("_deg") else (key, False)
        current = getattr(stage, field_name)
        if to_rad:
            value = [math.radians(v) for v in value] if isinstance(value, list) else _deg(value, key, source)
        changes[field_name] = _value(current, value, f"{name}.{key}", source)
    return dataclasses.replace(stage, **changes)


def _deg(value: object, key: str, source: str) -> float:
    if isinstance(value, int | float) and not isinstance(value, bool):
        return math.radians(value)
    msg = f"{source}: '{key}' must be a number of degrees, got {describe(value)}"
    raise ConfigError(msg)


def params_from_dict(data: Mapping[str, object], source: str, base: Params | None = None) -> Params:
    """``base`` (the defaults) with the stages and fields the table names replaced."""
    params = base or Params()
    stages = [f.name for f in dataclasses.fields(params)]
    reject_unknown(data, stages, source, error=ConfigError)
    changes = {name: _stage(getattr(params, name), table, name, source) for name, table in data.items()}
    return dataclasses.replace(params, **changes)
