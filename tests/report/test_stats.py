"""auv_mj.report: summaries, rank-sum tests, convergence curves, best-at-evaluations, figures."""

from __future__ import annotations

import json
import math
from pathlib import Path

import matplotlib
import matplotlib.colors
import matplotlib.image
import numpy as np
import pytest
from scipy import stats as sps

from auv_mj.optim import minimize
from auv_mj.optim.testfunctions import shifted_sphere
from auv_mj.report.figures import algorithm_color, plot_convergence
from auv_mj.report.stats import (
    _holm,
    a12,
    as_fitness,
    best_at_evaluations,
    convergence_by_evaluations,
    convergence_by_iteration,
    mean_band,
    quantile,
    ranksum_test,
    ranksum_vs,
    run_record,
    summary_by_algorithm,
)

PNG_SIGNATURE = b"\x89PNG\r\n\x1a\n"
T_975_DF3 = 3.182446305284263  # t table: 97.5% quantile, 3 degrees of freedom


def _run(alg: str, i: int, evals: list[int], best: list, **extra) -> dict:
    """A run dict with one history entry per (evals, best) pair, nit = 0, 1, ..."""
    history = [
        {"nit": k, "nfev_so_far": n, "best_so_far": b, "population_fitness": [], "complete": True}
        for k, (n, b) in enumerate(zip(evals, best, strict=True))
    ]
    finals = [b for b in best if b is not None]
    run = {
        "algorithm": alg,
        "run": i,
        "seed": i,
        "best_fitness": min(finals) if finals else None,
        "nfev": evals[-1],
        "history": history,
    }
    return {**run, **extra}


def _scalar_runs(alg: str, values: list) -> list[dict]:
    return [{"algorithm": alg, "run": i, "best_fitness": v} for i, v in enumerate(values)]


# --------------------------------------------------------------------------------------------------
# Basics and summary
# --------------------------------------------------------------------------------------------------


def test_as_fitness_maps_non_finite_to_inf() -> None:
    x = as_fitness([1.0, None, float("nan"), -math.inf, math.inf, 2])
    assert x.tolist() == [1.0, math.inf, math.inf, math.inf, math.inf, 2.0]


def test_quantile_matches_numpy_on_finite_and_handles_inf() -> None:
    rng = np.random.default_rng(0)
    for n in (1, 2, 5, 10, 31):
        x = rng.normal(size=n)
        assert np.allclose(
            quantile(x, [0, 0.25, 0.5, 0.75, 1]), np.percentile(x, [0, 25, 50, 75, 100])
        )
    assert quantile([1, 2, 3, math.inf], 0.5) == 2.5  # h = 1.5: between 2 and 3
    assert quantile([1, 2, 3, math.inf], 0.75) == math.inf  # h = 2.25: towards inf
    assert quantile([1, 2, math.inf], 0.5) == 2.0  # exactly on an order statistic
    assert quantile([1, math.inf], 0.5) == math.inf
    assert np.isnan(quantile([], 0.5))


