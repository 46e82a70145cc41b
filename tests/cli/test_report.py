"""``imgnav report``: the sections, the page (escaped, no script, every picture local), headless Chromium, errors.

The browser test renders the page in Debian's ``chromium`` (skipped when it is not installed):
every image must load (``naturalWidth > 0``) and nothing may be fetched from the network. Its
screenshot is kept at ``out/test-artifacts/report-screenshot.png``.
"""

from __future__ import annotations

import json
import re
import shutil
import subprocess
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from cli_runner import assert_one_error_line, imgnav

from imgnav.adapters.html_report import IMAGES_DIR, render_page, write_report
from imgnav.api.graph import build_map
from imgnav.api.report import (
    EvenSample,
    Picture,
    Report,
    ReportOptions,
    Section,
    SectionKind,
    Table,
    collect_report,
    evenly,
    safe_name,
)
from imgnav.api.sim import RecordRequest, record_to_file

ARTIFACTS = Path(__file__).resolve().parents[2] / "out" / "test-artifacts"
CHROMIUM = next((shutil.which(n) for n in ("chromium", "chromium-browser") if shutil.which(n)), None)


@pytest.fixture(scope="module")
def runs(tmp_path_factory: pytest.TempPathFactory) -> tuple[Path, Path, Path]:
    """A 3-stop teach run of the lab, its map, and a 2-stop query run (other seed)."""
    folder = tmp_path_factory.mktemp("report-runs")
    teach = record_to_file(RecordRequest("lab", stops=3, seed=1), folder / "teach.mcap").output
    query = record_to_file(RecordRequest("lab", stops=2, seed=2), folder / "query.mcap").output
    lab_map = build_map([teach], folder / "teach.h5").output
    return teach, lab_map, query


@pytest.fixture(scope="module")
def page(runs: tuple[Path, Path, Path], tmp_path_factory: pytest.TempPathFactory) -> tuple[Report, Path]:
    report = collect_report(list(runs), ReportOptions(overlays=4, polar_plots=2, worst=1, queries=4))
    return report, write_report(report, tmp_path_factory.mktemp("report") / "out")


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.images: list[str] = []
        self.links: list[str] = []
        self.tags: set[str] = set()

    def handle_starttag(self, tag: str, attrs: list[tuple[str, str | None]]) -> None:
        self.tags.add(tag)
        found = dict(attrs)
        if tag == "img":
            self.images.append(found.get("src") or "")
        for name in ("href", "src"):
            if found.get(name) and tag != "img":
                self.links.append(found[name] or "")


def test_the_stage_collects_every_section_and_the_page_links_only_local_pictures(page: tuple[Report, Path]) -> None:
    report, index = page
    assert not report.failures, report.failures
    kinds = {s.kind for s in report.sections}
    assert kinds == set(SectionKind) - {SectionKind.PICTURES}
    localise = next(s for s in report.sections if s.kind == SectionKind.LOCALISE)
    assert "recall@1" in localise.summary and localise.pictures
    assert any("IoU" in p.caption for s in report.sections for p in s.pictures)  # the worst frames
    parser = _Links()
    text = index.read_text(encoding="utf-8")
    parser.feed(text)
    assert "script" not in parser.tags and "http" not in " ".join(parser.images + parser.links)
    assert len(parser.images) == sum(len(s.pictures) for s in report.sections) > 10
    for src in parser.images:
        assert src.startswith(f"{IMAGES_DIR}/") and src.endswith(".png")
        assert (index.parent / src).is_file(), src
    assert not [p for p in index.parent.iterdir() if p.name.startswith(".")]  # no staging folder left


def test_text_is_escaped_and_pictures_get_unique_files(tmp_path: Path) -> None:
    img = np.zeros((8, 10, 3), np.uint8)
    section = Section(SectionKind.SUMMARY, "<b>run</b>", "a & b", ("<script>alert(1)</script>",),
                      (Table(("k", "v"), (("<i>", '"q"'),), "c<"),), (Picture("p", img, "x<y"), Picture("p", img, "z")))
    report = Report("t<", ("in<put",), (section,), (), "0", "{}", 0.1)
    index = write_report(report, tmp_path / "r")
    text = index.read_text(encoding="utf-8")
    assert "<script>" not in text and "&lt;script&gt;" in text and "&lt;b&gt;run" in text and "&quot;q&quot;" in text
    assert sorted(p.name for p in (tmp_path / "r" / IMAGES_DIR).iterdir()) == ["p-2.png", "p.png"]
    assert 'width="10" height="8"' in render_page(report, {id(p): "p.png" for p in section.pictures})
    write_report(report, tmp_path / "r")  # a second report replaces the first one's pictures
    assert len(list((tmp_path / "r" / IMAGES_DIR).iterdir())) == 2


def test_subsampling_keeps_evenly_spaced_items_with_both_ends() -> None:
    assert evenly(list(range(10)), 4) == [0, 3, 6, 9] and evenly([1, 2], 5) == [1, 2] and evenly([1], 0) == []
    sample: EvenSample[int] = EvenSample(3)
    for i in range(100):
        sample.add(i if sample.wants() else None)
    got = sample.items()
    assert len(got) == 3 and got[0] == 0 and got == tuple(sorted(got))
    assert safe_name("a/b c:ü.png") == "a_b_c__.png"


