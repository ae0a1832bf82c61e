"""Every p-value and effect size of an ``auv-mj findings`` output recomputed from its runs.csv.

The independent implementation: scipy.stats.permutation_test (every sign pattern of the signed
mid-ranks of the non-zero pairs, exact) for the signed-rank p-values, numpy for Holm, A12 and
the Hodges-Lehmann estimate, and the generating polynomial of the untied signed-rank
distribution for the Hodges-Lehmann interval. It runs on a
findings output made here from a tiny real run and on every ``docs/findings/**`` output that has
per-run data.
"""

from __future__ import annotations

import csv
import functools
import json
import math
import shutil
from collections.abc import Mapping
from pathlib import Path

import numpy as np
import pytest
from scipy import stats as sps

from auv_mj.cli import main
from auv_mj.provenance import code_version
from tiny_configs import TUNER_BUDGETS, run_and_find, tiny_config_text

ROOT = Path(__file__).resolve().parents[2]
FINDINGS = ROOT / "docs" / "findings"
TINY = tiny_config_text(name="tiny_stats", duration=4, algorithms="[ibka, bka, pso, woa]",
                        budget="{pop_size: 4, iterations: 4}", runs=8, seed=5)
BLOCK_COLUMN = {"equal_iterations": "best_at_equal_iterations",
                "equal_evaluations": "best_at_equal_evaluations"}
BIG = 1e300  # a failed run (inf) as a value worse than every finite one
ENUMERATE = 14  # non-zero pairs up to which every sign pattern is enumerated


def _read_runs(path: Path) -> list[dict]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _values(rows: list[dict], alg: str, column: str, key: str = "seed") -> dict[int, float]:
    """``alg``'s values of ``column`` by pairing key (seed or run index)."""
    return {int(r[key]): float(r[column]) for r in rows if r["algorithm"] == alg}


def _p_signed_rank(x: np.ndarray, y: np.ndarray) -> float:
    """Two-sided exact p of the signed-rank statistic, zeros dropped: scipy's permutation test
    of the signed mid-ranks (one sample: every sign flipped independently, all 2**m); for more
    than :data:`ENUMERATE` non-zero pairs without tied |d| (2**m permutations take seconds)
    scipy's exact Wilcoxon distribution, another exact implementation."""
    x, y = np.where(np.isinf(x), BIG, x), np.where(np.isinf(y), BIG, y)
    d = (y - x)[x != y]
    if d.size < 2:  # no or one non-zero pair: its sign patterns are all as extreme
        return 1.0
    if d.size > ENUMERATE and np.unique(np.abs(d)).size == d.size:
        return float(sps.wilcoxon(d, method="exact").pvalue)
    signed = np.sign(d) * sps.rankdata(np.abs(d))

    def t_plus(r: np.ndarray, axis: int = -1) -> np.ndarray:
        return np.sum(np.where(r > 0, r, 0.0), axis=axis)

    res = sps.permutation_test((signed,), t_plus, permutation_type="samples",
                               n_resamples=2 ** d.size, vectorized=True,
                               alternative="two-sided")
    return float(res.pvalue)


def _holm(p: list[float]) -> list[float]:
    p_arr = np.asarray(p)
    order = np.argsort(p_arr, kind="stable")
    adj = np.maximum.accumulate((p_arr.size - np.arange(p_arr.size)) * p_arr[order])
    out = np.empty_like(p_arr)
    out[order] = np.minimum(adj, 1.0)
    return out.tolist()


def _a12(x: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean(x[:, None] < y[None, :]) + 0.5 * np.mean(x[:, None] == y[None, :]))


