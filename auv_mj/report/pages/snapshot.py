"""Read access to a findings snapshot (``docs/findings/``) for the page templates.

A snapshot has one folder per part (``protocol/``, ``equal_evaluations/``, ``robustness/``,
``tuners/``, ``controllers/``); a part holds what ``auv-mj findings`` wrote (``findings.json``,
``findings.csv``, ``robustness.csv``, ``robustness_groups.csv``), the studies' text reports under
``sources/`` and, for the tuners and controllers parts, their reports' tables (``*.csv``, ``*.md``).
Every accessor names its file; a missing file reads as nothing (``None`` or an empty list), so a
template can leave out a study or column that a snapshot does not have.

Values of CSV files are typed on reading: numbers as ``float``, ``True``/``False`` as ``bool``,
empty cells as ``None``, everything else as text. Markdown tables keep their cells as text (read
them with :func:`cell_number`).
"""

from __future__ import annotations

import csv
import json
import re
from functools import cached_property
from pathlib import Path
from typing import Any

__all__ = ["Part", "Snapshot", "cell_number", "markdown_tables", "typed"]


def typed(text: str) -> Any:
    """A CSV cell as a value: ``float`` if it is a number, ``bool`` for True/False, ``None`` if
    empty, else the text."""
    if text == "":
        return None
    if text in ("True", "False"):
        return text == "True"
    try:
        return float(text)
    except ValueError:
        return text


def cell_number(cell: str | None) -> float | None:
    """The number of a Markdown table cell (``"+58.0 %"``, ``"2.642e+04"``, ``"1 (of 5)"``: its
    first number), or None if it has none (``"-"``)."""
    if cell is None:
        return None
    m = re.search(r"[+\-\u2212]?\d+(?:\.\d+)?(?:e[+\-]?\d+)?", cell)
    return float(m.group(0).replace("\u2212", "-")) if m else None


def markdown_tables(text: str) -> dict[str, list[dict[str, str]]]:
    """The tables of a Markdown text, by the heading (``#``, ``##`` or ``###``, without the hashes)
    above them; the first table under a heading wins. Each row is a dict of column name -> cell
    text."""
    out: dict[str, list[dict[str, str]]] = {}
    heading = ""
    lines = text.splitlines()
    i = 0
    while i < len(lines):
        line = lines[i]
        if line.startswith("#"):
            heading = line.lstrip("#").strip()
        elif line.startswith("|") and i + 1 < len(lines) and lines[i + 1].startswith("|---"):
            cols = [c.strip() for c in line.strip().strip("|").split("|")]
            rows = []
            i += 2
            while i < len(lines) and lines[i].startswith("|"):
                cells = [c.strip() for c in lines[i].strip().strip("|").split("|")]
                rows.append(dict(zip(cols, cells, strict=False)))
                i += 1
            out.setdefault(heading, rows)
            continue
        i += 1
    return out


class Part:
    """One part folder of a snapshot (e.g. ``docs/findings/protocol``)."""

    def __init__(self, folder: Path) -> None:
        self.folder = folder

    def exists(self) -> bool:
        """Whether the part's folder is in the snapshot."""
        return self.folder.is_dir()

    @cached_property
    def json(self) -> dict[str, Any]:
        """``findings.json`` (empty if missing)."""
        path = self.folder / "findings.json"
        return json.loads(path.read_text()) if path.exists() else {}

    @cached_property
    def code_versions(self) -> dict[str, int]:
        """Which code versions wrote the part's source records and how many each (summed over the
        folders of ``findings.json``'s ``provenance``); empty if the part records none (a part
        made before the records carried a version, or one made by its own study)."""
        counts: dict[str, int] = {}
        for row in self.json.get("provenance") or []:
            for version, n in (row.get("code_versions") or {}).items():
                counts[version] = counts.get(version, 0) + int(n)
        return dict(sorted(counts.items()))

    def statement(self, sid: str) -> dict[str, Any] | None:
        """The numbers of the statement ``sid`` of ``findings.json``, or None."""
        for st in self.json.get("statements") or []:
            if st.get("id") == sid:
                return st.get("numbers") or {}
        return None

    def csv(self, name: str) -> list[dict[str, Any]]:
        """The rows of the CSV file ``name`` of the part, typed (:func:`typed`); [] if missing."""
        path = self.folder / name
        if not path.exists():
            return []
        with path.open(newline="") as fh:
            return [{k: typed(v) for k, v in r.items()} for r in csv.DictReader(fh)]

    @cached_property
    def rows(self) -> list[dict[str, Any]]:
        """``findings.csv``: one row per experiment (study/variant)."""
        return self.csv("findings.csv")

    def row(self, study: str) -> dict[str, Any] | None:
        """The ``findings.csv`` row of ``study`` (e.g. ``depth_six/paper_linear``), or None."""
        return next((r for r in self.rows if r.get("study") == study), None)

    def text(self, rel: str) -> str | None:
        """The text of the file ``rel`` (relative to the part), or None if missing."""
        path = self.folder / rel
        return path.read_text() if path.exists() else None

    def tables(self, rel: str) -> dict[str, list[dict[str, str]]]:
        """The Markdown tables of the file ``rel`` by heading (:func:`markdown_tables`)."""
        text = self.text(rel)
        return markdown_tables(text) if text is not None else {}

    def table(self, rel: str) -> list[dict[str, str]]:
        """The first Markdown table of the file ``rel`` ([] if none)."""
        return next(iter(self.tables(rel).values()), [])

    def source_table(self, study: str, name: str = "results.md") -> list[dict[str, str]]:
        """The table ``sources/results/<study>/tables/<name>`` of an experiment."""
        return self.table(f"sources/results/{study}/tables/{name}")

    def source_row(self, study: str, first: str, name: str = "results.md") -> dict[str, str]:
        """The row whose first column is ``first`` of :meth:`source_table` ({} if none)."""
        for r in self.source_table(study, name):
            if next(iter(r.values()), None) == first:
                return r
        return {}


class Snapshot:
    """A findings snapshot folder; ``snapshot.protocol`` etc. are its parts (:class:`Part`)."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)

    def part(self, name: str) -> Part:
        """The part folder ``name``."""
        return Part(self.folder / name)

    def __getattr__(self, name: str) -> Part:
        if name.startswith("_"):
            raise AttributeError(name)
        return self.part(name)