def test_summary_hand_computed() -> None:
    runs = (
        _scalar_runs("a", [3, 1, 4, 1, 5])
        + _scalar_runs("b", [2, 4, 6, 8])
        + _scalar_runs("c", [1, None, 2, math.inf, float("nan")])
        + _scalar_runs("d", [7.0])
        + _scalar_runs("e", [None, None])
    )
    s = summary_by_algorithm(runs)
    assert list(s) == ["a", "b", "c", "d", "e"]  # order of first appearance
    a = s["a"]  # sorted 1 1 3 4 5
    assert (a["n"], a["n_finite"], a["best"], a["worst"]) == (5, 5, 1.0, 5.0)
    assert (a["q1"], a["median"], a["q3"], a["iqr"]) == (1.0, 3.0, 4.0, 3.0)
    assert a["mean"] == pytest.approx(2.8)
    assert a["std"] == pytest.approx(math.sqrt(12.8 / 4))  # ddof = 1
    b = s["b"]  # h = 0.75, 1.5, 2.25
    assert (b["q1"], b["median"], b["q3"], b["iqr"]) == (3.5, 5.0, 6.5, 3.0)
    c = s["c"]  # 1 2 inf inf inf
    assert (c["n"], c["n_finite"], c["best"], c["worst"]) == (5, 2, 1.0, math.inf)
    assert (c["q1"], c["median"], c["q3"], c["iqr"]) == (2.0, math.inf, math.inf, math.inf)
    assert c["mean"] == 1.5 and c["std"] == pytest.approx(math.sqrt(0.5))
    d = s["d"]
    assert d["median"] == 7.0 and d["iqr"] == 0.0 and d["mean"] == 7.0 and np.isnan(d["std"])
    e = s["e"]
    assert e["n_finite"] == 0 and e["best"] == math.inf and np.isnan(e["iqr"])
    assert np.isnan(e["mean"]) and np.isnan(e["std"])
    assert summary_by_algorithm(_scalar_runs("a", [3, 1]), key="best_fitness")["a"]["n"] == 2
    with pytest.raises(ValueError, match="key"):
        summary_by_algorithm(runs, key="nope")
    with pytest.raises(ValueError, match="algorithm"):
        summary_by_algorithm([{"best_fitness": 1.0}])


def test_mean_band_against_hand_computation() -> None:
    mean, lower, upper, n = mean_band([1.0, 2.0, 3.0, 4.0])
    half = T_975_DF3 * math.sqrt(5 / 3) / math.sqrt(4)  # s^2 = (2.25 + 0.25 + 0.25 + 2.25) / 3
    assert n == 4 and mean == 2.5
    assert lower == pytest.approx(2.5 - half, rel=1e-12)
    assert upper == pytest.approx(2.5 + half, rel=1e-12)
    # non-finite values are left out of the band and counted
    m2, lo2, up2, n2 = mean_band([1.0, 2.0, None, 3.0, 4.0, math.inf])
    assert n2 == 4 and (m2, lo2, up2) == (mean, lower, upper)
    m1, lo1, up1, n1 = mean_band([3.0, None])
    assert n1 == 1 and m1 == 3.0 and np.isnan(lo1) and np.isnan(up1)
    m0, _, _, n0 = mean_band([None, None])
    assert n0 == 0 and np.isnan(m0)
    # per column
    m, lo, up, n = mean_band(np.array([[1.0, 5.0], [2.0, 5.0], [3.0, 5.0], [4.0, 5.0]]))
    assert m.tolist() == [2.5, 5.0] and n.tolist() == [4, 4] and lo[1] == up[1] == 5.0
    with pytest.raises(ValueError):
        mean_band([1.0, 2.0], confidence=1.0)


# --------------------------------------------------------------------------------------------------
# Rank-sum tests
# --------------------------------------------------------------------------------------------------


def test_ranksum_exact_without_ties_matches_scipy() -> None:
    x, y = [1.0, 2.0, 3.0, 4.0, 5.0], [6.0, 7.0, 8.0, 9.0, 10.5]
    r = ranksum_test(x, y)
    ref = sps.mannwhitneyu(x, y, alternative="two-sided", method="exact")
    assert r["method"] == "exact"
    assert r["p_value"] == ref.pvalue == pytest.approx(2 / math.comb(10, 5))
    assert r["U"] == ref.statistic == 0.0
    assert r["a12"] == 1.0 and r["rank_biserial"] == 1.0  # x always smaller (better)


def test_ranksum_with_ties_uses_exact_permutation() -> None:
    x, y = [1.0, 2.0, 2.0, 3.0, 5.0], [2.0, 4.0, 6.0, 6.0, 7.0]
    r = ranksum_test(x, y)
    assert r["method"] == "permutation"
    ref = sps.mannwhitneyu(
        x, y, alternative="two-sided", method=sps.PermutationMethod(n_resamples=np.inf)
    )
    assert r["p_value"] == pytest.approx(ref.pvalue, rel=1e-12)
    assert r["U"] == ref.statistic == 4.0  # 3 pairs x > y, 2 ties
    assert r["a12"] == pytest.approx((20 + 0.5 * 2) / 25)  # 20 pairs x < y, 2 ties
    assert a12(x, y) == r["a12"] and a12(y, x) == pytest.approx(1 - r["a12"])
    # the asymptotic p-value would differ
    assert r["p_value"] != pytest.approx(
        sps.mannwhitneyu(x, y, alternative="two-sided", method="asymptotic").pvalue, rel=1e-3
    )


