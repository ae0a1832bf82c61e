"""The winner's-curse part of the snapshot (docs/findings/robustness_every_run) recomputed from
independent committed data: which run of each algorithm has the best tuning fitness from the
protocol part's per-run data (protocol/runs/**/runs.csv), and its rank among the algorithm's 20
runs under each condition from the part's robustness.csv (each controller's median fitness per
condition); the statements' ranks and counts must agree, and the group rows (median, min, max over
the runs) must be those of robustness.csv."""

from __future__ import annotations

import csv
import json
import math
import re
import shutil
from collections import defaultdict
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[2]
FINDINGS = ROOT / "docs" / "findings"
PART = FINDINGS / "robustness_every_run"
#: The robustness study's studies and the protocol folders their controllers were tuned in.
TUNED_IN = {"heading": "heading_w1/linear_5", "depth": "depth_six/feasible_linear"}
RUN = re.compile(r"^linear_(\w+)_run(\d{3})$")

pytestmark = pytest.mark.skipif(not PART.is_dir(), reason="no robustness_every_run part")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _value(text: str) -> float:
    return math.inf if text in ("", "inf", "nan") else float(text)


def check_every_run(part: Path, protocol: Path) -> int:
    """Every best_run_rank statement and group row of ``part`` against the data; returns the
    number of values checked."""
    data = json.loads((part / "findings.json").read_text())
    statements = {s["id"]: s["numbers"] for s in data["statements"]}
    medians: dict[str, dict[str, dict[int, dict[str, float]]]] = defaultdict(
        lambda: defaultdict(dict))
    conditions: list[str] = []
    for r in _rows(part / "robustness.csv"):
        m = RUN.match(r["controller"])
        if not m:
            continue
        study = r["study"].split("/", 1)[1]
        conditions = [c for c in r if c not in ("study", "controller", "source",
                                                "linear_to_nominal_pct", "first_in_families")]
        medians[study][m.group(1)][int(m.group(2))] = {c: _value(r[c]) for c in conditions}
    checked = 0
    for study, algorithms in medians.items():
        runs = _rows(protocol / "runs" / "results" / TUNED_IN[study] / "runs.csv")
        for alg, by_run in algorithms.items():
            tuning = {int(r["run"]): float(r["best_fitness"]) for r in runs
                      if r["algorithm"] == alg}
            assert sorted(tuning) == sorted(by_run), (study, alg)
            best = min(tuning, key=lambda i: (tuning[i], i))
            st = statements[f"robustness.robustness_every_run/{study}.linear_{alg}.best_run_rank"]
            assert st["run"] == f"linear_{alg}_run{best:03d}", (study, alg)
            assert st["runs"] == len(by_run)
            for cond in conditions:
                mine = by_run[best][cond]
                rank = 1 + sum(1 for v in by_run.values() if v[cond] < mine)
                assert st["ranks"][cond] == rank, (study, alg, cond)
                checked += 1
            assert st["lowest_in"] == sum(1 for k in st["ranks"].values() if k == 1)
            for g in (g for g in _rows(part / "robustness_groups.csv")
                      if g["study"] == f"robustness_every_run/{study}"
                      and g["group"] == f"linear_{alg}"):
                values = np.array([by_run[i][g["condition"]] for i in by_run])
                assert int(g["runs"]) == len(values)
                for key, expected in (("median", np.median(values)), ("min", values.min()),
                                      ("max", values.max())):
                    assert math.isclose(_value(g[key]), float(expected), rel_tol=1e-12), (
                        study, alg, g["condition"], key)
                    checked += 1
    return checked


def test_the_best_runs_ranks_recomputed_from_the_protocol_runs_and_robustness_csv() -> None:
    # 4 heading and 9 depth algorithms x 7 conditions: a rank and the group's median, min, max
    assert check_every_run(PART, FINDINGS / "protocol") == (4 + 9) * 7 * 4


def test_a_wrong_rank_fails(tmp_path: Path) -> None:
    copy = tmp_path / "robustness_every_run"
    shutil.copytree(PART, copy)
    data = json.loads((copy / "findings.json").read_text())
    st = next(s for s in data["statements"] if s["id"].endswith(".best_run_rank"))
    cond = next(iter(st["numbers"]["ranks"]))
    st["numbers"]["ranks"][cond] += 1
    (copy / "findings.json").write_text(json.dumps(data))
    with pytest.raises(AssertionError):
        check_every_run(copy, FINDINGS / "protocol")
