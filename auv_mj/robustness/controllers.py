"""Findings of the tuned controllers study (issue 11): which family is best nominally, which
survives which perturbation, and what the offset-free MPC's integral action buys under current.

Reads two folders that code wrote:

* ``TUNING``: an experiment results folder with one sub-folder per variant (``auv-mj run
  experiments/controllers.yaml``); each variant's ``summary.json`` gives its scenario, plant,
  speed, the baseline controller's fitness and every tuner's best run (fitness, metrics, gains);
  its ``runs/<tuner>/run_*.json`` give every run's best fitness and seed (a variant without them
  counts its best run as its only run);
* ``ROBUSTNESS``: a robustness report (``auv-mj robustness experiments/controllers_robustness.yaml``);
  its ``summary.json`` gives per study, controller and condition the median / 95th percentile
  fitness, the per-loop metrics and the fraction of diverged runs.

Writes into ``OUT``: ``findings.json`` (every number below, machine-readable, so ``auv-mj
findings`` can read the folder), ``controllers_findings.md`` and the tables
``tables/controllers_nominal.{csv,md}``, ``tables/controllers_survival.{csv,md}``,
``tables/controllers_current.{csv,md}``, ``tables/controllers_family_tests.{csv,md}`` (rounded
for reading) and ``current_runs.csv`` (:func:`current_run_rows`, full precision): the per-pair
data every number of the current table is computed from.

Definitions (applied here, stated in the findings): a controller *survives* a perturbation
family when none of its runs under that family diverged and the family's 95th-percentile fitness
is at most :data:`SURVIVAL_FACTOR` times the controller's fitness on the nominal MuJoCo vehicle.
Fitness is the protocol's weighted sum (lower is better); IAE is the metrics module's (README,
"Metrics"). Families are ranked nominally by the median over a tuner's runs of the runs' best
fitness; the first-ranked family of a (scenario, speed, plant, tuner) cell is compared with every
other family of the cell by a two-sided Wilcoxon signed-rank test on the runs paired by seed (the
runner gives run ``i`` of every variant the same seed), Holm-adjusted over the cell's comparisons.

``auv-mj controllers TUNING ROBUSTNESS [--out OUT]`` (``OUT`` defaults to ``ROBUSTNESS``; the
same as ``python -m auv_mj.robustness.controllers``).
"""

from __future__ import annotations

import csv
import io
import json
import math
import sys
from collections.abc import Iterator, Mapping, Sequence
from pathlib import Path
from typing import Any

from auv_mj.errors import InputError
from auv_mj.report.formatting import fmt
from auv_mj.report.stats import holm, signed_rank_test
from auv_mj.robustness.summary import UNPERTURBED, pct_change
from auv_mj.study.commands import run_command
from auv_mj.study.findings import write_findings
from auv_mj.study.store import write_text_atomic

SURVIVAL_FACTOR = 2.0
NOMINAL_COLUMNS = ("scenario", "speed_m_s", "plant", "family", "tuner", "runs", "median_fitness",
                   "fitness", "baseline_fitness", "change_pct", "rank_in_scenario_plant_tuner")
FAMILY_TEST_COLUMNS = ("scenario", "speed_m_s", "plant", "tuner", "best_family", "family",
                       "n_pairs", "median_difference", "p_value", "p_holm")
SURVIVAL_COLUMNS = ("study", "condition", "controller", "family", "tuner", "median_fitness",
                    "p95_fitness", "nominal_fitness", "p95_over_nominal", "diverged_pct",
                    "survives", "rank")
CURRENT_COLUMNS = ("study", "tuner", "loop", "mpc_nominal_IAE", "mpc_current_IAE",
                   "offset_free_nominal_IAE", "offset_free_current_IAE", "mpc_current_fitness",
                   "offset_free_current_fitness", "offset_free_vs_mpc_IAE_pct",
                   "offset_free_vs_mpc_fitness_pct", "pairs", "offset_free_lower_IAE_pairs",
                   "p_value_IAE")


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise InputError(f"{path}: missing (is this a finished study folder?)") from None
    except (OSError, json.JSONDecodeError) as e:
        raise InputError(f"{path}: not readable JSON ({e})") from None


def _num(x: Any) -> float | None:
    """A finite float, else None (JSON has no inf/nan)."""
    if x is None:
        return None
    x = float(x)
    return x if math.isfinite(x) else None


