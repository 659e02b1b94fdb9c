"""The figures of `rmr-tui trials`: per pair or per arena and overall, as a Rich table or JSON.

What the competition scores: how often the robot arrives, how fast against the shortest-path
bound (the shortest path on the true world divided by the top speed), how close it stops in
truth, and bumps. The runs themselves are ``rmr_tui.headless.trials``.
"""

from __future__ import annotations

import math
import statistics
from collections.abc import Iterable
from dataclasses import asdict, dataclass
from typing import Any

from rmr_tui.headless.output_encoding import ARROW, ASCII_ARROW, can_show
from rmr_tui.headless.run import RunReport
from rmr_tui.headless.trials import Arena, Pair, Results


@dataclass
class PairSummary:
    """The figures of one pair over its seeds."""

    pair: str
    shortest_m: float | None
    bound_s: float | None
    runs: int
    reached: int
    time_median_s: float | None
    time_worst_s: float | None
    error_median_m: float | None
    error_worst_m: float | None
    collisions: int


@dataclass
class ArenaSummary:
    """The figures of one arena over its pairs and seeds."""

    arena: str
    pairs: int
    runs: int
    reached: int
    time_ratio_median: float | None
    error_median_m: float | None
    error_p95_m: float | None
    error_worst_m: float | None
    collisions: int


def summarise(pairs: list[Pair], shortest: list[float | None], results: Iterable[tuple[int, int, RunReport]],
              max_speed: float) -> tuple[list[PairSummary], dict[str, Any]]:
    """Per pair, and over everything."""
    by_pair = _by_pair(len(pairs), results)
    rows = []
    for i, pair in enumerate(pairs):
        reports = by_pair[i]
        reached = [r for r in reports if r.reached]
        times = [r.time_s for r in reached]
        errors = [r.error_m for r in reached if r.error_m is not None]
        length = shortest[i]
        bound = length / max_speed if length is not None else None
        rows.append(PairSummary(
            pair=pair.label(), shortest_m=_round(shortest[i]), bound_s=_round(bound), runs=len(reports),
            reached=len(reached), time_median_s=_median(times), time_worst_s=_max(times),
            error_median_m=_median(errors, 4), error_worst_m=_max(errors, 4),
            collisions=sum(r.collisions for r in reports),
        ))
    return rows, overall(by_pair, shortest, max_speed)


def summarise_arenas(arenas: list[Arena], shortest: list[float | None], results: Iterable[tuple[int, int, RunReport]],
                     max_speed: float) -> tuple[list[ArenaSummary], dict[str, Any]]:
    """Per arena (``shortest`` and the pair indices run on across the arenas), and overall."""
    by_pair = _by_pair(len(shortest), results)
    rows = []
    first = 0
    for arena in arenas:
        indices = range(first, first + len(arena.pairs))
        first += len(arena.pairs)
        part = overall({i: by_pair[i] for i in indices}, shortest, max_speed)
        rows.append(ArenaSummary(arena.name, len(arena.pairs), part["runs"], part["reached"],
                                 part["time_ratio_median"], part["error_median_m"], part["error_p95_m"],
                                 part["error_worst_m"], part["collisions"]))
    return rows, overall(by_pair, shortest, max_speed)


def overall(by_pair: dict[int, list[RunReport]], shortest: list[float | None], max_speed: float) -> dict[str, Any]:
    """The summary the competition's scoring asks about, over the runs of these pairs."""
    reports = [r for runs in by_pair.values() for r in runs]
    reached = [r for r in reports if r.reached]
    errors = [r.error_m for r in reached if r.error_m is not None]
    ratios = [r.time_s / (length / max_speed) for i, runs in by_pair.items() for r in runs
              if r.reached and (length := shortest[i])]
    return {
        "runs": len(reports),
        "reached": len(reached),
        "success_rate": round(len(reached) / len(reports), 4) if reports else 0.0,
        "within_10cm": sum(e <= 0.10 for e in errors),
        "time_median_s": _median([r.time_s for r in reached]),
        "time_ratio_median": _median(ratios, 3),
        "time_ratio_worst": _max(ratios, 3),
        "error_median_m": _median(errors, 4),
        "error_p95_m": _percentile(errors, 0.95, 4),
        "error_worst_m": _max(errors, 4),
        "collisions": sum(r.collisions for r in reports),
        "failures": sorted({r.reason for r in reports if not r.reached}),
    }


def _by_pair(count: int, results: Iterable[tuple[int, int, RunReport]]) -> dict[int, list[RunReport]]:
    by_pair: dict[int, list[RunReport]] = {i: [] for i in range(count)}
    for index, _, report in results:
        by_pair[index].append(report)
    return by_pair


def _percentile(values: list[float], q: float, digits: int) -> float | None:
    """The nearest-rank ``q`` quantile (the value that ``q`` of them do not exceed)."""
    if not values:
        return None
    ordered = sorted(values)
    return round(ordered[min(len(ordered) - 1, max(0, math.ceil(q * len(ordered)) - 1))], digits)


