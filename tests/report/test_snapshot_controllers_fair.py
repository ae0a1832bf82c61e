"""The like-for-like controller comparison's snapshot part recomputed from its per-run data (the
statistics: :mod:`tests.report.test_snapshot_stats`): ``runs.csv`` (one row per tuning run) ->
``findings.json`` ``family_tests`` / ``nominal`` and their rounded tables; ``current_runs.csv``
(one row per plain / offset-free MPC pair) -> ``current`` and ``tables/controllers_current.csv``;
``robustness/robustness.csv`` (each controller's median fitness per condition) ->
``robustness/robustness_groups.csv``, the degradation linear -> nominal and the survival rows.
"""

from __future__ import annotations

import json
import re
from collections import defaultdict
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from tests.report.test_snapshot_stats import (
    check_holm,
    close,
    num,
    p_signed_rank,
    read_csv,
    same_keys,
    with_sentinel,
)

# ---------------------------------------------------------------- controllers_fair

def speed(value: Any) -> float:
    """A cell's speed (m/s) as the rounded tables write it (4 significant digits: 1.8288 ->
    1.829), so that the full-precision rows and the tables name the same cell."""
    return float(f"{float(value):.4g}")


def check_controllers_fair(folder: Path) -> int:
    runs = read_csv(folder / "runs.csv")
    data = json.loads((folder / "findings.json").read_text())
    by: dict[tuple, dict[str, dict[int, float]]] = defaultdict(lambda: defaultdict(dict))
    for r in runs:
        cell = (r["scenario"], speed(r["speed_m_s"]), r["plant"], r["tuner"])
        by[cell][r["family"]][int(r["seed"])] = num(r["best_fitness"])
    checked = 0
    median = {(c, f): float(np.median(list(v.values()))) for c, fams in by.items()
              for f, v in fams.items()}
    for n in data["nominal"]:
        cell = (n["scenario"], speed(n["speed_m_s"]), n["plant"], n["tuner"])
        fits = by[cell][n["family"]]
        what = f"controllers_fair nominal {cell} {n['family']}"
        assert n["runs"] == len(fits), what
        close(n["median_fitness"], median[(cell, n["family"])], what)
        close(n["fitness"], min(fits.values()), what)
        close(n["change_pct"], 100.0 * (n["fitness"] / n["baseline_fitness"] - 1.0), what)
        order = sorted(by[cell], key=lambda f: (median[(cell, f)], f))
        assert n["rank_in_scenario_plant_tuner"] == order.index(n["family"]) + 1, what
        checked += 3
    csv_tests = read_csv(folder / "tables" / "controllers_family_tests.csv")
    for table, digits in ((data["family_tests"], None), (csv_tests, 4)):
        def key(t: Mapping) -> tuple:
            return (t["scenario"], speed(t["speed_m_s"]), t["plant"], t["tuner"], t["family"])
        expected = []
        for cell, fams in by.items():
            best = min(fams, key=lambda f: (median[(cell, f)], f))
            expected += [(*cell, f) for f in fams if f != best]
        same_keys(table, key, expected, "controllers_fair family tests")
        blocks: dict[tuple, list] = defaultdict(list)
        for t in table:
            blocks[key(t)[:4]].append(t)
        for cell, rows in blocks.items():
            best = min(by[cell], key=lambda f: (median[(cell, f)], f))
            ps = []
            for t in rows:
                assert t["best_family"] == best
                x_runs, y_runs = by[cell][best], by[cell][t["family"]]
                seeds = sorted(set(x_runs) & set(y_runs))
                x = np.array([x_runs[s] for s in seeds])
                y = np.array([y_runs[s] for s in seeds])
                what = f"controllers_fair {cell} {best} vs {t['family']}"
                assert int(t["n_pairs"]) == len(seeds), what
                xs, ys = with_sentinel(x, y)
                close(t["median_difference"], float(np.median(ys - xs)), f"{what} median",
                      digits)
                ps.append(p_signed_rank(x, y))
                close(t["p_value"], ps[-1], f"{what} p", digits)
            check_holm(rows, ps, f"controllers_fair {cell}", digits, flag=None)
            checked += 3 * len(rows)
    checked += check_current(folder, data)
    checked += check_degradation(folder / "robustness")
    checked += check_survival(folder, data)
    return checked


def check_survival(folder: Path, data: Mapping[str, Any]) -> int:
    """The survival rows' medians against each controller's row of ``robustness.csv`` and
    their ratio p95 / nominal."""
    rows = read_csv(folder / "robustness" / "robustness.csv")
    medians = {(r["study"].rsplit("/", 1)[-1], r["controller"]): r for r in rows}
    for s in data["survival"]:
        row = medians[(s["study"], s["controller"])]
        what = f"controllers_fair survival {s['study']} {s['condition']} {s['controller']}"
        close(s["median_fitness"], num(row[s["condition"]]), what)
        close(s["nominal_fitness"], num(row["nominal"]), what)
        close(s["p95_over_nominal"], s["p95_fitness"] / s["nominal_fitness"], what)
    same_keys(data["survival"], lambda s: (s["study"], s["controller"], s["condition"]),
              [(*k, c) for k in medians for c in robustness_conditions(rows)],
              "controllers_fair survival")
    return 3 * len(data["survival"])