def test_ranksum_large_samples_asymptotic_matches_scipy() -> None:
    rng = np.random.default_rng(3)
    x, y = rng.normal(size=30), rng.normal(0.5, size=30)
    r = ranksum_test(x, y)
    ref = sps.mannwhitneyu(x, y, alternative="two-sided", method="asymptotic")
    assert r["method"] == "asymptotic" and r["p_value"] == ref.pvalue
    xt, yt = np.round(x, 1), np.round(y, 1)  # ties, too many partitions to enumerate
    rt = ranksum_test(xt, yt)
    assert rt["method"] == "asymptotic"
    assert rt["p_value"] == sps.mannwhitneyu(xt, yt, method="asymptotic").pvalue


def test_ranksum_non_finite_and_degenerate_cases() -> None:
    x, y = [1.0, 2.0, None], [math.inf, float("nan"), 3.0]
    r = ranksum_test(x, y)
    x_inf, y_inf = [1.0, 2.0, math.inf], [math.inf, math.inf, 3.0]
    ref = sps.mannwhitneyu(
        x_inf, y_inf, alternative="two-sided", method=sps.PermutationMethod(n_resamples=np.inf)
    )
    assert r["p_value"] == pytest.approx(ref.pvalue) and r["U"] == ref.statistic
    assert r["a12"] == pytest.approx((3 + 3 + 0.5 * 2) / 9)  # inf ties with both infs
    one = ranksum_test([1.0], [2.0, 3.0])
    assert one["method"] == "n<2" and np.isnan(one["p_value"]) and one["a12"] == 1.0
    empty = ranksum_test([], [2.0, 3.0])
    assert np.isnan(empty["p_value"]) and np.isnan(empty["a12"])
    same = ranksum_test([1.0, 1.0, 1.0], [1.0, 1.0])
    assert same["method"] == "all-equal" and same["p_value"] == 1.0 and same["a12"] == 0.5
    failed = ranksum_test([None, None], [math.inf, None, None])
    assert failed["p_value"] == 1.0


def test_ranksum_vs_reference() -> None:
    runs = (
        _scalar_runs("ibka", [1.0, 2.0, 3.0, 4.0, 5.0])
        + _scalar_runs("pso", [6.0, 7.0, 8.0, 9.0, 10.5])
        + _scalar_runs("ga", [0.1, 0.2, 0.3, 0.4, 0.5])
        + _scalar_runs("de", [3.0])
        + _scalar_runs("gwo", [1.0, 2.0, 3.0, 4.0, 5.0])
    )
    r = ranksum_vs(runs, reference="ibka")
    assert list(r) == ["pso", "ga", "de", "gwo"]
    assert r["pso"]["better"] == "ibka" and r["pso"]["significant"]
    assert r["pso"]["a12"] == 1.0 and r["pso"]["magnitude"] == "large"
    assert r["ga"]["better"] == "ga" and r["ga"]["a12"] == 0.0
    assert r["pso"]["p_value"] == pytest.approx(2 / 252)
    assert (r["pso"]["n_ref"], r["pso"]["n"], r["pso"]["median_ref"], r["pso"]["median"]) == (
        5,
        5,
        3.0,
        8.0,
    )
    assert np.isnan(r["de"]["p_value"]) and not r["de"]["significant"]
    assert np.isnan(r["de"]["p_holm"])
    assert r["gwo"]["better"] == "tie" and r["gwo"]["p_value"] == 1.0
    assert r["gwo"]["magnitude"] == "negligible"
    # Holm over the three testable comparisons
    assert r["pso"]["p_holm"] == pytest.approx(3 * 2 / 252)
    assert r["gwo"]["p_holm"] == 1.0
    with pytest.raises(ValueError, match="reference"):
        ranksum_vs(runs, reference="woa")