def _median(values: Sequence[float | None]) -> float | None:
    """Median with None (diverged / non-finite) as worse than every number; None if it is one."""
    xs = sorted(math.inf if v is None else v for v in values)
    if not xs:
        return None
    n = len(xs)
    m = xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])
    return _num(m)


def run_fitness(variant_dir: Path, tuner: str) -> dict[Any, float | None]:
    """Every run of ``tuner`` in a variant folder: seed -> the run's best fitness (empty if none)."""
    out: dict[Any, float | None] = {}
    for path in sorted((variant_dir / "runs" / tuner).glob("run_*.json")):
        r = _read_json(path)
        out[r.get("seed", path.stem)] = _num(r.get("best_fitness"))
    return out


def nominal_rows(tuning_root: str | Path) -> list[dict[str, Any]]:
    """One row per variant and tuner: the median over runs and the best run's fitness against the
    variant's baseline; ranked within (scenario, plant, tuner) by the median over runs."""
    root = Path(tuning_root)
    if not root.is_dir():
        raise InputError(f"{root}: not a folder")
    rows: list[dict[str, Any]] = []
    for sub in sorted(p for p in root.iterdir() if (p / "summary.json").exists()):
        s = _read_json(sub / "summary.json")
        base = s.get("baseline") or {}
        for alg, best in sorted((s.get("best_runs") or {}).items()):
            fit = _num(best.get("best_fitness"))
            bfit = _num(base.get("fitness"))
            ch = pct_change(fit, bfit) if fit is not None and bfit is not None else None
            per_seed = run_fitness(sub, alg) or {None: fit}
            rows.append({
                "variant": sub.name, "scenario": s.get("scenario"), "speed_m_s": s.get("speed"),
                "plant": s.get("plant"),
                "family": (best.get("best_controller") or {}).get("family", "mpc"),
                "tuner": alg, "runs": len(per_seed), "median_fitness": _median(list(per_seed.values())),
                "fitness": fit, "baseline_fitness": bfit,
                "change_pct": _num(ch), "metrics": best.get("metrics"), "run_fitness": per_seed,
            })
    if not rows:
        raise InputError(f"{root}: no variant folder with a summary.json")
    groups: dict[tuple, list[dict[str, Any]]] = {}
    for r in rows:
        groups.setdefault((r["scenario"], r["plant"], r["tuner"]), []).append(r)
    for grp in groups.values():
        order = sorted(grp, key=lambda r: (
            math.inf if r["median_fitness"] is None else r["median_fitness"], r["family"]))
        for i, r in enumerate(order):
            r["rank_in_scenario_plant_tuner"] = i + 1
    return rows


def family_tests(nominal: Sequence[Mapping[str, Any]]) -> list[dict[str, Any]]:
    """Per (scenario, speed, plant, tuner) cell: the first-ranked family against every other family,
    Wilcoxon signed-rank on the runs of common seeds (``median_difference`` = other - best: > 0
    means the best family is better), p-values Holm-adjusted over the cell's comparisons."""
    groups: dict[tuple, list[Mapping[str, Any]]] = {}
    for r in nominal:
        groups.setdefault((r["scenario"], r["speed_m_s"], r["plant"], r["tuner"]), []).append(r)
    rows: list[dict[str, Any]] = []
    for (scen, speed, plant, tuner), grp in sorted(groups.items(), key=lambda kv: tuple(
            str(k) for k in kv[0])):
        order = sorted(grp, key=lambda r: r["rank_in_scenario_plant_tuner"])
        best, cell = order[0], []
        for other in order[1:]:
            seeds = sorted(set(best["run_fitness"]) & set(other["run_fitness"]) - {None}, key=str)
            x = [math.inf if best["run_fitness"][s] is None else best["run_fitness"][s] for s in seeds]
            y = [math.inf if other["run_fitness"][s] is None else other["run_fitness"][s]
                 for s in seeds]
            t = signed_rank_test(x, y)
            cell.append({"scenario": scen, "speed_m_s": speed, "plant": plant, "tuner": tuner,
                         "best_family": best["family"], "family": other["family"],
                         "n_pairs": t["n_pairs"], "median_difference": _num(t["median_difference"]),
                         "p_value": _num(t["p_value"])})
        for r, p in zip(cell, holm([math.nan if r["p_value"] is None else r["p_value"]
                                    for r in cell]), strict=True):
            r["p_holm"] = _num(p)
        rows += cell
    return rows


