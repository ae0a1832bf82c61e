"""Render the findings pages of ``docs/results/`` from a findings snapshot.

Each registered page (:data:`PAGES`) is a Markdown file of ``docs/results/`` whose findings block
(between ``<!-- findings:begin -->`` and ``<!-- findings:end -->``) is generated from a Jinja2
template of ``templates/`` (package data); the text outside the markers stays as written. A
template reads the snapshot through :class:`~auv_mj.report.pages.snapshot.Snapshot` (the global
``snap``: ``snap.protocol.row("depth_six/paper_linear").ibka_best_run_IAE_pct``) and writes every
number through a format filter of :mod:`auv_mj.report.pages.phrases` (``| percent(0)``,
``| sig(4)``, ...), every ordering, count, range and verdict through its phrase helpers: a
template holds no numeral of its own outside ``{{ }}``/``{% %}`` (``tests/test_findings_render``
checks it).

Extension point: a new page is one entry ``name: Page(markdown file, template file)`` in
:data:`PAGES` and its template; helpers a template needs are added to :data:`GLOBALS` or
:data:`FILTERS`.
"""

from __future__ import annotations

import dataclasses
import re
from collections.abc import Callable, Iterable
from pathlib import Path
from typing import Any

import jinja2

from auv_mj import paper
from auv_mj.errors import InputError
from auv_mj.report.pages import (
    controller_cells,
    controllers_fair_cells,
    mission_cells,
    navigation_cells,
    phrases,
    robustness_cells,
    tuner_cells,
)
from auv_mj.report.pages.snapshot import Snapshot, cell_number

__all__ = ["BEGIN", "END", "FILTERS", "GLOBALS", "PAGES", "README_PAGE", "TEMPLATES", "TESTS", "Page",
           "render_block", "render_page", "splice", "write_pages"]

BEGIN = "<!-- findings:begin -->"
END = "<!-- findings:end -->"
TEMPLATES = Path(__file__).parent / "templates"


@dataclasses.dataclass(frozen=True)
class Page:
    """A page of ``docs/results/`` (``markdown``: its file name) and its findings template."""

    markdown: str
    template: str


#: The generated pages, by name.
PAGES: dict[str, Page] = {
    "protocol": Page("protocol.md", "protocol.md.j2"),
    "robustness": Page("robustness.md", "robustness.md.j2"),
    "tuners": Page("tuners.md", "tuners.md.j2"),
    "controllers": Page("controllers.md", "controllers.md.j2"),
    "missions": Page("missions.md", "missions.md.j2"),
    "navigation": Page("navigation.md", "navigation.md.j2"),
    "controllers_fair": Page("controllers_fair.md", "controllers_fair.md.j2"),
}
#: The README's "Findings at a glance" block (``markdown``: the README's file name; the file is
#: the one ``--readme`` names, not a page of the pages folder).
README_PAGE = Page("README.md", "readme.md.j2")

#: The format filters (``{{ x | percent(0) }}``).
FILTERS: dict[str, Callable[..., Any]] = {
    "fixed": phrases.fixed, "sig": phrases.sig, "signed": phrases.signed,
    "percent": phrases.percent, "magnitude": phrases.magnitude, "display": phrases.display,
    "ordinal": phrases.ordinal, "words": phrases.words, "pairs": phrases.pairs,
    "names": phrases.name_list, "loses": phrases.loses, "verdict": phrases.verdict, "cellnum": cell_number,
    "lookup": lambda key, mapping: mapping.get(key, key),  # a label through a template's map
    "group": lambda study: str(study).split("/")[0],  # "heading_w1/linear_5" -> "heading_w1"
    # robustness.csv rows: a condition's change against the linear plant (percent), a field of a
    # row by key, a mapping without some keys, one column of rows by key
    "change_of": lambda cond, row: phrases.pct_change(row[cond], row["linear"]),
    "field_of": lambda key, rows, field: rows[key][field],
    "without": lambda mapping, *keys: {k: v for k, v in mapping.items() if k not in keys},
    "column": lambda rows, field: {k: r[field] for k, r in rows.items()},
    "reached_of": lambda row, target: tuner_cells.reached(row, target),  # the tuners' table
    "best_of_order": phrases.best_groups,  # the first group of an ordering: "IBKA = BKA"
    "by_true_count": controller_cells.by_true_count,  # the controllers' survival flags
    "family": mission_cells.family_name,  # the missions page: "mss_autopilots" -> "MSS autopilots"
    "code": lambda text: f"`{text}`",  # a name in code font
    # the like-for-like controllers page (auv_mj.report.pages.controllers_fair_cells)
    "fair_family": controllers_fair_cells.family_name,
    "fair_cellname": lambda c: f"`{c[0]}` / {c[1]}",  # a (scenario, plant) cell
    "fair_controller_family": controllers_fair_cells.controller_family,
    # a number of a study's source table: the row whose first cell is ``first``, column ``col``
    "source_cell": lambda study, part, first, col, name="results.md": cell_number(
        part.source_row(study, first, name).get(col)),
}

