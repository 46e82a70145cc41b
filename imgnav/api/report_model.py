"""The data of an ``imgnav report``: sections of titles, notes, tables and pictures (no HTML here)."""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field
from enum import StrEnum
from typing import Generic, TypeVar

import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.frame_sources import InputFailure
from imgnav.params import Params

T = TypeVar("T")
OnStep = Callable[[str], None]  # called with what is being done ("lab-teach.mcap: floor")


class SectionKind(StrEnum):
    """The report's sections, in page order."""

    SUMMARY = "Session summary"
    FLOOR = "Floor segmentation"
    POLAR = "Polar plots and frontiers"
    MAP = "Maps"
    LOCALISE = "Localisation"
    ROUTE = "Planned routes"
    EVALUATION = "Evaluation against ground truth"
    PICTURES = "Output folders"


@dataclass(frozen=True, slots=True, eq=False)
class Picture:
    """One picture of the report.

    Attributes:
        name: file stem, unique in the report (letters, digits, ``-``, ``_``, ``.``).
        image: (H, W, 3) uint8 BGR, as the drawing code returns it.
        caption: what it shows.
    """

    name: str
    image: NDArray[np.uint8]
    caption: str


@dataclass(frozen=True, slots=True)
class Table:
    """A table of text cells (numbers already formatted)."""

    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    caption: str = ""


@dataclass(frozen=True, slots=True, eq=False)
class Section:
    """One block of the page: a title, short notes, tables and a strip of pictures.

    Attributes:
        kind: which part of the page it belongs to.
        title: its heading (names the input it came from).
        summary: one line for the command's summary table.
        notes: short paragraphs (e.g. why a score is missing).
        tables: its tables.
        pictures: its pictures, shown as a strip.
    """

    kind: SectionKind
    title: str
    summary: str
    notes: tuple[str, ...] = ()
    tables: tuple[Table, ...] = ()
    pictures: tuple[Picture, ...] = ()


@dataclass(frozen=True, slots=True, eq=False)
class Report:
    """Everything the page shows, and what could not be reported."""

    title: str
    inputs: tuple[str, ...]
    sections: tuple[Section, ...]
    failures: tuple[InputFailure, ...]
    tool_version: str
    params_json: str  # the resolved parameters, recorded with every result
    seconds: float


@dataclass(frozen=True, slots=True)
class ReportOptions:
    """How much goes into the report (long runs are subsampled so it stays quick)."""

    params: Params = field(default_factory=Params)
    overlays: int = 12  # floor overlays in the strip
    polar_plots: int = 6  # polar plots in the strip
    worst: int = 3  # worst frames, stops or queries shown per scored stage
    queries: int = 12  # query answers listed; the first 6 of them pictured
    evaluate: bool = True  # score against ground truth when the log has it
    title: str = "imgnav report"


def evenly(items: Sequence[T], count: int) -> list[T]:
    """At most ``count`` items, evenly spaced, the first and last included."""
    if count <= 0 or not items:
        return []
    if len(items) <= count:
        return list(items)
    idx = np.unique(np.linspace(0, len(items) - 1, count).round().astype(np.int64))
    return [items[int(i)] for i in idx]


def safe_name(text: str) -> str:
    """``text`` as a file stem: anything but letters, digits, ``-``, ``_`` and ``.`` becomes ``_``."""
    cleaned = "".join(c if c.isascii() and (c.isalnum() or c in "-_.") else "_" for c in text)
    return cleaned.strip(".") or "picture"


class EvenSample(Generic[T]):
    """An evenly spaced subsample of a stream of unknown length: at most ``count`` items in the end.

    Ask :meth:`wants` before making an item (pictures are costly), then :meth:`add` it (or None).
    At most 2 x ``count`` items are held: when full, every other one goes and the stride doubles.
    """

    def __init__(self, count: int) -> None:
        self.count, self.stride, self.seen = count, 1, 0
        self._kept: list[T] = []

    def wants(self) -> bool:
        return self.count > 0 and self.seen % self.stride == 0

    def add(self, item: T | None) -> None:
        if item is not None:
            self._kept.append(item)
            if len(self._kept) > 2 * self.count:
                self._kept, self.stride = self._kept[::2], self.stride * 2
        self.seen += 1

    def items(self) -> tuple[T, ...]:
        return tuple(evenly(self._kept, self.count))


__all__ = ["EvenSample", "OnStep", "Picture", "Report", "ReportOptions", "Section", "SectionKind", "Table", "evenly",
           "safe_name"]  # fmt: skip
