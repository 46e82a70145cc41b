"""``imgnav report``: what goes into a run's HTML report, collected as data (no HTML here).

Inputs are runs (``.mcap``), maps (``.h5``) and output folders of other commands. A run that
follows a map on the command line (and is not one of the map's sources) is that map's query
run: it is localised against it. Every picture is drawn by the code the commands use
(``segment``, ``horizons``, ``graph inspect --png``, ``plan --png``, ``localise --png``,
``sim map``); the HTML adapter (:mod:`imgnav.adapters.html_report`) only writes them out.

A bad input (missing, truncated, an unknown kind) becomes one :class:`InputFailure`; the others
are still reported.
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from imgnav import __version__
from imgnav.adapters.frame_sources import InputFailure
from imgnav.api.graph import params_json
from imgnav.api.report_localise import localise_sections
from imgnav.api.report_map import map_sections
from imgnav.api.report_model import (
    EvenSample,
    OnStep,
    Picture,
    Report,
    ReportOptions,
    Section,
    SectionKind,
    Table,
    evenly,
    safe_name,
)
from imgnav.api.report_session import folder_sections, run_sections
from imgnav.errors import ImgnavError, InputError

MAP_SUFFIXES = frozenset({".h5", ".hdf5"})


@dataclass(frozen=True, slots=True)
class _Input:
    path: Path
    kind: str  # run, map, folder
    maps_before: tuple[Path, ...]  # for a run: the nearest map before it on the command line


def _kind(path: Path) -> str:
    if path.is_dir():
        return "folder"
    if not path.exists():
        msg = f"{path}: no such file or folder"
        raise InputError(msg)
    if path.suffix.lower() == ".mcap":
        return "run"
    if path.suffix.lower() in MAP_SUFFIXES:
        return "map"
    msg = f"{path}: unknown kind of input; pass a run (.mcap), a map (.h5) or an output folder of imgnav"
    raise InputError(msg)


def _classify(paths: Sequence[Path], failures: list[InputFailure]) -> list[_Input]:
    found: list[_Input] = []
    last_map: Path | None = None
    seen: set[Path] = set()
    for raw in paths:
        path = Path(raw)
        try:
            kind = _kind(path)
        except ImgnavError as err:
            failures.append(InputFailure(str(path), str(err)))
            continue
        if path.resolve() in seen:
            continue
        seen.add(path.resolve())
        if kind == "map":
            last_map = path
        found.append(_Input(path, kind, (last_map,) if kind == "run" and last_map is not None else ()))
    return found


def collect_report(inputs: Sequence[Path], options: ReportOptions | None = None, exclude: Path | None = None,
                   on_step: OnStep | None = None) -> Report:  # fmt: skip
    """Collect every section of the report of ``inputs`` (runs, maps, output folders).

    Args:
        inputs: ``.mcap`` runs, ``.h5`` maps and folders; a run after a map is localised against it.
        options: how much to show.
        exclude: a folder not to take pictures from (the report's own output).
        on_step: progress callback, called with a short description of each step.

    Returns:
        The report; ``failures`` lists each input (or part) that could not be reported, one line each.
    """
    opts = options or ReportOptions()
    t0 = time.perf_counter()
    failures: list[InputFailure] = []
    sections: list[Section] = []
    step = on_step or (lambda _text: None)
    for item in _classify(inputs, failures):
        try:
            if item.kind == "run":
                sections += run_sections(item.path, opts, failures, step)
                for map_path in item.maps_before:
                    sections += localise_sections(map_path, item.path, opts, step)
            elif item.kind == "map":
                sections += map_sections(item.path, opts, step)
            else:
                sections += folder_sections(item.path, opts, exclude, step)
        except ImgnavError as err:
            failures.append(InputFailure(str(item.path), str(err)))
    order = list(SectionKind)
    sections.sort(key=lambda s: order.index(s.kind))  # stable: input order within a kind
    return Report(opts.title, tuple(str(p) for p in inputs), tuple(sections), tuple(failures), __version__,
                  params_json(opts.params), time.perf_counter() - t0)  # fmt: skip


__all__ = ["MAP_SUFFIXES", "EvenSample", "OnStep", "Picture", "Report", "ReportOptions", "Section", "SectionKind",
           "Table", "collect_report", "evenly", "safe_name"]  # fmt: skip