def test_holm_hand_computed() -> None:
    assert _holm([0.01, 0.04, 0.03]) == pytest.approx([0.03, 0.06, 0.06])
    out = _holm([0.5, math.nan, 0.6])
    assert out[0] == 1.0 and np.isnan(out[1]) and out[2] == 1.0


# --------------------------------------------------------------------------------------------------
# Convergence curves and best-at-evaluations
# --------------------------------------------------------------------------------------------------


@pytest.fixture
def step_runs() -> list[dict]:
    return [
        _run("x", 0, [10, 30, 50], [5.0, 3.0, 1.0]),
        _run("x", 1, [10, 20, 30, 40], [None, 4.0, 4.0, 2.0]),
        _run("y", 0, [10, 20], [3.0, 2.0], nfev=25, best_fitness=1.5),  # final partial batch
    ]


def test_convergence_by_evaluations_step_function(step_runs: list[dict]) -> None:
    grid = [0, 5, 10, 15, 20, 29, 30, 45, 50, 60]
    c = convergence_by_evaluations(step_runs, grid=grid)
    x = c["x"]
    assert x.x.tolist() == [0, 5, 10, 15, 20, 29, 30, 45, 50]  # stops at the longest run
    inf = math.inf
    assert x.values[0].tolist() == [inf, inf, 5, 5, 5, 5, 3, 3, 1]
    assert x.values[1].tolist() == [inf, inf, inf, inf, 4, 4, 4, 2, 2]  # carried past 40
    assert x.n_finite.tolist() == [0, 0, 1, 1, 2, 2, 2, 2, 2]
    assert x.n_active.tolist() == [2, 2, 2, 2, 2, 2, 2, 1, 1]
    assert np.isnan(x.mean[:2]).all()
    assert x.mean[2:].tolist() == [5, 5, 4.5, 4.5, 3.5, 2.5, 1.5]
    assert np.isnan(x.lower[2]) and np.isnan(x.upper[3])  # one finite value: no band
    assert x.median.tolist() == [inf, inf, inf, inf, 4.5, 4.5, 3.5, 2.5, 1.5]
    _, lo, up, _ = mean_band([3.0, 4.0])
    assert (x.lower[6], x.upper[6]) == (lo, up)
    # the run dict's nfev/best_fitness beyond the last record adds a final step
    y = c["y"]
    assert y.x.tolist() == [0, 5, 10, 15, 20]
    yd = convergence_by_evaluations(step_runs)["y"]
    assert yd.x.tolist() == [10, 20, 25]  # default grid: all recorded counts, up to y's end
    assert yd.values[0].tolist() == [3.0, 2.0, 1.5]
    assert convergence_by_evaluations(step_runs)["x"].x.tolist() == [10, 20, 25, 30, 40, 50]
    d = x.to_dict()
    assert d["mean"][0] is None and d["n_runs"] == 2 and json.dumps(d)
    with pytest.raises(ValueError):
        convergence_by_evaluations(step_runs, grid=[-1, 5])


def test_convergence_by_iteration(step_runs: list[dict]) -> None:
    c = convergence_by_iteration(step_runs)["x"]
    assert c.x.tolist() == [0, 1, 2, 3] and c.x_label == "iteration"
    assert c.values.tolist() == [[5, 3, 1, 1], [math.inf, 4, 4, 2]]
    assert c.n_active.tolist() == [2, 2, 2, 1] and c.n_finite.tolist() == [1, 2, 2, 2]
    assert c.mean.tolist() == [5, 3.5, 2.5, 1.5] and c.n_runs == 2
    _, lo, up, _ = mean_band([3.0, 4.0])
    assert (c.lower[1], c.upper[1]) == (lo, up)
    # an incomplete final iteration is left out unless asked for
    r = _run("z", 0, [10, 20, 25], [3.0, 2.0, 1.0])
    r["history"][-1]["complete"] = False
    assert convergence_by_iteration([r])["z"].x.tolist() == [0, 1]
    assert convergence_by_iteration([r], include_incomplete=True)["z"].mean.tolist() == [3, 2, 1]
    with pytest.raises(ValueError, match="history"):
        convergence_by_iteration([{"algorithm": "a", "history": []}])