def _hodges_lehmann(x: np.ndarray, y: np.ndarray) -> tuple[float, float, float]:
    """Median of the Walsh averages of y - x and the interval from the enumerated sign
    patterns (infinities signed, inf - inf = 0)."""
    both = np.isinf(x) & np.isinf(y)
    with np.errstate(invalid="ignore"):
        d = np.where(both, 0.0, y - x)
        w = np.array([(d[i] + d[j]) / 2 for i in range(d.size) for j in range(i, d.size)])
    w = np.sort(np.where(np.isnan(w), 0.0, w))
    n = d.size
    # P(T+ = c) of n untied pairs: the coefficients of prod_k (1 + z^k) / 2^n
    counts = functools.reduce(np.convolve, [np.r_[1.0, np.zeros(k - 1), 1.0]
                                            for k in range(1, n + 1)], np.ones(1))
    cdf = np.cumsum(counts) / 2.0 ** n
    ks = [c + 1 for c in range(n * (n + 1) // 2) if cdf[c] <= 0.025]
    lo, hi = (w[max(ks) - 1], w[w.size - max(ks)]) if ks else (-math.inf, math.inf)
    return float(np.median(w)), float(lo), float(hi)


def _num(v: float | None, missing: float) -> float:
    return missing if v is None else float(v)


def check_findings_output(out: Path) -> int:
    """Recompute every paired test of ``out/findings.json`` from its runs.csv; the count.

    The experiments' tests (``paired_rows``) pair runs by seed in a block's column, the tuners'
    (``tuners_paired_rows``) by run index within a study and budget."""
    data = json.loads((out / "findings.json").read_text())
    families: dict[tuple, list[Mapping]] = {}
    for t in data.get("paired_rows") or []:
        families.setdefault(("experiment", t["study"], t["block"], t["family"]), []).append(t)
    for t in data.get("tuners_paired_rows") or []:
        families.setdefault(("tuners", t["study"], t["budget"], t["family"]), []).append(t)
    for (kind, study, block, family), fam in families.items():
        runs = _read_runs(out / fam[0]["runs_csv"])
        if kind == "experiment":
            column, key, p_name = BLOCK_COLUMN[block], "seed", "p_signed_rank"
        else:
            runs = [r for r in runs if r["study"] == study and int(r["budget"]) == block]
            column, key, p_name = "best_fitness", "run", "p_value"
        algs = list(dict.fromkeys(r["algorithm"] for r in runs))
        med = {a: float(np.median(list(_values(runs, a, column, key).values()))) for a in algs}
        if family == "vs_best_median":
            assert fam[0]["reference"] == min(algs, key=lambda a: (med[a], a))
        ps = []
        for t in fam:
            ref = _values(runs, t["reference"], column, key)
            other = _values(runs, t["algorithm"], column, key)
            seeds = sorted(set(ref) & set(other))
            x, y = np.array([ref[s] for s in seeds]), np.array([other[s] for s in seeds])
            ps.append(_p_signed_rank(x, y))
            assert t["n_pairs"] == len(seeds)
            assert _num(t[p_name], math.nan) == pytest.approx(ps[-1], abs=1e-12)
            assert t["a12"] == pytest.approx(_a12(np.array(list(ref.values())),
                                                  np.array(list(other.values()))), abs=1e-12)
            hl, lo, hi = _hodges_lehmann(x, y)
            assert _num(t["hl"], math.nan) == pytest.approx(hl, abs=1e-9)
            assert _num(t["hl_low"], -math.inf) == pytest.approx(lo, abs=1e-9)
            assert _num(t["hl_high"], math.inf) == pytest.approx(hi, abs=1e-9)
            assert t["tests_in_family"] == len(fam)
        for t, p in zip(fam, _holm(ps), strict=True):
            assert t["p_holm"] == pytest.approx(p, abs=1e-12)
            assert t["significant"] == (p < 0.05)
    return sum(len(f) for f in families.values())


@pytest.fixture(scope="module")
def tiny_findings(tmp_path_factory: pytest.TempPathFactory) -> Path:
    return run_and_find(tmp_path_factory.mktemp("stats"), TINY)[1]


def test_runs_csv_holds_every_run_and_its_budgets(tiny_findings: Path) -> None:
    (path,) = (tiny_findings / "runs").rglob("runs.csv")
    rows = _read_runs(path)
    assert sorted((r["algorithm"], int(r["run"])) for r in rows) == sorted(
        (a, i) for a in ("ibka", "bka", "pso", "woa") for i in range(8))
    nfev = {r["algorithm"]: int(r["nfev"]) for r in rows}
    assert nfev["ibka"] > nfev["bka"] > nfev["pso"] == nfev["woa"]  # equal iterations, unequal budgets
    assert {int(r["equal_evaluations"]) for r in rows} == {nfev["pso"]}
    for r in rows:
        assert float(r["best_at_equal_evaluations"]) >= float(r["best_fitness"])
        assert r["best_at_equal_iterations"] == r["best_fitness"]
    assert path.stat().st_size < 300_000


def test_every_p_value_and_effect_size_recomputed_from_runs_csv(tiny_findings: Path) -> None:
    # 2 blocks x (IBKA vs 3 others + the best median vs 3 others)
    assert check_findings_output(tiny_findings) == 12
    data = json.loads((tiny_findings / "findings.json").read_text())
    (row,) = data["rows"]
    assert row["tests_from"].endswith("runs.csv")
    assert "ibka=" in row["evaluations_per_run"]
    ibka = [t for t in data["paired_rows"] if t["family"] == "vs_reference"
            and t["block"] == "equal_iterations"]
    assert row["p_holm_vs_ibka"] == " ".join(
        f"{t['algorithm']}={t['p_holm']:.2g}" for t in ibka)


TUNERS = tiny_config_text(name="tiny_tuners", duration=4,
                          algorithms="[ibka, pso, de, random]",
                          budget="{pop_size: 4, evaluations: 16}", runs=6, seed=11,
                          variants=TUNER_BUDGETS)


def test_tuners_tests_recomputed_from_their_runs_csv(tmp_path: Path) -> None:
    cfg = tmp_path / "tuners.yaml"
    cfg.write_text(TUNERS)
    res = tmp_path / "results"
    assert main(["run", str(cfg), "--out", str(res), "--backend", "serial",
                 "--no-progress"]) == 0
    out = tmp_path / "findings"
    assert main(["findings", str(res), "--out", str(out)]) == 0
    # tuners: 2 budgets x (IBKA vs 3 + the lowest median vs 3); and each of the two experiment
    # folders: 2 blocks x (IBKA vs 3 + the lowest median vs 3)
    assert check_findings_output(out) == 12 + 2 * 12
    assert len(json.loads((out / "findings.json").read_text())["tuners_paired_rows"]) == 12
    (path,) = (out / "runs").rglob("tuners/runs.csv")
    assert len(_read_runs(path)) == 2 * 4 * 6
    st = {s["id"]: s for s in json.loads((out / "findings.json").read_text())["statements"]}
    assert st["tuners.multiplicity"]["numbers"]["tests_vs_lowest_median"] == 6


def test_the_snapshots_runs_csv_recompute_every_p_value() -> None:
    outputs = sorted({p.parent for p in FINDINGS.rglob("findings.json")  # with paired tests
                      if any(json.loads(p.read_text()).get(k)
                             for k in ("paired_rows", "tuners_paired_rows"))})
    if not outputs:
        pytest.skip("docs/findings has no paired tests with per-run data yet (the snapshot "
                    "predates runs.csv); the generated findings are checked above")
    used = set()
    for out in outputs:
        assert check_findings_output(out) > 0, out
        data = json.loads((out / "findings.json").read_text())
        used |= {(out / t["runs_csv"]).resolve() for key in ("paired_rows", "tuners_paired_rows")
                 for t in data.get(key) or []}
    # every committed runs.csv of `auv-mj findings` (<part>/runs/<folder>/runs.csv; the study
    # kinds' own runs.csv files have their own tests, tests/report/test_snapshot_*.py) of two or
    # more algorithms is the data of some test
    for path in FINDINGS.glob("*/runs/**/runs.csv"):
        if len({r["algorithm"] for r in _read_runs(path)}) > 1:
            assert path.resolve() in used, path


def test_findings_name_the_code_version_of_every_source_folder(tiny_findings: Path,
                                                               tmp_path: Path) -> None:
    """findings.json's ``provenance``: per source folder the code versions of its run records
    (a copy with one record of another commit counts it), and findings.md's table."""
    root = tmp_path / "results"
    shutil.copytree(tiny_findings.parent / "results", root)
    variant = next(p.parent for p in sorted(root.rglob("runs")) if p.is_dir())
    records = sorted((variant / "runs").glob("*/run_*.json"))
    first = json.loads(records[0].read_text())
    first["code_version"] = "0.0.0+gother"
    records[0].write_text(json.dumps(first))
    assert main(["findings", str(root), "--out", str(tmp_path / "out")]) == 0
    data = json.loads((tmp_path / "out" / "findings.json").read_text())
    prov = {Path(r["folder"]).resolve(): r["code_versions"] for r in data["provenance"]}
    assert prov[variant.resolve()] == {"0.0.0+gother": 1, code_version(): len(records) - 1}
    text = (tmp_path / "out" / "findings.md").read_text()
    assert "## Code versions" in text and "`0.0.0+gother`: 1" in text