def check_current(folder: Path, data: Mapping[str, Any]) -> int:
    """The offset-free against the plain MPC under current, from ``current_runs.csv``."""
    pairs: dict[tuple, list] = defaultdict(list)
    for r in read_csv(folder / "current_runs.csv"):
        pairs[(r["study"], r["tuner"], r["loop"])].append(r)
    checked = 0
    csv_rows = read_csv(folder / "tables" / "controllers_current.csv")
    for table, digits in ((data["current"], None), (csv_rows, 4)):
        same_keys(table, lambda c: (c["study"], c["tuner"], c["loop"]), pairs.keys(),
                  "controllers_fair current")
        for c in table:
            rows = pairs[(c["study"], c["tuner"], c["loop"])]
            col = {k: np.array([num(r[k]) for r in rows]) for k in rows[0]
                   if k.endswith(("_IAE", "_fitness"))}
            med = {k: float(np.median(v)) for k, v in col.items()}
            what = f"controllers_fair current {c['study']} {c['loop']}"
            for k, v in med.items():
                close(c[k], v, f"{what} {k}", digits)
            close(c["offset_free_vs_mpc_IAE_pct"],
                  100.0 * (med["offset_free_current_IAE"] / med["mpc_current_IAE"] - 1.0),
                  f"{what} IAE %", digits)
            close(c["offset_free_vs_mpc_fitness_pct"],
                  100.0 * (med["offset_free_current_fitness"] / med["mpc_current_fitness"] - 1),
                  f"{what} fitness %", digits)
            assert int(c["pairs"]) == len(rows), what
            assert int(c["offset_free_lower_IAE_pairs"]) == int(np.sum(
                col["offset_free_current_IAE"] < col["mpc_current_IAE"])), what
            if len(rows) > 1:
                close(c["p_value_IAE"], p_signed_rank(col["mpc_current_IAE"],
                                                      col["offset_free_current_IAE"]),
                      f"{what} p", digits)
            else:  # one pair (each tuner's best run): no test
                assert c["p_value_IAE"] in (None, "", "-"), what
            checked += len(med) + 4
    return checked


def robustness_conditions(rows: list[dict]) -> list[str]:
    """The condition columns of ``robustness.csv`` (each controller's median fitness)."""
    return [c for c in rows[0] if c not in ("study", "controller", "source",
                                            "linear_to_nominal_pct", "first_in_families")]


def check_degradation(folder: Path) -> int:
    """Each controller's degradation linear -> nominal and the groups of runs' median, min and
    max, from ``robustness.csv`` (each controller's median fitness per condition)."""
    rows = read_csv(folder / "robustness.csv")
    conditions = robustness_conditions(rows)
    for r in rows:
        close(r["linear_to_nominal_pct"],
              100.0 * (num(r["nominal"]) / num(r["linear"]) - 1.0), f"{r['controller']} %")
    groups: dict[tuple, list] = defaultdict(list)
    for r in rows:
        groups[(r["study"], re.sub(r"_run\d+$", "", r["controller"]))].append(r)
    path = folder / "robustness_groups.csv"  # absent when every controller is a best run
    table = read_csv(path) if path.exists() else []
    same_keys(table, lambda g: (g["study"], g["group"], g["condition"]),
              [(*k, c) for k, v in groups.items() if len(v) > 1 for c in conditions],
              "controllers_fair robustness groups")
    for g in table:
        v = np.array([num(r[g["condition"]]) for r in groups[(g["study"], g["group"])]])
        assert int(g["runs"]) == v.size
        for col, x in (("median", np.median(v)), ("min", v.min()), ("max", v.max())):
            close(g[col], float(x), f"{g['study']} {g['group']} {g['condition']} {col}")
    return len(rows) + 3 * len(table)


def test_auv_mj_controllers_writes_the_pairs_of_its_current_table(tmp_path: Path) -> None:
    """``current_runs.csv`` of ``auv-mj controllers`` on made-up folders: the checker
    recomputes the current table (medians, changes, counts, p) from it."""
    from auv_mj.robustness.controllers import write_controllers_findings

    tuning = tmp_path / "tuning" / "heading_mujoco_mpc"
    tuning.mkdir(parents=True)
    (tuning / "summary.json").write_text(json.dumps({
        "scenario": "heading", "plant": "mujoco", "speed": 5.0, "baseline": {"fitness": 2.0},
        "best_runs": {"cmaes": {"best_fitness": 1.0, "best_controller": {"steering": {}}}}}))
    rng = np.random.default_rng(3)
    controllers, stats = {}, {}
    for family in ("mpc", "offset_free_mpc"):
        for run in range(7):
            name = f"{family}_cmaes_run{run:03d}"
            controllers[name] = {"gains": {"family": family},
                                 "source": {"algorithm": "cmaes", "run": run}}
            stats[name] = {cond: {"fitness": {"median": float(rng.uniform(100, 200)),
                                              "p95": 250.0},
                                  "metrics": {"steering": {"IAE": {
                                      "median": float(np.round(rng.uniform(1, 3), 1))}}},
                                  "diverged": 0.0} for cond in ("nominal", "current")}
    rob = tmp_path / "rob"
    rob.mkdir()
    (rob / "summary.json").write_text(json.dumps({
        "conditions": ["nominal", "current"], "studies": {"heading": {
            "controllers": controllers, "stats": stats,
            "ranking": {c: sorted(controllers) for c in ("nominal", "current")}}}}))
    result = write_controllers_findings(tmp_path / "tuning", rob, tmp_path / "out")
    assert len(read_csv(tmp_path / "out" / "current_runs.csv")) == 7
    assert check_current(tmp_path / "out", result) > 0