def test_best_at_evaluations(step_runs: list[dict]) -> None:
    b = best_at_evaluations(step_runs, 35, require_budget=False)
    assert [r["best_fitness"] for r in b] == [3.0, 4.0, 1.5]
    assert [r["nfev"] for r in b] == [30, 30, 25]
    assert [r["reached"] for r in b] == [True, True, False]
    assert [len(r["history"]) for r in b] == [2, 3, 2]
    assert b[0]["n_evals"] == 35 and b[0]["algorithm"] == "x" and b[0]["seed"] == 0
    assert summary_by_algorithm(b)["x"]["median"] == 3.5
    early = best_at_evaluations(step_runs, 5)
    assert [r["best_fitness"] for r in early] == [math.inf] * 3
    assert [r["nfev"] for r in early] == [0, 0, 0]
    assert [r["best_fitness"] for r in best_at_evaluations(step_runs, 20)] == [5.0, 4.0, 2.0]
    with pytest.raises(ValueError, match="fewer than 35"):
        best_at_evaluations(step_runs, 35)
    with pytest.raises(ValueError):
        best_at_evaluations(step_runs, -1)


# --------------------------------------------------------------------------------------------------
# Figures
# --------------------------------------------------------------------------------------------------


def test_plot_convergence_writes_png(tmp_path: Path, step_runs: list[dict]) -> None:
    backend = matplotlib.get_backend()
    for kw in (
        {"x": "iterations"},
        {"x": "evaluations", "title": "Steps", "log_y": False},
        {"x": "evaluations", "band": "geomean", "algorithms": ["y", "x"]},
    ):
        out = plot_convergence(step_runs, tmp_path / "sub" / f"{len(kw)}.png", **kw)
        assert out.read_bytes()[:8] == PNG_SIGNATURE
        img = matplotlib.image.imread(out)
        assert img.ndim == 3 and img.shape[0] > 100 and img.shape[1] > 100
    assert matplotlib.get_backend() == backend
    with pytest.raises(ValueError):
        plot_convergence(step_runs, tmp_path / "bad.png", x="time")
    with pytest.raises(ValueError, match="not in the runs"):
        plot_convergence(step_runs, tmp_path / "bad.png", algorithms=["woa"])


def test_colours_are_deterministic() -> None:
    assert algorithm_color("ibka") == algorithm_color("IBKA") == "#D55E00"
    assert algorithm_color("my-variant") == algorithm_color("my-variant")
    assert matplotlib.colors.is_color_like(algorithm_color("my-variant"))


# --------------------------------------------------------------------------------------------------
# End to end: minimize -> run dicts (through JSON) -> every function
# --------------------------------------------------------------------------------------------------