#: The phrase helpers (``{{ rank_of(row.order_by_median, "ibka") }}``).
GLOBALS: dict[str, Callable[..., Any]] = {
    "count_of": phrases.count_of, "num_range": phrases.num_range,
    "order_upto": phrases.order_upto, "rank_of": phrases.rank_of,
    "significance": phrases.significance, "name_list": phrases.name_list,
    "order_groups": phrases.order_groups, "display": phrases.display,
    "cellnum": cell_number, "place_of": phrases.place_of, "tied_with": phrases.tied_with,
    "places": phrases.places, "share": phrases.share, "best_groups": phrases.best_groups,
    "best_counts": phrases.best_counts, "counts_phrase": phrases.counts_phrase,
    "lowest": phrases.lowest, "words": phrases.words, "pairs": phrases.pairs,
    "pct_change": phrases.pct_change, "loses": phrases.loses, "find": phrases.find,
    "index": phrases.index, "ranges_overlap": phrases.ranges_overlap,
    "smallest_signed_rank_p": phrases.smallest_signed_rank_p,
    "evals_median": tuner_cells.evals_median, "evals_iqr": tuner_cells.evals_iqr,
    "reached": tuner_cells.reached, "fastest": tuner_cells.fastest,
    "absent_at": tuner_cells.absent_at, "paper_rows": paper.rows, "paper_claims": paper.CLAIMS,
    "rows_where": tuner_cells.share_of, "significant_pairs": tuner_cells.significant_pairs,
    "targets": tuner_cells.targets, "fastest_groups": tuner_cells.groups_phrase,
    "leader_blocks": tuner_cells.leader_blocks,
    "most_common": tuner_cells.most_common, "a12_magnitude": phrases.a12_magnitude, "split_cells": controller_cells.split_cells,
    # the missions page (auv_mj.report.pages.mission_cells)
    "labels_of": mission_cells.labels, "mission_cell": mission_cells.cell,
    "best_tuner": mission_cells.best_tuner, "best_family": mission_cells.best_family,
    "tuner_wins": mission_cells.lowest_counts, "pair_tests": mission_cells.pair_tests,
    "better_worse": mission_cells.better_worse, "chattering": mission_cells.chattering,
    "chatter_factor": mission_cells.CHATTER_FACTOR, "run_rows": mission_cells.run_rows,
    "parameter_names": mission_cells.parameter_names,
    "parameter_values": mission_cells.parameter_values, "median_of": mission_cells.median,
    "same_seeds": mission_cells.same_seeds,
    "column_values": lambda rows, col: [r.get(col) for r in rows],  # a column named with dots
    # the navigation page (auv_mj.report.pages.navigation_cells)
    "alpha_nav": navigation_cells.ALPHA, "scenario_names": navigation_cells.SCENARIO_NAMES,
    "least_degrading": navigation_cells.least_degrading, "pair_row": navigation_cells.pair_row,
    "perturbed_rows": navigation_cells.perturbed,
    "condition_changes": navigation_cells.condition_changes,
    "worst_condition": navigation_cells.worst_condition,
    # the like-for-like controllers page (auv_mj.report.pages.controllers_fair_cells)
    "fair_families": controllers_fair_cells.families, "fair_cells": controllers_fair_cells.cells,
    "fair_run_fitness": controllers_fair_cells.run_fitness,
    "fair_median": controllers_fair_cells.median_fitness,
    "fair_best": controllers_fair_cells.best_family,
    "fair_tests": controllers_fair_cells.family_tests_of,
    "fair_gains": controllers_fair_cells.preview_gains,
    "fair_perturbations": controllers_fair_cells.perturbations,
    "fair_degradation": controllers_fair_cells.degradation,
    "fair_same_seeds": controllers_fair_cells.same_seeds,
    "fair_alpha": controllers_fair_cells.ALPHA, "fair_level": controllers_fair_cells.LEVEL,
    # the robustness page's winner's curse (auv_mj.report.pages.robustness_cells)
    "best_run_cells": robustness_cells.best_run_cells,
}