def trials_json(rows: list[PairSummary] | list[ArenaSummary], summary: dict[str, Any], results: Results,
                settings: dict[str, Any]) -> dict[str, Any]:
    key = "arenas" if rows and isinstance(rows[0], ArenaSummary) else "pairs"
    return {
        "settings": settings,
        "summary": summary,
        key: [asdict(row) for row in rows],
        "runs": [{"pair": i, "seed": seed, **asdict(report)} for i, seed, report in results],
    }


def _median(values: list[float], digits: int = 2) -> float | None:
    return round(statistics.median(values), digits) if values else None


def _max(values: list[float], digits: int = 2) -> float | None:
    return round(max(values), digits) if values else None


def _round(value: float | None, digits: int = 2) -> float | None:
    return None if value is None else round(value, digits)


# Two-line headings, quantity over unit, so the pair table fits 80 columns with every label whole.
PAIR_HEADINGS = (f"pair\nstart {ARROW} goal", "path\nm", "bound\ns", "ok\nruns", "time s\nmedian", "time s\nworst",
                 "err cm\nmedian", "err cm\nworst", "bumps")
COLUMN_PADDING = (0, 0, 0, 1)  # with the box's own blank divider: two spaces between columns
ARENA_HEADINGS = ("arena", "pairs", "ok\nruns", "time x\nmedian", "err cm\nmedian", "err cm\np95", "err cm\nworst",
                  "bumps")


def print_table(rows: list[PairSummary], summary: dict[str, Any], settings: dict[str, Any], console: Any) -> None:
    """The per-pair table and the summary lines, with Rich."""
    title = (f"{settings['navigator']} navigator, noise {settings['noise']}, {settings['seeds']} seeds, "
             f"top speed {settings['max_speed']} m/s")
    caption = ("path: shortest path on the true world; bound: path / top speed; time and err: over the runs that "
               "arrived (err: true distance to the goal)")
    table = _table(title, caption, PAIR_HEADINGS, console)
    for row in rows:
        table.add_row(_pair_text(row.pair, console), _text(row.shortest_m), _text(row.bound_s),
                      f"{row.reached}/{row.runs}", _text(row.time_median_s), _text(row.time_worst_s),
                      _cm(row.error_median_m), _cm(row.error_worst_m), str(row.collisions))
    console.print(table)
    print_summary(summary, console)


def print_arena_table(rows: list[ArenaSummary], summary: dict[str, Any], settings: dict[str, Any],
                      console: Any) -> None:
    """One row per arena and the summary lines, with Rich."""
    title = (f"{settings['navigator']} navigator, {len(rows)} arenas of {settings['worlds']}, noise "
             f"{settings['noise']}, {settings['seeds']} seeds, top speed {settings['max_speed']} m/s")
    caption = ("time: over the runs that arrived, as a multiple of the shortest-path bound; "
               "err: true distance to the goal")
    table = _table(title, caption, ARENA_HEADINGS, console)
    for row in rows:
        table.add_row(row.arena, str(row.pairs), f"{row.reached}/{row.runs}", _text(row.time_ratio_median),
                      _cm(row.error_median_m), _cm(row.error_p95_m), _cm(row.error_worst_m), str(row.collisions))
    console.print(table)
    print_summary(summary, console)


def _table(title: str, caption: str, headings: tuple[str, ...], console: Any) -> Any:
    """A table whose first column (the label) may wrap and whose numbers never do."""
    from rich import box
    from rich.table import Table

    table = Table(box=box.SIMPLE_HEAD, pad_edge=False, padding=COLUMN_PADDING, title=title, caption=caption,
                  title_justify="left", caption_justify="left")
    for index, heading in enumerate(headings):
        if index == 0:
            table.add_column(_plain(heading, console), justify="left", overflow="fold")
        else:
            table.add_column(heading, justify="right", no_wrap=True)
    return table


def _pair_text(label: str, console: Any) -> str:
    """A pair's label with room to wrap between its start and its goal."""
    return _plain(label.replace(ARROW, f" {ARROW} "), console)


def _plain(text: str, console: Any) -> str:
    """``text`` as the console can show it: its arrows in ASCII without UTF-8."""
    return text if can_show(console.file) else text.replace(ARROW, ASCII_ARROW)


def print_summary(summary: dict[str, Any], console: Any) -> None:
    """The overall figures, one topic a line, so no line runs past 80 columns."""
    lines = (
        f"reached {summary['reached']}/{summary['runs']} ({100 * summary['success_rate']:.0f}%), "
        f"{summary['within_10cm']} within 10 cm, collisions {summary['collisions']}",
        f"time median {_text(summary['time_median_s'])} s = {_text(summary['time_ratio_median'])} x the bound "
        f"(worst {_text(summary['time_ratio_worst'])} x)",
        f"true error median {_cm(summary['error_median_m'])} cm (p95 {_cm(summary['error_p95_m'])}, worst "
        f"{_cm(summary['error_worst_m'])} cm)",
    )
    for line in lines:
        console.print(line, soft_wrap=True)
    for reason in summary["failures"]:
        console.print(f"  failed: {reason}", soft_wrap=True)


def _text(value: float | None) -> str:
    return "-" if value is None else f"{value:g}"


def _cm(value: float | None) -> str:
    return "-" if value is None else f"{100 * value:.1f}"
