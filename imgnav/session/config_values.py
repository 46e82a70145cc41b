"""Checks for values parsed from config files; each error names the file and the key."""

from __future__ import annotations

import difflib
import math
from collections.abc import Callable, Collection, Mapping
from typing import TypeVar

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
