"""The findings of the other studies' folders: robustness, tuners, and any study that writes its
own ``findings.json`` (e.g. the controllers study); part of ``auv-mj findings``
(:mod:`auv_mj.report.findings`).

Each reader takes the JSON a study's report wrote (never the study's code: the reports are the
interface) and returns statements ``{"id", "text", "numbers", "sources"}`` and table rows, every
number copied from or computed on the named file.

* Robustness (``DIR/summary.json`` of ``auv-mj robustness``): per study, which controller ranks
  first on the linear plant, on the nominal vehicle and under how many perturbation families; the
  change of each controller's median fitness from the linear plant to the nominal vehicle; and, for
  a *group* of controllers (every run of one tuning arm, ``runs: all`` in the config), the median
  over the group's controllers of their median fitness per condition with its spread (min and max
  over the runs), and in how many conditions one group's median is below another's.
* Tuners (``DIR/tuners/tuners.json`` of ``auv-mj report``): per study and budget, the tuner with
  the lowest median best fitness and the tuners that differ from IBKA (paired, Holm p < 0.05).
* Any other folder with a ``findings.json`` holding ``statements`` (``id``, ``text``,
  ``numbers``): its statements as they are, with the file as their source.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auv_mj.report.formatting import fmt

__all__ = ["other_statements", "robustness_findings", "tuners_findings"]

ALPHA = 0.05
UNPERTURBED = ("linear", "nominal")


def _statement(key: str, text: str, numbers: Mapping[str, Any], sources: Sequence[str]) -> dict:
    return {"id": key, "text": text, "numbers": dict(numbers), "sources": list(sources)}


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
            statements.append(_statement(
                f"robustness.{name}.{cond}_first",
                f"Robustness, {name}: on the {cond} plant {first} has the lowest median fitness "
                f"({fmt(_median(stats[first][cond]))}).",
                {"controller": first, "median_fitness": _median(stats[first][cond])}, [src]))
        if fams:
            wins = {c: sum(1 for f in fams if rank[f][0] == c) for c in controllers}
            wins = {c: k for c, k in wins.items() if k}
            statements.append(_statement(
                f"robustness.{name}.families_first",
                f"Robustness, {name}: first by median fitness under the {len(fams)} perturbation "
                f"families: " + "; ".join(f"{c} in {k}" for c, k in
                                          sorted(wins.items(), key=lambda kv: -kv[1])) + ".",
                {"counts": wins, "families": len(fams)}, [src]))
        g = group_rows(name, s, src)
        grows += g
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
                statements.append(_statement(
                    f"robustness.{name}.{a}_vs_{b}",
                    f"Robustness, {name}: {a} ({ra[common[0]]['runs']} runs) against {b} "
                    f"({rb[common[0]]['runs']} runs), median over the runs' controllers of their "
                    f"median fitness [min, max over runs]: {text}. {a} is lower in {len(lower)} "
                    f"of {len(common)} conditions.",
                    {"lower_in": len(lower), "conditions": len(common), "lower_conditions": lower,
                     a: {c: ra[c] for c in common}, b: {c: rb[c] for c in common}}, [src]))
    return statements, rows, grows


def tuners_findings(path: Path, data: Mapping[str, Any]) -> tuple[list[dict], list[dict]]:
    """(statements, rows) of one ``tuners/tuners.json``: per study and budget, the lowest median
    best fitness and the paired differences from IBKA."""
    src = str(path)
    statements, rows = [], []
    for study, s in (data.get("studies") or {}).items():
        by_budget: dict[Any, list[Mapping[str, Any]]] = {}
        for r in s.get("rows") or []:
            by_budget.setdefault(r.get("budget"), []).append(r)
        for budget, rs in sorted(by_budget.items(), key=lambda kv: str(kv[0])):
            if not all("median_best" in r and "algorithm" in r for r in rs):
                continue
            best = min(rs, key=lambda r: (math.inf if r["median_best"] is None
                                          else r["median_best"], r["algorithm"]))
            paired = [p for p in s.get("paired") or [] if p.get("budget") == budget]
            sig = [p for p in paired if p.get("p_holm") is not None and p["p_holm"] < ALPHA]
            rows.append({"study": study, "budget": budget, "lowest_median": best["algorithm"],
                         "median_best": best["median_best"],
                         "differs_from_ibka": " ".join(f"{p['algorithm']}:{p.get('better')}"
                                                       for p in sig), "source": src})
            statements.append(_statement(
                f"tuners.{study}.{budget}",
                f"Tuners, {study}, budget {budget}: lowest median best fitness {best['algorithm']} "
                f"({fmt(best['median_best'])}); differing from IBKA (paired, p_Holm < {ALPHA}): "
                + (", ".join(f"{p['algorithm']} ({p.get('better')} better, p_Holm = "
                             f"{fmt(p['p_holm'], 3)})" for p in sig) or "none") + ".",
                {"lowest_median": best["algorithm"], "median_best": best["median_best"],
                 "differs": [p["algorithm"] for p in sig]}, [src]))
    return statements, rows


def other_statements(path: Path, data: Mapping[str, Any]) -> list[dict]:
    """The statements of another study's ``findings.json``, with the file as their source."""
    out = []
    for st in data.get("statements") or []:
        if isinstance(st, Mapping) and isinstance(st.get("text"), str):
            out.append(_statement(f"{path.parent.name}.{st.get('id', len(out))}", st["text"],
                                  st.get("numbers") or {}, [str(path)]))
    return out
