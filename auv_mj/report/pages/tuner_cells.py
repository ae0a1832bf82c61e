"""Readers of the tuners report's tables (``docs/findings/tuners/evaluations_to_target.csv``,
``paired_vs_ibka.csv``) for the tuners page: the cells as values, and the computed phrases
"fastest to the target" and "significantly better than IBKA".

A cell "evals to 5%: median (IQR)" reads ``"85 (IQR 70 to 102)"`` or ``"not reached"`` (not
reached in more than half of the runs); "reached 5%" reads ``"100%"``. The fastest tuner of a
study, budget and target is the one of the lowest median evaluations among those whose median is
reached (ties: the larger share of runs, then the label), as the report's ``findings.md`` names
it ("fewest evaluations").
"""

from __future__ import annotations

import re
from collections.abc import Iterable, Mapping, Sequence
from typing import Any

__all__ = ["absent_at", "evals_iqr", "evals_median", "fastest", "groups_phrase", "leader_blocks", "most_common",
           "reached", "share_of", "significant_pairs", "targets"]

ALPHA = 0.05


def _col(target: Any, what: str) -> str:
    t = f"{float(target):g}"
    return f"evals to {t}%: median (IQR)" if what == "evals" else f"reached {t}%"


def evals_median(row: Mapping[str, Any], target: Any) -> float | None:
    """The median evaluations to the ``target`` % (None if not reached)."""
    m = re.match(r"\s*([0-9.]+) \(IQR", str(row.get(_col(target, "evals")) or ""))
    return float(m.group(1)) if m else None


def evals_iqr(row: Mapping[str, Any], target: Any) -> str:
    """The IQR of the evaluations to the ``target`` % as the table writes it ("70 to 102")."""
    m = re.search(r"\(IQR (.*)\)", str(row.get(_col(target, "evals")) or ""))
    return m.group(1) if m else "-"


def reached(row: Mapping[str, Any], target: Any) -> float:
    """The share of runs (percent) that reach the ``target`` %."""
    return float(str(row.get(_col(target, "reached"))).rstrip("%"))


def share_of(rows: Iterable[Mapping[str, Any]], **where: Any) -> list[Mapping[str, Any]]:
    """The rows whose columns equal ``where`` (compared as text, numbers without a trailing
    ``.0``: ``budget=300`` matches ``300.0`` and ``"300"``)."""
    return [r for r in rows
            if all(_int_text(r.get(k)) == _int_text(v) for k, v in where.items())]


def fastest(rows: Sequence[Mapping[str, Any]], study: str, budget: Any,
            target: Any) -> Mapping[str, Any] | None:
    """The fastest tuner's row of ``study`` at ``budget`` to the ``target`` % (module
    docstring), or None when no tuner's median reaches it."""
    cands = [r for r in share_of(rows, study=study, budget=budget)
             if evals_median(r, target) is not None]
    if not cands:
        return None
    return min(cands, key=lambda r: (evals_median(r, target), -reached(r, target), r["tuner"]))


def significant_pairs(rows: Sequence[Mapping[str, Any]], better: str | None = None,
                      **where: Any) -> list[Mapping[str, Any]]:
    """The rows of ``paired_vs_ibka.csv`` (with ``where``) whose Holm-adjusted p is below
    0.05, and whose "better" is ``better`` if given."""
    return [r for r in share_of(rows, **where)
            if float(r["p (Holm)"]) < ALPHA and (better is None or r["better"] == better)]


def leader_blocks(rows: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """The (study, budget) blocks of ``paired_vs_best.csv`` (the tuner of the lowest median best
    fitness, the block's ``reference``, paired with every other tuner, Holm over the block), in
    the file's order: per block ``study``, ``budget``, ``leader``, ``tests`` (the block's number
    of tests), ``better_than`` (the tuners it is significantly better than, p_Holm < 0.05) and
    ``indistinguishable`` (the others), each sorted."""
    blocks: dict[tuple[str, str], dict[str, Any]] = {}
    for r in rows:
        key = (str(r["study"]), _int_text(r["budget"]))
        b = blocks.setdefault(key, {"study": key[0], "budget": float(r["budget"]),
                                    "leader": r["reference"], "tests": 0, "better_than": [],
                                    "indistinguishable": []})
        b["tests"] += 1
        won = float(r["p (Holm)"]) < ALPHA and r["better"] == r["reference"]
        b["better_than" if won else "indistinguishable"].append(r["tuner"])
    for b in blocks.values():
        b["better_than"].sort()
        b["indistinguishable"].sort()
    return list(blocks.values())


def _int_text(v: Any) -> str:
    """``300.0`` -> ``"300"`` (the CSV's budget column read as a number or text)."""
    if isinstance(v, bool):
        return str(v)
    try:
        return f"{float(v):g}"
    except (TypeError, ValueError):
        return str(v)


def targets(rows: Sequence[Mapping[str, Any]]) -> list[float]:
    """The targets (percent above f*) the table has columns for, largest first."""
    found = {float(m.group(1)) for k in (rows[0] if rows else {})
             if (m := re.fullmatch(r"reached ([0-9.]+)%", k))}
    return sorted(found, reverse=True)


def groups_phrase(by: Mapping[str, Sequence[str]]) -> str:
    """"GP in 5 (heading/linear, ...) and DE in 1 (depth_feasible/mujoco)": labels by how many
    studies they hold, most first (then by label); the label "none" reads "no tuner"."""
    from auv_mj.report.pages.phrases import display

    items = sorted(by.items(), key=lambda kv: (-len(kv[1]), kv[0]))
    parts = [f"{'no tuner' if k == 'none' else display(k)} in {len(v)} ({', '.join(v)})"
             for k, v in items]
    if not parts:
        return "none"
    return parts[0] if len(parts) == 1 else ", ".join(parts[:-1]) + " and " + parts[-1]


def most_common(labels: Sequence[str]) -> str:
    """The most frequent label(s) and the count: "GP (10 of 11)", "PSO and DE (5 each of 12)"."""
    from auv_mj.report.pages.phrases import name_list

    if not labels:
        return "none"
    counts = {x: list(labels).count(x) for x in dict.fromkeys(labels)}
    top = max(counts.values())
    lead = sorted(x for x, k in counts.items() if k == top)
    each = " each" if len(lead) > 1 else ""
    return f"{name_list(lead)} ({top}{each} of {len(labels)})"


def absent_at(own: Mapping[str, Sequence[Any]], budget: Any) -> list[str]:
    """The tuners that did not run to ``budget`` (their own largest budget is smaller), sorted:
    at such a budget "the fastest" is the fastest of the others only, which the page says."""
    return sorted(t for t, budgets in own.items() if budgets and float(max(budgets)) < float(budget))