def test_end_to_end_two_algorithms_five_seeds(tmp_path: Path) -> None:
    f = shifted_sphere(3)
    runs = []
    for alg in ("ibka", "pso"):
        for seed in range(5):
            res = minimize(f, f.bounds, method=alg, rng=seed, max_iter=10)
            d = json.loads(json.dumps(res.to_dict()))  # as the runner stores it
            runs.append(run_record(d, run=seed))
    assert runs[0]["algorithm"] == "ibka" and runs[0]["nfev"] == 10 + 10 * 21
    assert runs[5]["algorithm"] == "pso" and runs[5]["nfev"] == 10 + 10 * 10
    best = {
        a: np.array([r["best_fitness"] for r in runs if r["algorithm"] == a])
        for a in ("ibka", "pso")
    }

    s = summary_by_algorithm(runs)
    for a in ("ibka", "pso"):
        assert s[a]["n"] == 5 and s[a]["median"] == pytest.approx(np.median(best[a]))
        assert s[a]["mean"] == pytest.approx(best[a].mean())
        assert s[a]["best"] == best[a].min()

    r = ranksum_vs(runs, reference="ibka")["pso"]
    assert r["method"] == "exact"  # 5 vs 5 continuous values: no ties
    assert r["p_value"] == sps.mannwhitneyu(best["ibka"], best["pso"], method="exact").pvalue

    ci = convergence_by_iteration(runs)
    for a in ("ibka", "pso"):
        c = ci[a]
        assert c.x.tolist() == list(range(11)) and c.n_runs == 5
        assert np.all(np.diff(c.mean) <= 0)
        assert c.mean[-1] == pytest.approx(best[a].mean())
        assert np.all(c.lower <= c.mean) and np.all(c.mean <= c.upper)

    ce = convergence_by_evaluations(runs)
    assert ce["ibka"].x[-1] == 220 and ce["pso"].x[-1] == 110
    assert np.array_equal(ce["ibka"].x[: ce["pso"].x.size], ce["pso"].x)  # common grid
    assert ce["pso"].values[:, -1].tolist() == best["pso"].tolist()

    at = best_at_evaluations(runs, 110)
    assert all(r["reached"] for r in at)
    assert [r["best_fitness"] for r in at if r["algorithm"] == "pso"] == best["pso"].tolist()
    ibka_at = np.array([r["best_fitness"] for r in at if r["algorithm"] == "ibka"])
    assert np.all(ibka_at >= best["ibka"])  # fewer evaluations: never better
    assert np.array_equal(ibka_at, ce["ibka"].values[:, list(ce["ibka"].x).index(94)])  # 10 + 4*21
    r110 = ranksum_vs(at, reference="ibka")["pso"]
    assert 0 <= r110["p_value"] <= 1

    for x in ("iterations", "evaluations"):
        out = plot_convergence(runs, tmp_path / f"{x}.png", x=x, title="Shifted sphere, d = 3")
        assert out.read_bytes()[:8] == PNG_SIGNATURE


def test_end_to_end_max_evals_partial_iteration() -> None:
    f = shifted_sphere(3)
    res = minimize(f, f.bounds, method="ibka", rng=0, max_evals=100)  # 10 + 4 * 21 = 94, +6
    run = run_record(res, run=0)
    assert run["history"][-1]["complete"] is False and run["nfev"] == 100
    assert convergence_by_iteration([run])["ibka"].x.tolist() == [0, 1, 2, 3, 4]
    ce = convergence_by_evaluations([run])["ibka"]
    assert ce.x.tolist() == [10, 31, 52, 73, 94, 100]
    assert ce.values[0, -1] == res.fun
    assert best_at_evaluations([run], 100)[0]["best_fitness"] == res.fun


# --------------------------------------------------------------------------------------------------
# Paired tests, Holm on the primary test, A12 intervals
# --------------------------------------------------------------------------------------------------


def _seeded_runs(alg: str, values: list) -> list[dict]:
    return [{"algorithm": alg, "run": i, "seed": 100 + i, "best_fitness": v}
            for i, v in enumerate(values)]


def test_ranksum_vs_pairs_by_seed_and_adjusts_the_signed_rank_p() -> None:
    rng = np.random.default_rng(7)
    base = rng.normal(10.0, 3.0, 12)  # a seed effect shared by every algorithm (CRN)
    runs = (_seeded_runs("ibka", base.tolist())
            + _seeded_runs("woa", (base - 0.1).tolist())  # better on every seed, by little
            + _seeded_runs("pso", (base + rng.normal(0, 0.01, 12)).tolist()))
    r = ranksum_vs(runs, reference="ibka")
    woa = r["woa"]
    assert woa["test"] == "signed-rank" and woa["n_pairs"] == 12
    # independent: scipy's exact signed-rank on the same pairs; all 12 differences one sign
    assert woa["p_signed_rank"] == pytest.approx(2 / 2**12)
    assert woa["p_signed_rank"] == pytest.approx(sps.wilcoxon(base, base - 0.1).pvalue)
    # the unpaired test cannot see a shift of 0.1 against a spread of 3
    assert woa["p_rank_sum"] > 0.5 and woa["p_rank_sum"] == woa["p_value"]
    # Holm over two comparisons: the smaller p doubles, the larger stays (or takes the first)
    assert woa["p_signed_rank"] < r["pso"]["p_signed_rank"]
    assert woa["p_holm"] == pytest.approx(2 * woa["p_signed_rank"])
    assert r["pso"]["p_holm"] == pytest.approx(max(2 * woa["p_signed_rank"],
                                                   r["pso"]["p_signed_rank"]))
    assert woa["significant"] and woa["better"] == "woa"


