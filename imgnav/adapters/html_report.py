"""The HTML report on disk: ``REPORT_DIR/index.html`` beside ``REPORT_DIR/images/*.png``.

Plain HTML and CSS: no script, no fonts or styles from elsewhere, every picture a local PNG, so
the page reads the same offline. Every text is escaped (``html.escape``). The page and its
pictures are written into a hidden folder first and then moved into place, so a failed write
leaves the previous report as it was.

The report's data comes from :mod:`imgnav.api.report`; this module sees it through the small
read-only protocols below (adapters sit under the api layer and do not import it).
"""

from __future__ import annotations

import html
import shutil
import tempfile
from collections.abc import Sequence
from pathlib import Path
from typing import Protocol

import numpy as np
from numpy.typing import NDArray

from imgnav.adapters.image_files import write_image
from imgnav.errors import InputError

IMAGES_DIR = "images"  # the pictures' folder, beside index.html
PAGE = "index.html"


class PictureData(Protocol):
    @property
    def name(self) -> str: ...
    @property
    def image(self) -> NDArray[np.uint8]: ...  # (H, W, 3) uint8 BGR
    @property
    def caption(self) -> str: ...


class TableData(Protocol):
    @property
    def columns(self) -> tuple[str, ...]: ...
    @property
    def rows(self) -> tuple[tuple[str, ...], ...]: ...
    @property
    def caption(self) -> str: ...


class SectionData(Protocol):
    @property
    def kind(self) -> str: ...
    @property
    def title(self) -> str: ...
    @property
    def summary(self) -> str: ...
    @property
    def notes(self) -> tuple[str, ...]: ...
    @property
    def tables(self) -> Sequence[TableData]: ...
    @property
    def pictures(self) -> Sequence[PictureData]: ...


class FailureData(Protocol):
    @property
    def source(self) -> str: ...
    @property
    def message(self) -> str: ...


class ReportData(Protocol):
    @property
    def title(self) -> str: ...
    @property
    def inputs(self) -> tuple[str, ...]: ...
    @property
    def sections(self) -> Sequence[SectionData]: ...
    @property
    def failures(self) -> Sequence[FailureData]: ...
    @property
    def tool_version(self) -> str: ...
    @property
    def params_json(self) -> str: ...
    @property
    def seconds(self) -> float: ...


_STYLE = """
body { font: 15px/1.45 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif; margin: 0 auto; max-width: 1400px;
       padding: 0 1.2em 3em; color: #222; background: #fafafa; }
h1 { margin: .8em 0 .2em; } h2 { border-bottom: 2px solid #ccd; padding-bottom: .2em; margin-top: 1.6em; }
h3 { margin: 1.2em 0 .3em; } .meta, .summary { color: #555; } .summary { font-weight: 600; }
nav ol { columns: 2; } code, pre { font-family: ui-monospace, Menlo, Consolas, monospace; font-size: 13px; }
table { border-collapse: collapse; margin: .5em 1.5em .8em 0; display: inline-table; vertical-align: top; }
caption { text-align: left; color: #555; font-style: italic; padding-bottom: .2em; }
th, td { border: 1px solid #ccd; padding: .2em .6em; text-align: left; } th { background: #eef; }
.strip { display: grid; gap: .8em; grid-template-columns: repeat(auto-fill, minmax(200px, 1fr)); }
.strip.wide { grid-template-columns: repeat(auto-fill, minmax(420px, 1fr)); }
figure { margin: 0; background: #fff; border: 1px solid #dde; padding: .4em; }
figure img { display: block; width: 100%; height: auto; image-rendering: auto; }
figcaption { font-size: 12px; color: #444; margin-top: .3em; overflow-wrap: anywhere; }
.failures { background: #fee; border: 1px solid #e99; padding: .4em 1em; }
"""
_WIDE_PX = 500  # strips of pictures at least this wide (maps, query|match pairs) get fewer, wider columns


def _e(text: object) -> str:
    return html.escape(str(text), quote=True)


def _slug(text: str) -> str:
    return "".join(c if c.isalnum() else "-" for c in text.lower()).strip("-")


def _table(table: TableData) -> str:
    head = "".join(f"<th>{_e(c)}</th>" for c in table.columns)
    body = "".join("<tr>" + "".join(f"<td>{_e(c)}</td>" for c in row) + "</tr>" for row in table.rows)
    caption = f"<caption>{_e(table.caption)}</caption>" if table.caption else ""
    return f"<table>{caption}<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table>"