def _controller_info(study: Mapping[str, Any], name: str) -> tuple[str, str]:
    c = study["controllers"][name]
    family = (c.get("gains") or {}).get("family", "mpc")
    tuner = (c.get("source") or {}).get("algorithm") or "-"
    return family, tuner


def survival_rows(summary: Mapping[str, Any]) -> list[dict[str, Any]]:
    """One row per study, perturbed condition and controller (see the module's definition)."""
    rows: list[dict[str, Any]] = []
    for sname, study in summary["studies"].items():
        for cond in summary["conditions"]:
            for rank, name in enumerate(study["ranking"][cond], start=1):
                st = study["stats"][name]
                family, tuner = _controller_info(study, name)
                nom = st.get("nominal", {}).get("fitness", {}).get("median")
                med, p95 = st[cond]["fitness"]["median"], st[cond]["fitness"]["p95"]
                ratio = p95 / nom if nom and nom > 0 and math.isfinite(p95) else None
                div = st[cond]["diverged"] or 0.0
                survives = None
                if cond not in UNPERTURBED:
                    survives = bool(div == 0 and ratio is not None and ratio <= SURVIVAL_FACTOR)
                rows.append({
                    "study": sname, "condition": cond, "controller": name, "family": family,
                    "tuner": tuner, "median_fitness": _num(med), "p95_fitness": _num(p95),
                    "nominal_fitness": _num(nom), "p95_over_nominal": _num(ratio),
                    "diverged_pct": 100.0 * div, "survives": survives, "rank": rank,
                })
    return rows


