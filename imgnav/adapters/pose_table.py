"""The per-frame pose table that ``session import --poses`` reads (CSV with a header row).

Columns: ``frame_id, x_m, y_m, yaw_rad`` are required; ``stamp_ns, pan_rad, tilt_rad`` optional.
``frame_id`` is the image file's stem. Any other column is an error naming it.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from pathlib import Path

from imgnav.errors import InputError
from imgnav.session import HeadAngles, Pose2D

REQUIRED = ("frame_id", "x_m", "y_m", "yaw_rad")
OPTIONAL = ("stamp_ns", "pan_rad", "tilt_rad")


@dataclass(frozen=True, slots=True)
class PoseRow:
    """One row of the table."""

    pose: Pose2D
    stamp_ns: int | None
    head: HeadAngles | None


def _number(path: Path, line: int, column: str, text: str | None) -> float:
    if text is None:  # csv.DictReader's value for the columns of a short row
        msg = f"{path}:{line}: column '{column}' is missing (the row has too few fields)"
        raise InputError(msg)
    try:
        value = float(text)
    except ValueError as err:
        msg = f"{path}:{line}: column '{column}' is not a number: {text!r}"
        raise InputError(msg) from err
    if not math.isfinite(value):
        msg = f"{path}:{line}: column '{column}' must be finite, got {text!r}"
        raise InputError(msg)
    return value


def _integer(path: Path, line: int, column: str, text: str) -> int:
    try:
        return int(text)
    except ValueError as err:
        msg = f"{path}:{line}: column '{column}' is not an integer: {text!r}"
        raise InputError(msg) from err


def read_pose_table(path: Path) -> dict[str, PoseRow]:
    """Rows keyed by frame id; raises InputError naming the file, line and column at fault."""
    path = Path(path)
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            columns = [c.strip() for c in (reader.fieldnames or [])]
            missing = [c for c in REQUIRED if c not in columns]
            unknown = [c for c in columns if c not in REQUIRED + OPTIONAL]
            if missing or unknown:
                bad = missing or unknown
                what = f"{'missing' if missing else 'unknown'} column(s) {', '.join(bad)}"
                msg = f"{path}:1: {what}; expected {', '.join(REQUIRED)} and optionally {', '.join(OPTIONAL)}"
                raise InputError(msg)
            rows: dict[str, PoseRow] = {}
            for raw in reader:
                line = reader.line_num  # the file's line, though DictReader skips blank lines
                row = {k.strip(): (v.strip() if isinstance(v, str) else v) for k, v in raw.items() if k}
                name = str(row["frame_id"])
                if name in rows:
                    msg = f"{path}:{line}: frame_id '{name}' appears twice"
                    raise InputError(msg)
                x, y, yaw = (_number(path, line, c, row[c]) for c in ("x_m", "y_m", "yaw_rad"))
                stamp = _integer(path, line, "stamp_ns", str(row["stamp_ns"])) if row.get("stamp_ns") else None
                head = None
                if bool(row.get("pan_rad")) != bool(row.get("tilt_rad")):
                    msg = f"{path}:{line}: give both pan_rad and tilt_rad, or neither"
                    raise InputError(msg)
                if row.get("pan_rad") and row.get("tilt_rad"):
                    pan = _number(path, line, "pan_rad", row["pan_rad"])
                    head = HeadAngles(pan, _number(path, line, "tilt_rad", row["tilt_rad"]))
                rows[name] = PoseRow(Pose2D(x, y, yaw), stamp, head)
            return rows
    except OSError as err:
        msg = f"{path}: {err.strerror}; pass --poses with a CSV of {', '.join(REQUIRED)}"
        raise InputError(msg) from err
    except (UnicodeDecodeError, csv.Error) as err:
        msg = f"{path}: not a text CSV file ({err}); pass --poses with a CSV of {', '.join(REQUIRED)}"
        raise InputError(msg) from err


def read_waypoints(path: Path) -> list[tuple[float, float]]:
    """A route file: CSV with header ``x_m,y_m``, one waypoint a row, metres in the world frame."""
    path = Path(path)
    try:
        with open(path, newline="") as f:
            reader = csv.DictReader(f)
            columns = [c.strip() for c in (reader.fieldnames or [])]
            if columns != ["x_m", "y_m"]:
                msg = f"{path}:1: a route file has the header 'x_m,y_m', got {','.join(columns) or 'nothing'}"
                raise InputError(msg)
            points = []
            for raw in reader:
                row = {k.strip(): v for k, v in raw.items() if k}
                line = reader.line_num
                points.append((_number(path, line, "x_m", row.get("x_m")), _number(path, line, "y_m", row.get("y_m"))))
    except OSError as err:
        msg = f"{path}: {err.strerror}; pass --route random or a CSV of x_m,y_m waypoints"
        raise InputError(msg) from err
    if not points:
        msg = f"{path}: the route lists no waypoints"
        raise InputError(msg)
    return points


def read_pose_lines(path: Path) -> list[tuple[tuple[float, float, float], tuple[float, float, float, float]]]:
    """A ``tx ty tz qx qy qz qw`` file (one camera-to-world pose per line, TUM order without stamps).

    Returns:
        ((tx, ty, tz), (qx, qy, qz, qw)) per non-empty line.

    Raises:
        InputError: a line has not seven numbers.
    """
    poses = []
    for number, line in enumerate(path.read_text().splitlines(), start=1):
        if not line.strip() or line.lstrip().startswith("#"):
            continue
        fields = line.split()
        if len(fields) != 7:
            msg = f"{path.name}:{number}: expected 'tx ty tz qx qy qz qw', got {len(fields)} fields"
            raise InputError(msg)
        v = [_number(path, number, name, text) for name, text in zip(("tx", "ty", "tz", "qx", "qy", "qz", "qw"),
                                                                      fields, strict=True)]  # fmt: skip
        poses.append(((v[0], v[1], v[2]), (v[3], v[4], v[5], v[6])))
    return poses


def read_truth_list(path: Path) -> dict[str, tuple[str, ...]]:
    """A localisation truth list: for each query, the stored views that count as a correct answer.

    CSV with a header, one row a query, as place-recognition benchmarks list their positives:
    ``query,positives`` (positives: stored frame ids or node ids, separated by spaces or ``;``),
    or ``query,node`` (one each). Returns query -> its positives.

    Raises:
        InputError: the file is missing, lacks the columns, names a query twice or a query without positives.
    """
    try:
        text = path.read_text()
    except OSError as err:
        msg = f"{path}: {err.strerror}; pass a CSV with the header 'query,positives' (or 'query,node')"
        raise InputError(msg) from err
    reader = csv.DictReader(text.splitlines())
    fields = set(reader.fieldnames or ())
    column = "positives" if "positives" in fields else "node"
    if "query" not in fields or column not in fields:
        msg = f"{path}: the header must be 'query,positives' (or 'query,node'), got {reader.fieldnames}"
        raise InputError(msg)
    out: dict[str, tuple[str, ...]] = {}
    for line, row in enumerate(reader, start=2):
        query = (row.get("query") or "").strip()
        positives = tuple((row.get(column) or "").replace(";", " ").split())
        if not query or not positives:
            msg = f"{path}:{line}: both 'query' and '{column}' are needed"
            raise InputError(msg)
        if query in out:
            msg = f"{path}:{line}: query {query!r} is listed twice"
            raise InputError(msg)
        out[query] = positives
    return out