#: Tests of text cells (``selectattr("col", "search", "\\bbka\\b")``): a regular expression
#: found anywhere (``search``) or at the start (``match``); an empty cell matches nothing.
TESTS: dict[str, Callable[..., bool]] = {
    "search": lambda v, rx: v is not None and re.search(rx, str(v)) is not None,
    "match": lambda v, rx: v is not None and re.match(rx, str(v)) is not None,
    # an ordering ("a < b = c") in which two labels are tied
    "tied": lambda order, a, b: order is not None and b in phrases.tied_with(str(order), a),
    # a condition whose [min, max] ranges of two groups overlap (robustness_groups' arms)
    "overlaps": lambda cond, a, b: phrases.ranges_overlap(a[cond], b[cond]),
    # the missions page: a mission on which a family has a finite best median, on which every
    # tuner of a family beats its baseline; a family that beats its baseline on every mission
    "has_best": lambda m, cells, f: mission_cells.best_tuner(cells, m, f) is not None,
    "below_of": lambda m, cells, f: mission_cells.tuned_below_baseline(cells, f, m),
    "below_everywhere": lambda f, cells, ms: all(
        mission_cells.tuned_below_baseline(cells, f, m) for m in ms),
}


def _environment() -> jinja2.Environment:
    env = jinja2.Environment(loader=jinja2.FileSystemLoader(str(TEMPLATES)),
                             undefined=jinja2.StrictUndefined, keep_trailing_newline=True,
                             trim_blocks=True, lstrip_blocks=True, autoescape=False)
    env.filters.update(FILTERS)
    env.globals.update(GLOBALS)
    env.tests.update(TESTS)
    return env


def render_block(page: Page, snapshot: str | Path) -> str:
    """The findings block of ``page`` rendered from the snapshot folder ``snapshot`` (the text
    between the markers, starting and ending with a newline)."""
    snap = Snapshot(snapshot)
    try:
        text = _environment().get_template(page.template).render(snap=snap)
    except jinja2.UndefinedError as exc:
        raise InputError(f"{page.template}: the snapshot {snapshot} lacks {exc.message}") from None
    except (TypeError, KeyError, IndexError, ValueError) as exc:  # a required file or value is
        # missing (None where a number was expected, an empty table)
        raise InputError(f"{page.template}: cannot render from the snapshot {snapshot} "
                         f"({type(exc).__name__}: {exc})") from None
    return "\n" + text.strip("\n") + "\n"


def splice(markdown: str, block: str, name: str = "page") -> str:
    """``markdown`` with the text between its findings markers replaced by ``block``."""
    a, b = markdown.find(BEGIN), markdown.find(END)
    if a < 0 or b < a:
        raise InputError(f"{name}: no {BEGIN} ... {END} block")
    return markdown[: a + len(BEGIN)] + block + markdown[b:]


def render_page(name: str, snapshot: str | Path, pages_dir: str | Path) -> str:
    """The page ``name`` of ``pages_dir`` with its findings block rendered from ``snapshot``."""
    if name not in PAGES:
        raise InputError(f"unknown findings page {name!r} (known: {', '.join(PAGES)})")
    page = PAGES[name]
    path = Path(pages_dir) / page.markdown
    if not path.exists():
        raise InputError(f"{path}: no such page")
    return splice(path.read_text(), render_block(page, snapshot), str(path))


def write_pages(snapshot: str | Path, pages_dir: str | Path,
                names: Iterable[str] | None = None, readme: str | Path | None = None
                ) -> list[Path]:
    """Render the pages ``names`` (default: all of :data:`PAGES`) in place, and with ``readme``
    that file's findings block (:data:`README_PAGE`); the files written."""
    if not Path(snapshot).is_dir():
        raise InputError(f"--snapshot {snapshot}: no such folder")
    if readme is not None and not Path(readme).is_file():
        raise InputError(f"--readme {readme}: no such file")
    texts = {}
    for name in names or PAGES:
        text = render_page(name, snapshot, pages_dir)  # an unknown name: a clear error
        texts[Path(pages_dir) / PAGES[name].markdown] = text
    if readme is not None:
        texts[Path(readme)] = splice(Path(readme).read_text(encoding="utf-8"),
                                     render_block(README_PAGE, snapshot), str(readme))
    for path, text in texts.items():  # every page rendered before any is written
        if path.read_text(encoding="utf-8") != text:
            path.write_text(text, encoding="utf-8")
    return list(texts)