def test_the_cli_reports_a_map_and_exits_0(runs: tuple[Path, Path, Path], tmp_path: Path) -> None:
    r = imgnav("report", runs[1], "-o", tmp_path / "rep", "--json")
    assert r.returncode == 0, r.stderr
    result = json.loads(r.stdout)
    assert {s["kind"] for s in result["sections"]} >= {"Maps", "Planned routes", "Evaluation against ground truth"}
    assert Path(result["report"]).is_file()


@pytest.mark.parametrize("name", ["missing.mcap", "notes.txt"])
def test_a_bad_input_alone_is_one_error_line_and_exit_1(tmp_path: Path, name: str) -> None:
    path = tmp_path / name
    if name.endswith(".txt"):
        path.write_text("not a run")
    line = assert_one_error_line(imgnav("report", path, "-o", tmp_path / "rep"))
    assert name in line and ("no such file" in line or "unknown kind" in line)
    assert not (tmp_path / "rep").exists()


def test_a_truncated_run_is_reported_and_the_others_still_are(runs: tuple[Path, Path, Path], tmp_path: Path) -> None:
    data = runs[0].read_bytes()
    cut = tmp_path / "cut.mcap"
    cut.write_bytes(data[: len(data) // 2])
    r = imgnav("report", cut, runs[1], "-o", tmp_path / "rep")
    assert r.returncode == 3, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: ") and "cut.mcap is damaged" in lines[0]
    assert "Traceback" not in r.stderr
    text = (tmp_path / "rep" / "index.html").read_text(encoding="utf-8")
    assert "Not reported" in text and "truncated" in text and "teach.h5" in text


_CHECK = """<script>
window.addEventListener("load", () => {
  const images = Array.from(document.images);
  const result = {
    images: images.length,
    broken: images.filter((i) => !(i.complete && i.naturalWidth > 0)).map((i) => i.getAttribute("src")),
    resources: performance.getEntriesByType("resource").map((e) => e.name),
  };
  const out = document.createElement("pre");
  out.id = "imgnav-check";
  out.textContent = JSON.stringify(result);
  document.body.appendChild(out);
});
</script>"""


def _chromium(*args: str, profile: Path) -> subprocess.CompletedProcess[str]:
    flags = ["--headless=new", "--no-sandbox", "--disable-gpu", "--no-first-run", "--disable-background-networking",
             "--disable-component-update", "--disable-sync", "--disable-extensions", "--disable-default-apps",
             "--hide-scrollbars", f"--user-data-dir={profile}"]  # fmt: skip
    assert CHROMIUM is not None
    return subprocess.run([CHROMIUM, *flags, *args], capture_output=True, text=True, timeout=60, check=False)


def _page_requests(net_log: Path) -> list[str]:
    """URLs that a page (any web origin, the file page's opaque "null" one included) asked the network for.

    Chromium's own background requests (time sync, sign-in) carry the initiator "not an origin";
    file:// loads do not reach the network stack at all.
    """
    log = json.loads(net_log.read_text(encoding="utf-8"))
    start = log["constants"]["logEventTypes"]["URL_REQUEST_START_JOB"]
    starts = [e.get("params", {}) for e in log["events"] if e["type"] == start]
    return [p.get("url", "?") for p in starts if p.get("initiator", "not an origin") != "not an origin"]


@pytest.mark.skipif(CHROMIUM is None, reason="no chromium binary (Debian: apt-get install chromium)")
def test_the_page_renders_in_headless_chromium_offline(page: tuple[Report, Path], tmp_path: Path,
                                                       capsys: pytest.CaptureFixture[str]) -> None:
    _report, index = page
    # the check runs in a test-only copy of the page (the report itself has no script), beside it
    wrapper = index.with_name("check.html")
    wrapper.write_text(index.read_text(encoding="utf-8").replace("</body>", _CHECK + "\n</body>"), encoding="utf-8")
    net_log = tmp_path / "net-log.json"
    r = _chromium("--virtual-time-budget=10000", f"--log-net-log={net_log}", "--dump-dom", wrapper.as_uri(),
                  profile=tmp_path / "profile")  # fmt: skip
    assert r.returncode == 0, r.stderr[-2000:]
    found = re.search(r'<pre id="imgnav-check">(.*?)</pre>', r.stdout, re.S)
    assert found is not None, r.stdout[-2000:]
    result = json.loads(found.group(1).replace("&quot;", '"').replace("&amp;", "&"))
    assert result["images"] > 10 and result["broken"] == []
    assert all(url.startswith("file://") for url in result["resources"]), result["resources"]
    assert _page_requests(net_log) == []
    ARTIFACTS.mkdir(parents=True, exist_ok=True)
    shot = ARTIFACTS / "report-screenshot.png"
    r = _chromium("--window-size=1280,4000", f"--screenshot={shot}", index.as_uri(), profile=tmp_path / "profile")
    assert r.returncode == 0 and shot.stat().st_size > 10_000, r.stderr[-2000:]
    with capsys.disabled():
        print(f"\nreport screenshot (chromium {_chromium('--version', profile=tmp_path / 'profile').stdout.strip()}): "
              f"{shot}")