def test_significance_uses_the_holm_adjusted_p() -> None:
    # five comparisons, each on 6 pairs of one sign: raw p = 2/2**6 = 0.031 each
    base = [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]
    runs = _seeded_runs("ibka", base)
    for k, alg in enumerate(("a", "b", "c", "d", "e")):
        runs += _seeded_runs(alg, [v + 1.0 + k for v in base])
    r = ranksum_vs(runs, reference="ibka")
    for alg in "abcde":
        assert r[alg]["p_signed_rank"] == pytest.approx(2 / 2**6)  # 0.031: raw p < 0.05
        assert r[alg]["p_holm"] == pytest.approx(min(1.0, 5 * 2 / 2**6))  # 0.156 after Holm
        assert not r[alg]["significant"]


def test_signed_rank_ties_failures_and_too_few_pairs() -> None:
    from auv_mj.report.stats import signed_rank_test

    assert signed_rank_test([1.0, 2.0, 3.0], [1.0, 2.0, 3.0])["p_value"] == 1.0
    assert math.isnan(signed_rank_test([1.0], [2.0])["p_value"])
    # a failed run (None) loses against any finite one: same p as a large finite value
    a = [1.0, 2.0, 3.0, 4.0, 5.0]
    assert signed_rank_test(a, [2.0, 3.0, 4.0, 5.0, None])["p_value"] == pytest.approx(
        sps.wilcoxon(a, [2.0, 3.0, 4.0, 5.0, 1e9]).pvalue)
    with pytest.raises(ValueError, match="lengths"):
        signed_rank_test([1.0, 2.0], [1.0])


def test_a12_interval_is_seeded_and_brackets_clear_effects() -> None:
    from auv_mj.report.stats import a12_interval

    x, y = np.arange(10.0), np.arange(10.0) + 100.0
    assert a12_interval(x, y) == (1.0, 1.0)  # every resample: x below y
    rng = np.random.default_rng(3)
    u, v = rng.normal(0, 1, 15), rng.normal(0.5, 1, 15)
    lo, hi = a12_interval(u, v)
    assert a12_interval(u, v) == (lo, hi)  # deterministic
    assert lo <= a12(u, v) <= hi and 0.0 <= lo < hi <= 1.0
    assert a12_interval(u, v, seed=1) != (lo, hi)
    plo, phi = a12_interval(u, v, paired=True)
    assert 0.0 <= plo <= phi <= 1.0
    assert all(math.isnan(b) for b in a12_interval([], [1.0]))


def test_best_at_evaluations_is_exact_with_improvements(step_runs: list[dict]) -> None:
    """A run listing its improvements is read at exactly n evaluations, also mid-iteration;
    one without them at its last iteration end (the conservative step function)."""
    exact = dict(step_runs[0], improvements=[[3, 6.0], [12, 5.0], [24, 3.0], [41, 1.0]])
    old, new = best_at_evaluations([step_runs[0], exact], 25)
    assert (old["best_fitness"], old["nfev"], old["exact"]) == (5.0, 10, False)
    assert (new["best_fitness"], new["nfev"], new["exact"]) == (3.0, 25, True)  # found at 24
    assert best_at_evaluations([exact], 11)[0]["best_fitness"] == 6.0
    assert best_at_evaluations([exact], 2)[0]["best_fitness"] == math.inf
    nothing = dict(step_runs[0], improvements=[])  # no finite value at all
    assert best_at_evaluations([nothing], 30)[0]["best_fitness"] == math.inf