def _median_of(values: Sequence[float]) -> float:
    """The median of ``values`` (None and NaN left out, inf kept; NaN if none is left)."""
    xs = sorted(v for v in values if v is not None and not math.isnan(v))
    if not xs:
        return math.nan
    n = len(xs)
    return xs[n // 2] if n % 2 else 0.5 * (xs[n // 2 - 1] + xs[n // 2])


def _controllers_by_run(study: Mapping[str, Any]) -> dict[tuple[str, str], dict[Any, str]]:
    """(family, tuner) -> run index -> controller name. Only one of every run's controllers
    (``runs: all``: its source has ``of_runs``) is keyed by its run index; a best run (one per
    family and tuner, whose run index differs between families) is keyed by its position among
    its family's controllers, so the best runs of two families pair."""
    by: dict[tuple[str, str], dict[Any, str]] = {}
    for name in study["controllers"]:
        key = _controller_info(study, name)
        runs = by.setdefault(key, {})
        source = study["controllers"][name].get("source") or {}
        run = source.get("run") if "of_runs" in source else None
        runs[run if run is not None else len(runs)] = name
    return by


def _mpc_pairs(summary: Mapping[str, Any], condition: str) -> Iterator[tuple[
        str, Mapping[str, Any], str, Mapping[Any, str], Mapping[Any, str], list[Any]]]:
    """The MPC / offset-free MPC pairs of a robustness summary: per study and tuner that ran
    ``condition``, ``(study name, study, tuner, mpc controllers by run, offset-free controllers
    by run, the run indices both have)``, the runs in order (none when the condition did not
    run)."""
    if condition not in summary["conditions"]:
        return
    for sname, study in summary["studies"].items():
        by = _controllers_by_run(study)
        for tuner in sorted({t for _, t in by}):
            mpcs, offs = by.get(("mpc", tuner), {}), by.get(("offset_free_mpc", tuner), {})
            runs = sorted(set(mpcs) & set(offs), key=str)
            if runs:
                yield sname, study, tuner, mpcs, offs, runs


def current_rows(summary: Mapping[str, Any], condition: str = "current") -> list[dict[str, Any]]:
    """Per study, tuner and loop: plain MPC against offset-free MPC under ``condition``.

    With several controllers per family (``runs: all``: one per tuning run) the two families are
    compared over all their controllers paired by run index (run ``i`` of both families has the
    same seed): the IAE and fitness columns are the medians over the paired controllers of each
    controller's median, ``offset_free_vs_mpc_*_pct`` the change of those medians, ``pairs`` the
    number of pairs, ``offset_free_lower_IAE_pairs`` in how many of them the offset-free
    controller has the lower median IAE under ``condition`` and ``p_value_IAE`` the two-sided
    signed-rank test of those paired IAE (None for fewer than two pairs). With one controller per
    family and tuner it is that pair.
    """
    rows: list[dict[str, Any]] = []
    for sname, study, tuner, mpcs, offs, runs in _mpc_pairs(summary, condition):
        sm = [study["stats"][mpcs[r]] for r in runs]
        so = [study["stats"][offs[r]] for r in runs]
        for loop in sm[0][condition]["metrics"]:
            def iae(sts: Sequence[Mapping[str, Any]], cond: str, lp: str = loop) -> list[float]:
                return [st[cond]["metrics"][lp]["IAE"]["median"] for st in sts]

            def fit(sts: Sequence[Mapping[str, Any]], cond: str) -> list[float]:
                return [st[cond]["fitness"]["median"] for st in sts]

            im, io_ = iae(sm, condition), iae(so, condition)
            fm, fo = _median_of(fit(sm, condition)), _median_of(fit(so, condition))
            test = signed_rank_test(im, io_) if len(runs) > 1 else {"p_value": None}
            rows.append({
                "study": sname, "tuner": tuner, "loop": loop,
                "mpc_nominal_IAE": (_num(_median_of(iae(sm, "nominal")))
                                    if all("nominal" in st for st in sm) else None),
                "mpc_current_IAE": _num(_median_of(im)),
                "offset_free_nominal_IAE": (_num(_median_of(iae(so, "nominal")))
                                            if all("nominal" in st for st in so) else None),
                "offset_free_current_IAE": _num(_median_of(io_)),
                "mpc_current_fitness": _num(fm), "offset_free_current_fitness": _num(fo),
                "offset_free_vs_mpc_IAE_pct": _num(pct_change(_median_of(io_),
                                                              _median_of(im))),
                "offset_free_vs_mpc_fitness_pct": _num(pct_change(fo, fm)),
                "pairs": len(runs),
                "offset_free_lower_IAE_pairs": sum(o < m for m, o in zip(im, io_, strict=True)),
                "p_value_IAE": _num(test["p_value"]),
            })
    return rows


#: The columns of ``current_runs.csv`` (:func:`current_run_rows`).
CURRENT_RUN_COLUMNS = ("study", "tuner", "loop", "run", "mpc_controller", "offset_free_controller",
                       "mpc_nominal_IAE", "mpc_current_IAE", "offset_free_nominal_IAE",
                       "offset_free_current_IAE", "mpc_current_fitness",
                       "offset_free_current_fitness")


def _median_iae(stats: Mapping[str, Any], condition: str, loop: str) -> float | None:
    """A controller's median IAE of ``loop`` under ``condition`` (None without it)."""
    return _num(stats[condition]["metrics"][loop]["IAE"]["median"]) if condition in stats else None


def current_run_rows(summary: Mapping[str, Any],
                     condition: str = "current") -> list[dict[str, Any]]:
    """The pairs behind :func:`current_rows`: one row per study, tuner, loop and run index
    paired (the same pairing) with both controllers' names, their median IAE (the loop's, over
    the condition's samples) on the nominal vehicle and under ``condition`` (None where a
    controller has no nominal) and their median fitness under ``condition``; lower is better."""
    rows: list[dict[str, Any]] = []
    for sname, study, tuner, mpcs, offs, runs in _mpc_pairs(summary, condition):
        for loop in study["stats"][mpcs[runs[0]]][condition]["metrics"]:
            for run in runs:
                sm, so = study["stats"][mpcs[run]], study["stats"][offs[run]]
                rows.append({
                    "study": sname, "tuner": tuner, "loop": loop, "run": run,
                    "mpc_controller": mpcs[run], "offset_free_controller": offs[run],
                    "mpc_nominal_IAE": _median_iae(sm, "nominal", loop),
                    "mpc_current_IAE": _median_iae(sm, condition, loop),
                    "offset_free_nominal_IAE": _median_iae(so, "nominal", loop),
                    "offset_free_current_IAE": _median_iae(so, condition, loop),
                    "mpc_current_fitness": _num(sm[condition]["fitness"]["median"]),
                    "offset_free_current_fitness": _num(so[condition]["fitness"]["median"])})
    return rows


def _runs_csv(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> str:
    """Per-run data as CSV at full precision (empty for None)."""
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow(["" if r.get(c) is None else r[c] for c in columns])
    return buf.getvalue()


def _cell(v: Any) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, float):
        return fmt(v)
    return str(v)


def _tables(rows: Sequence[Mapping[str, Any]], columns: Sequence[str]) -> tuple[str, str]:
    buf = io.StringIO()
    w = csv.writer(buf, lineterminator="\n")
    w.writerow(columns)
    for r in rows:
        w.writerow([_cell(r.get(c)) for c in columns])
    md = ["| " + " | ".join(columns) + " |", "|" + "---|" * len(columns)]
    md += ["| " + " | ".join(_cell(r.get(c)) for c in columns) + " |" for r in rows]
    return buf.getvalue(), "\n".join(md) + "\n"


def _signed(x: float | None) -> str:
    return "-" if x is None else f"{x:+.1f} %"


def findings_text(nominal: Sequence[Mapping[str, Any]], survival: Sequence[Mapping[str, Any]],
                  current: Sequence[Mapping[str, Any]],
                  tests: Sequence[Mapping[str, Any]] = ()) -> str:
    """``controllers_findings.md``: the three questions answered with numbers from the rows."""
    lines = ["# Findings: the tuned controllers study", "",
             "Fitness: the protocol's weighted sum, lower is better. Generated by "
             "`python -m auv_mj.robustness.controllers`; tables in `tables/controllers_*`.", "",
             "## Best family nominally (tuning results, median over each tuner's runs)", "",
             "Per cell: each family's median over runs of the runs' best fitness (runs, best run); "
             "the first family against each other one by a two-sided Wilcoxon signed-rank test "
             "on the seed-paired runs, Holm-adjusted within the cell.", ""]
    by_cell: dict[tuple, list[Mapping[str, Any]]] = {}
    for t in tests:
        by_cell.setdefault((t["scenario"], t["speed_m_s"], t["plant"], t["tuner"]), []).append(t)
    groups: dict[tuple, list[Mapping[str, Any]]] = {}
    for r in nominal:
        groups.setdefault((r["scenario"], r["speed_m_s"], r["plant"], r["tuner"]), []).append(r)
    for (scen, speed, plant, tuner), grp in sorted(groups.items(), key=lambda kv: tuple(
            str(k) for k in kv[0])):
        order = sorted(grp, key=lambda r: r["rank_in_scenario_plant_tuner"])
        cmp = by_cell.get((scen, speed, plant, tuner), [])
        lines.append(f"- {scen} ({speed:g} m/s), {plant} plant, {tuner.upper()}: **{order[0]['family']}**"
                     " best; " + ", ".join(f"{r['family']} {_cell(r['median_fitness'])} "
                                           f"({r['runs']}, {_cell(r['fitness'])})" for r in order)
                     + ("; vs " + ", ".join(f"{t['family']} p_holm {_cell(t['p_holm'])} "
                                            f"(n {t['n_pairs']})" for t in cmp) if cmp else "")
                     + ".")
    wins: dict[str, int] = {}
    for grp in groups.values():
        best = min(grp, key=lambda r: r["rank_in_scenario_plant_tuner"])["family"]
        wins[best] = wins.get(best, 0) + 1
    lines += ["", "Families ranked first, out of " + f"{len(groups)} (scenario, plant, tuner) "
              "cells: " + ", ".join(f"{f} {n}" for f, n in sorted(wins.items(),
                                                                   key=lambda kv: -kv[1])) + ".",
              ""]
    if tests:
        sig = [t for t in tests if t["p_holm"] is not None and t["p_holm"] < 0.05]
        least = min((t["p_value"] for t in tests if t["p_value"] is not None), default=None)
        lines += [f"Comparisons with Holm-adjusted p < 0.05: {len(sig)} of {len(tests)} "
                  f"(smallest unadjusted p {_cell(least)}).", ""]
    lines += ["## Which controller survives which perturbation (MuJoCo-tuned controllers)", "",
              f"Survives: no diverged run and a 95th-percentile fitness at most "
              f"{SURVIVAL_FACTOR:g}x the controller's nominal-vehicle fitness.", ""]
    pert = [r for r in survival if r["survives"] is not None]
    by_cond: dict[tuple[str, str], list[Mapping[str, Any]]] = {}
    for r in pert:
        by_cond.setdefault((r["study"], r["condition"]), []).append(r)
    for (study, cond), grp in by_cond.items():
        first = min(grp, key=lambda r: r["rank"])
        ok = [r["controller"] for r in grp if r["survives"]]
        lines.append(f"- {study}, {cond}: first **{first['controller']}** (median "
                     f"{_cell(first['median_fitness'])}); survive {len(ok)} of {len(grp)}"
                     + (f" ({', '.join(ok)})" if ok and len(ok) < len(grp) else "")
                     + (f"; fail: {', '.join(r['controller'] for r in grp if not r['survives'])}"
                        if len(ok) < len(grp) else "") + ".")
    fam_total: dict[str, list[int]] = {}
    for r in pert:
        t = fam_total.setdefault(r["family"], [0, 0])
        t[0] += bool(r["survives"])
        t[1] += 1
    lines += ["", "Survived (family: cases survived of cases): " + ", ".join(
        f"{f} {a} of {n}" for f, (a, n) in sorted(fam_total.items())) + ".", ""]
    lines += ["## What integral action buys under current (offset-free MPC vs plain MPC)", ""]
    if not current:
        lines.append("No current condition with both an mpc and an offset_free_mpc controller.")
    for r in current:
        lines.append(f"- {r['study']}, {r['tuner'].upper()}, {r['loop']}: median IAE under current "
                     f"mpc {_cell(r['mpc_current_IAE'])} (nominal {_cell(r['mpc_nominal_IAE'])}), "
                     f"offset-free {_cell(r['offset_free_current_IAE'])} (nominal "
                     f"{_cell(r['offset_free_nominal_IAE'])}): "
                     f"{_signed(r['offset_free_vs_mpc_IAE_pct'])} IAE, "
                     f"{_signed(r['offset_free_vs_mpc_fitness_pct'])} fitness for the offset-free "
                     "MPC" + ("." if r["pairs"] < 2 else
                              f" (medians over {r['pairs']} controllers per family paired by run; "
                              f"offset-free lower IAE in {r['offset_free_lower_IAE_pairs']} of "
                              f"{r['pairs']} pairs, signed-rank p {_cell(r['p_value_IAE'])})."))
    if current:
        better = sum(1 for r in current if (r["offset_free_vs_mpc_IAE_pct"] or 0) < 0)
        lines += ["", f"The offset-free MPC has the lower median IAE under current in {better} of "
                  f"{len(current)} (study, tuner, loop) cases."]
    return "\n".join(lines) + "\n"


def write_controllers_findings(tuning_root: str | Path, robustness_root: str | Path,
                               out: str | Path | None = None) -> dict[str, Any]:
    """Write findings.json, controllers_findings.md and the tables into ``out``; return the json."""
    rob = Path(robustness_root)
    summary = _read_json(rob / "summary.json")
    if "studies" not in summary or "conditions" not in summary:
        raise InputError(f"{rob / 'summary.json'}: not a robustness report summary")
    out = Path(out) if out is not None else rob
    nominal, survival = nominal_rows(tuning_root), survival_rows(summary)
    current, tests = current_rows(summary), family_tests(nominal)
    result = {"kind": "controllers", "tuning": str(tuning_root), "robustness": str(rob),
              "survival_factor": SURVIVAL_FACTOR,
              "nominal": [{k: v for k, v in r.items() if k not in ("metrics", "run_fitness")}
                          for r in nominal],
              "family_tests": tests, "survival": survival, "current": current}
    for stem, rows, cols in (("controllers_nominal", nominal, NOMINAL_COLUMNS),
                             ("controllers_family_tests", tests, FAMILY_TEST_COLUMNS),
                             ("controllers_survival", survival, SURVIVAL_COLUMNS),
                             ("controllers_current", current, CURRENT_COLUMNS)):
        csv_text, md_text = _tables(rows, cols)
        write_text_atomic(out / "tables" / f"{stem}.csv", csv_text)
        write_text_atomic(out / "tables" / f"{stem}.md", md_text)
    write_text_atomic(out / "current_runs.csv",
                      _runs_csv(current_run_rows(summary), CURRENT_RUN_COLUMNS))
    write_findings(out, findings_text(nominal, survival, current, tests), result,
                   markdown_name="controllers_findings.md")
    return result


def main(argv: Sequence[str] | None = None) -> int:
    """``python -m auv_mj.robustness.controllers TUNING ROBUSTNESS [--out OUT]``: the
    ``auv-mj controllers`` subcommand (:mod:`auv_mj.robustness.studies`) alone."""
    return run_command("controllers", argv, prog="python -m auv_mj.robustness.controllers")


if __name__ == "__main__":
    sys.exit(main())
