"""Checks for values parsed from config files; each error names the file and the key."""

from __future__ import annotations

import dataclasses
import difflib
import enum
import math
from collections.abc import Callable, Collection, Mapping
from typing import Any, TypeVar

import numpy as np

from imgnav.errors import CalibrationError, InputError

_T = TypeVar("_T")


def reject_unknown(
    data: Mapping[str, object],
    allowed: Collection[str],
    source: str,
    prefix: str = "",
    error: type[InputError] = CalibrationError,
) -> None:
    for key in data:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f"; did you mean '{close[0]}'?" if close else ""
            msg = f"{source}: unknown key '{prefix}{key}'; expected one of {', '.join(allowed)}{hint}"
            raise error(msg)


def describe(value: object) -> str:
    return f"{type(value).__name__} {value!r:.40}"


def int_value(value: object, key: str, source: str, error: type[InputError] = CalibrationError) -> int:
    if isinstance(value, bool) or not isinstance(value, int | np.integer):
        msg = f"{source}: '{key}' must be an integer, got {describe(value)}"
        raise error(msg)
    return int(value)


def float_value(value: object, key: str, source: str, error: type[InputError] = CalibrationError) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float | np.integer | np.floating):
        msg = f"{source}: '{key}' must be a number, got {describe(value)}"
        raise error(msg)
    if not math.isfinite(value):
        msg = f"{source}: '{key}' must be finite, got {value}"
        raise error(msg)
    return float(value)


def str_value(value: object, key: str, source: str, error: type[InputError] = CalibrationError) -> str:
    if not isinstance(value, str):
        msg = f"{source}: '{key}' must be a string, got {describe(value)}"
        raise error(msg)
    return value


def with_source(source: str, build: Callable[[], _T]) -> _T:
    """Run a record constructor, prefixing its validation message with the file name."""
    try:
        return build()
    except CalibrationError as err:
        msg = f"{source}: {err}"
        raise CalibrationError(msg) from err


def field_keys(record: Any) -> list[str]:
    names = [f.name for f in dataclasses.fields(record)]
    return names + [n.removesuffix("_rad") + "_deg" for n in names if n.endswith("_rad")]


def _value(current: Any, value: object, key: str, source: str, error: type[InputError]) -> Any:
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
    raise error(msg)


def replace_from_table(record: Any, table: Mapping[str, object], source: str, prefix: str = "",
                       error: type[InputError] = CalibrationError) -> Any:
    """``record`` (a dataclass) with the fields ``table`` names replaced, each converted to the field's type.

    A ``_deg`` key sets the ``_rad`` field of the same stem (a number or a list, in degrees).

    Raises:
        error: an unknown key, or a value of the wrong type (the message names the file and the key).
    """
    reject_unknown(table, field_keys(record), source, prefix=prefix, error=error)
    changes: dict[str, Any] = {}
    for key, value in table.items():
        field_name, to_rad = (key.removesuffix("_deg") + "_rad", True) if key.endswith("_deg") else (key, False)
        current = getattr(record, field_name)
        if to_rad:
            value = _deg(value, key, source, error)
        changes[field_name] = _value(current, value, f"{prefix}{key}", source, error)
    return dataclasses.replace(record, **changes)


def _deg(value: object, key: str, source: str, error: type[InputError]) -> Any:
    """Degrees (a number, or a list of numbers) in radians; a ConfigError naming the key otherwise."""
    if isinstance(value, list):
        return [_deg(v, f"{key}[{i}]", source, error) for i, v in enumerate(value)]
    if isinstance(value, int | float) and not isinstance(value, bool):
        if not math.isfinite(value):
            msg = f"{source}: '{key}' must be finite, got {value}"
            raise error(msg)
        return math.radians(value)
    msg = f"{source}: '{key}' must be a number of degrees, got {describe(value)}"
    raise error(msg)
