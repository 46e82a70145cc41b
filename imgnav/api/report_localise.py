"""Report section of a query run localised on a map: scores, a table of answers, query|match pictures."""

from __future__ import annotations

from pathlib import Path

from imgnav.adapters.map_store import load_map
from imgnav.adapters.mcap import open_session
from imgnav.api.localise import PANORAMA_MAX_TILT_RAD, LocaliseOptions, eval_localise, localise_inputs, open_localiser
from imgnav.api.report_model import (
    EvenSample,
    OnStep,
    Picture,
    ReportOptions,
    Section,
    SectionKind,
    Table,
    evenly,
    safe_name,
)
from imgnav.errors import ImgnavError
from imgnav.localise.draw import draw_match, stored_image
from imgnav.localise.localiser import Localisation, Localiser, verified_score
from imgnav.session import Frame

PICTURED_QUERIES = 6  # of the listed queries, this many evenly spaced ones are pictured (plus the worst)


def _is_query(frame: Frame) -> bool:
    """A zero-tilt frame (the map holds zero-tilt panoramas, [S08] II-C), as ``imgnav localise`` takes them."""
    return frame.head is None or abs(frame.head.tilt_rad) <= PANORAMA_MAX_TILT_RAD


def _sample_queries(run: Path, count: int) -> tuple[list[Frame], bool]:
    """An evenly spaced subsample of the run's queries, and whether the run has ground-truth poses."""
    sample: EvenSample[Frame] = EvenSample(count)
    truth = False
    for frame in open_session(run).frames():
        if _is_query(frame):
            truth = truth or (frame.truth is not None and frame.truth.pose is not None)
            sample.add(frame if sample.wants() else None)
    return list(sample.items()), truth


def _match_picture(loc: Localiser, frame: Frame, answer: Localisation, stem: str) -> Picture | None:
    """The query beside its best stored image with the verified matches, as ``localise --png`` draws it."""
    best = answer.best
    if best is None:
        return None
    view = loc.graph.nodes[best.node].views[best.view]
    query = loc.features(frame.image)
    _matches, _score, pairs = verified_score(query, view.features, loc.params)
    label = f"{frame.frame_id} -> node {best.node} ({view.frame_id}): {best.score} verified" + (
        "" if answer.localised else " - not localised")
    picture = draw_match(frame.image, stored_image(view), query, view.features, pairs, label)
    return Picture(safe_name(f"{stem}-match-{frame.frame_id}"), picture, label)


def _answer_row(frame: Frame, answer: Localisation) -> tuple[str, ...]:
    b = answer.best
    node = str(b.node) if b is not None and answer.localised else "-"
    return (frame.frame_id, node, b.frame_id if b else "-", str(b.score if b else 0), str(b.matches if b else 0),
            "yes" if answer.localised else "no")  # fmt: skip


def _answers(loc: Localiser, frames: list[Frame], stem: str, worst: int) -> tuple[Table, tuple[Picture, ...]]:
    answers = [(f, loc.localise(f.frame_id, loc.features(f.image))) for f in frames]
    rows = tuple(_answer_row(f, a) for f, a in answers)
    table = Table(("query", "node", "stored image", "verified", "matches", "localised"), rows,
                  f"{len(rows)} queries, evenly spaced over the run")  # fmt: skip
    shown = {id(f) for f, _a in evenly(answers, PICTURED_QUERIES)}
    by_score = sorted(answers, key=lambda fa: (fa[1].best.score if fa[1].best else -1))
    worst_ids = {id(f) for f, _a in by_score[:worst]}
    pictures = []
    for f, a in answers:
        if id(f) in shown or id(f) in worst_ids:
            picture = _match_picture(loc, f, a, stem)
            if picture is not None:
                pictures.append(picture)
    return table, tuple(pictures)


def _score_rows(map_path: Path, run: Path, opts: ReportOptions, truth: bool, notes: list[str]
                ) -> tuple[Table, str]:  # fmt: skip
    """Scores against the truth (``eval localise``), else the counts of ``localise``; and a summary line."""
    options = LocaliseOptions(params=opts.params)
    if truth and opts.evaluate:
        try:
            ev = eval_localise(map_path, run, options)
        except ImgnavError as err:
            notes.append(f"not scored against ground truth: {err}")
        else:
            rows: tuple[tuple[str, str], ...] = (("queries", str(ev.queries)), ("recall@1", f"{ev.recall_at_1:.3f}"),
                    ("recall@5", f"{ev.recall_at_5:.3f}"), ("PR AUC", f"{ev.pr_auc:.3f}"),
                    ("localised", f"{ev.localised} of {ev.queries}"),
                    ("median latency", f"{ev.median_latency_ms:.1f} ms per query after feature extraction"),
                    ("correct when", ev.criterion))  # fmt: skip
            table = Table(("score", "value"), rows, f"as 'imgnav eval localise {map_path.name} {run.name}'")
            return table, f"recall@1 {ev.recall_at_1:.3f} over {ev.queries} queries"
    report = localise_inputs(map_path, [run], options)
    done = sum(a.localised for a in report.answers)
    rows = (("queries", str(len(report.answers))), ("localised", f"{done} of {len(report.answers)}"),
            ("median latency", f"{report.median_latency_ms:.1f} ms per query after feature extraction"))  # fmt: skip
    table = Table(("quantity", "value"), rows, f"as 'imgnav localise {map_path.name} {run.name}'")
    return table, f"{done} of {len(report.answers)} queries localised"


def localise_sections(map_path: Path, run: Path, opts: ReportOptions, step: OnStep) -> list[Section]:
    """The run localised on the map: scores (against ground truth when the run has it) and pictures.

    Nothing when the run is one of the map's sources (it is not a query then).
    """
    graph = load_map(map_path)
    if any(Path(s).resolve() == run.resolve() for s in graph.sources if not s.startswith("sim:")):
        return []
    step(f"{run.name} on {map_path.name}: localise")
    frames, truth = _sample_queries(run, opts.queries)
    notes: list[str] = []
    scores, summary = _score_rows(map_path, run, opts, truth, notes)
    loc = open_localiser(map_path, opts.params)
    table, pictures = _answers(loc, frames, safe_name(f"{run.stem}-on-{map_path.stem}"), opts.worst)
    notes.append(f"pictured: {PICTURED_QUERIES} evenly spaced queries and the {opts.worst} with the fewest "
                 "verified matches; single-image localisation, query left, stored image right")  # fmt: skip
    return [Section(SectionKind.LOCALISE, f"{run.name} on {map_path.name}", summary, tuple(notes),
                    (scores, table), pictures)]