def _figure(picture: PictureData, file_name: str) -> str:
    h, w = picture.image.shape[:2]
    src = f"{IMAGES_DIR}/{file_name}"
    return (f'<figure><img src="{_e(src)}" width="{w}" height="{h}" alt="{_e(picture.caption)}">'
            f"<figcaption>{_e(picture.caption)}</figcaption></figure>")  # fmt: skip


def _section(section: SectionData, anchor: str, files: dict[int, str]) -> str:
    parts = [f'<article id="{anchor}"><h3>{_e(section.title)}</h3>', f'<p class="summary">{_e(section.summary)}</p>']
    parts += [f"<p>{_e(note)}</p>" for note in section.notes]
    parts += [_table(t) for t in section.tables]
    if section.pictures:
        wide = " wide" if section.pictures[0].image.shape[1] >= _WIDE_PX else ""
        figures = "".join(_figure(p, files[id(p)]) for p in section.pictures)
        parts.append(f'<div class="strip{wide}">{figures}</div>')
    parts.append("</article>")
    return "\n".join(parts)


def render_page(report: ReportData, files: dict[int, str]) -> str:
    """The page's HTML; ``files`` maps ``id(picture)`` to its file name under ``images/``."""
    kinds: dict[str, list[tuple[str, SectionData]]] = {}
    for i, section in enumerate(report.sections):
        kinds.setdefault(section.kind, []).append((f"s{i + 1}-{_slug(section.title)[:40]}", section))
    toc = "".join(f'<li><a href="#{_slug(kind)}">{_e(kind)}</a> ({len(items)})</li>' for kind, items in kinds.items())
    body = [f"<header><h1>{_e(report.title)}</h1>",
            f'<p class="meta">imgnav {_e(report.tool_version)}; inputs: {_e(", ".join(report.inputs))}; '
            f"collected in {report.seconds:.1f} s</p></header>", f"<nav><ol>{toc}</ol></nav>"]  # fmt: skip
    if report.failures:
        lines = "".join(f"<li><code>{_e(f.source)}</code>: {_e(f.message)}</li>" for f in report.failures)
        body.append(f'<section class="failures"><h2>Not reported</h2><ul>{lines}</ul></section>')
    for kind, items in kinds.items():
        body.append(f'<section id="{_slug(kind)}"><h2>{_e(kind)}</h2>')
        body += [_section(s, anchor, files) for anchor, s in items]
        body.append("</section>")
    body.append(f"<details><summary>Parameters</summary><pre>{_e(report.params_json)}</pre></details>")
    return ("<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n"
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{_e(report.title)}</title>\n<style>{_STYLE}</style>\n</head>\n<body>\n"
            + "\n".join(body) + "\n</body>\n</html>\n")  # fmt: skip


def _write_pictures(report: ReportData, folder: Path) -> dict[int, str]:
    files: dict[int, str] = {}
    used: set[str] = set()
    for section in report.sections:
        for picture in section.pictures:
            stem, n = picture.name, 1
            while f"{stem}.png" in used:
                n += 1
                stem = f"{picture.name}-{n}"
            used.add(f"{stem}.png")
            files[id(picture)] = write_image(folder / f"{stem}.png", picture.image).name
    return files


def write_report(report: ReportData, folder: Path) -> Path:
    """Write ``folder/index.html`` and ``folder/images/``, replacing a previous report there.

    Other files in ``folder`` are left alone.

    Returns:
        The path of ``index.html``.

    Raises:
        InputError: the folder cannot be written.
    """
    folder = Path(folder)
    try:
        folder.mkdir(parents=True, exist_ok=True)
        staging = Path(tempfile.mkdtemp(prefix=".report-", dir=folder))
    except OSError as err:
        msg = f"cannot write the report into {folder}: {err.strerror}; pass another -o folder"
        raise InputError(msg) from err
    try:
        files = _write_pictures(report, staging / IMAGES_DIR)
        (staging / IMAGES_DIR).mkdir(exist_ok=True)
        (staging / PAGE).write_text(render_page(report, files), encoding="utf-8")
        old = folder / IMAGES_DIR
        if old.exists():
            old.rename(staging / "previous-images")
        (staging / IMAGES_DIR).rename(old)
        (staging / PAGE).replace(folder / PAGE)
    except OSError as err:
        msg = f"cannot write the report into {folder}: {err.strerror or err}; check the folder"
        raise InputError(msg) from err
    finally:
        shutil.rmtree(staging, ignore_errors=True)
    return folder / PAGE


__all__ = ["IMAGES_DIR", "PAGE", "render_page", "write_report"]
