"""The robustness study's part of ``auv-mj findings``, read from each robustness folder's
``summary.json`` (the report is the interface, never the study's code).

Per study: which controller ranks first on the linear plant, on the nominal vehicle and under how
many perturbation families; the change of each controller's median fitness from the linear plant
to the nominal vehicle (``robustness.csv``); and, for a *group* of controllers (every run of one
tuning arm, ``runs: all`` in the config), the median over the group's controllers of their median
fitness per condition with its spread (min and max over the runs), and in how many conditions one
group's median is below another's (``robustness_groups.csv``), and where the group's run with
the best tuning fitness ranks among its runs under each condition (the winner's curse,
``robustness.<study>.<group>.best_run_rank``). Every number is copied from or computed on the
named file.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auv_mj.report.formatting import fmt, markdown_table
from auv_mj.robustness.summary import UNPERTURBED
from auv_mj.study.findings import statement
from auv_mj.study.registry import FindingsSection

__all__ = ["best_run_ranks", "best_run_statement", "group_rows", "robustness_findings",
           "robustness_section"]


def _median(entry: Mapping[str, Any]) -> float:
    v = ((entry or {}).get("fitness") or {}).get("median")
    return math.inf if v is None else float(v)


def _groups(study: Mapping[str, Any]) -> dict[str, list[str]]:
    """``{group: [controller, ...]}`` of the controllers that carry a source ``group``."""
    out: dict[str, list[str]] = {}
    for name, c in (study.get("controllers") or {}).items():
        g = (c.get("source") or {}).get("group")
        if g:
            out.setdefault(g, []).append(name)
    return out


def group_rows(name: str, study: Mapping[str, Any], source: str) -> list[dict[str, Any]]:
    """Per group and condition: median, min and max over the group's controllers of their
    median fitness."""
    rows = []
    stats = study["stats"]
    for group, members in _groups(study).items():
        conds = list(stats[members[0]])
        for cond in conds:
            meds = np.array([_median(stats[c][cond]) for c in members], dtype=float)
            rows.append({"study": name, "group": group, "condition": cond, "runs": len(members),
                         "median": float(np.median(meds)), "min": float(meds.min()),
                         "max": float(meds.max()), "source": source})
    return rows


def best_run_ranks(study: Mapping[str, Any]) -> dict[str, dict[str, Any]]:
    """The winner's curse, per group of runs: the run with the lowest tuning fitness (its
    source's ``best_fitness``; the run a paper reports) and its rank among the group's runs by
    median fitness under each condition (1 = lowest; ties share the better rank:
    1 + the number of runs strictly lower), and which conditions are perturbation families.
    Groups without tuning fitnesses or of one run are left out."""
    out: dict[str, dict[str, Any]] = {}
    stats, controllers = study["stats"], study.get("controllers") or {}
    for group, members in _groups(study).items():
        tuning = {c: (controllers[c].get("source") or {}).get("best_fitness") for c in members}
        if len(members) < 2 or any(v is None for v in tuning.values()):
            continue
        best = min(members, key=lambda c: (float(tuning[c]), members.index(c)))
        ranks = {}
        for cond in stats[best]:
            mine = _median(stats[best][cond])
            ranks[cond] = 1 + sum(1 for c in members if _median(stats[c][cond]) < mine)
        out[group] = {"run": best, "tuning_fitness": float(tuning[best]), "runs": len(members),
                      "ranks": ranks, "families": [c for c in ranks if c not in UNPERTURBED]}
    return out


def best_run_statement(name: str, group: str, r: Mapping[str, Any], src: str) -> dict[str, Any]:
    """The statement of :func:`best_run_ranks` for one group."""
    ranks, n = r["ranks"], r["runs"]
    first = [c for c, k in ranks.items() if k == 1]
    text = ", ".join(f"{c} {k}" for c, k in ranks.items())
    return statement(
        f"robustness.{name}.{group}.best_run_rank",
        f"Robustness, {name}: {group}'s best tuning run ({r['run']}, tuning fitness "
        f"{fmt(r['tuning_fitness'])}) ranks among its {n} runs by median fitness (1 = lowest): "
        f"{text}; it is the lowest of the {n} in {len(first)} of {len(ranks)} conditions.",
        {"run": r["run"], "tuning_fitness": r["tuning_fitness"], "runs": n, "ranks": dict(ranks),
         "families": list(r["families"]), "lowest_in": len(first), "conditions": len(ranks)},
        [src])


def robustness_findings(path: Path, summary: Mapping[str, Any]
                        ) -> tuple[list[dict], list[dict], list[dict]]:
    """(statements, per-controller rows, group rows) of one robustness ``summary.json``. A study
    is named ``<robustness study>/<study>`` (e.g. ``robustness/heading``), so two robustness
    folders with a study of the same name stay apart."""
    src = str(path)
    label = summary.get("name") or path.parent.name
    statements, rows, grows = [], [], []
    for short, s in (summary.get("studies") or {}).items():
        name = f"{label}/{short}"
        stats, rank = s["stats"], s.get("ranking") or {}
        controllers = list(stats)
        conds = list(next(iter(stats.values()))) if stats else []
        fams = [c for c in conds if c not in UNPERTURBED]
        for c in controllers:
            row = {"study": name, "controller": c, "source": src}
            for cond in conds:
                row[cond] = _median(stats[c][cond])
            lin, nom = stats[c].get("linear"), stats[c].get("nominal")
            row["linear_to_nominal_pct"] = (100.0 * (_median(nom) / _median(lin) - 1.0)
                                            if lin and nom and _median(lin) > 0 else math.nan)
            row["first_in_families"] = sum(1 for f in fams if (rank.get(f) or [None])[0] == c)
            rows.append(row)
        for cond in (c for c in UNPERTURBED if c in rank):
            first = rank[cond][0]
            statements.append(statement(
                f"robustness.{name}.{cond}_first",
                f"Robustness, {name}: on the {cond} plant {first} has the lowest median fitness "
                f"({fmt(_median(stats[first][cond]))}).",
                {"controller": first, "median_fitness": _median(stats[first][cond])}, [src]))
        if fams:
            wins = {c: sum(1 for f in fams if rank[f][0] == c) for c in controllers}
            wins = {c: k for c, k in wins.items() if k}
            statements.append(statement(
                f"robustness.{name}.families_first",
                f"Robustness, {name}: first by median fitness under the {len(fams)} perturbation "
                f"families: " + "; ".join(f"{c} in {k}" for c, k in
                                          sorted(wins.items(), key=lambda kv: -kv[1])) + ".",
                {"counts": wins, "families": len(fams)}, [src]))
        g = group_rows(name, s, src)
        grows += g
        statements += [best_run_statement(name, group, ranks, src)
                       for group, ranks in best_run_ranks(s).items()]
        groups = sorted({r["group"] for r in g})
        for i, a in enumerate(groups):
            for b in groups[i + 1:]:
                ra = {r["condition"]: r for r in g if r["group"] == a}
                rb = {r["condition"]: r for r in g if r["group"] == b}
                common = [c for c in ra if c in rb]
                lower = [c for c in common if ra[c]["median"] < rb[c]["median"]]
                text = "; ".join(
                    f"{c} {fmt(ra[c]['median'])} [{fmt(ra[c]['min'])}, {fmt(ra[c]['max'])}] vs "
                    f"{fmt(rb[c]['median'])} [{fmt(rb[c]['min'])}, {fmt(rb[c]['max'])}]"
                    for c in common)
                statements.append(statement(
                    f"robustness.{name}.{a}_vs_{b}",
                    f"Robustness, {name}: {a} ({ra[common[0]]['runs']} runs) against {b} "
                    f"({rb[common[0]]['runs']} runs), median over the runs' controllers of their "
                    f"median fitness [min, max over runs]: {text}. {a} is lower in {len(lower)} "
                    f"of {len(common)} conditions.",
                    {"lower_in": len(lower), "conditions": len(common), "lower_conditions": lower,
                     a: {c: ra[c] for c in common}, b: {c: rb[c] for c in common}}, [src]))
    return statements, rows, grows


def robustness_section(sources: Sequence[tuple[Path, Mapping[str, Any]]]) -> FindingsSection:
    """Statements, rows and tables of the robustness folders' ``(path, summary)``."""
    statements: list[dict[str, Any]] = []
    rows: list[dict[str, Any]] = []
    groups: list[dict[str, Any]] = []
    for path, summary in sources:
        st, r, g = robustness_findings(path, summary)
        statements += st
        rows += r
        groups += g
    lines: list[str] = []
    for study in dict.fromkeys(r["study"] for r in rows):
        rs = [r for r in rows if r["study"] == study]
        conds = [k for k in rs[0] if k not in ("study", "controller", "source",
                                                "linear_to_nominal_pct", "first_in_families")]
        lines += ["", f"## Robustness, {study}: median fitness per condition", "",
                  f"Source: `{rs[0]['source']}`.", ""]
        lines += markdown_table(rs, ["controller", *conds, "linear_to_nominal_pct",
                                     "first_in_families"])
    if groups:
        lines += ["", "## Robustness, groups of runs: median [min, max] over the runs' "
                  "controllers of their median fitness", ""]
        lines += markdown_table(groups, ["study", "group", "runs", "condition", "median", "min",
                                         "max"])
    return FindingsSection(statements=statements,
                           tables={"robustness_rows": rows, "robustness_groups": groups},
                           markdown=lines,
                           phrase="robustness and tuners reports" if rows else None)
