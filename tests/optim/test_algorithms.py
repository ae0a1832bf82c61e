"""Algorithm-specific checks: operators, schedules, reference wrappers."""

from __future__ import annotations

import numpy as np

from auv_mj.optim import CMAES, DE, GA, GWO, PSO, WOA, minimize
from auv_mj.optim.ga import polynomial_mutation, sbx
from auv_mj.optim.testfunctions import shifted_sphere


def test_cmaes_default_popsize_and_stop_without_restart() -> None:
    assert CMAES.default_pop_size(5) == 4 + int(3 * np.log(5))
    res = minimize(
        lambda x: 1.0, [(0, 1)] * 3, method="cmaes", rng=0, max_iter=20, options={"restart": False}
    )
    assert "pycma termination" in res.message and res.nit < 20
    res = minimize(lambda x: 1.0, [(0, 1)] * 3, method="cmaes", rng=0, max_iter=20)
    assert res.nit == 20


def test_cmaes_leaves_global_numpy_rng_alone() -> None:
    np.random.seed(99)
    before = np.random.get_state()[1].copy()
    f = shifted_sphere(3)
    minimize(f, f.bounds, method="cmaes", rng=1, max_iter=5)
    assert np.array_equal(np.random.get_state()[1], before)


def test_de_latin_hypercube_and_default_pop() -> None:
    assert DE.default_pop_size(4) == 60
    opt = DE([0.0, -1.0], [1.0, 1.0], max_iter=2, pop_size=8, rng=0)
    X = opt.ask()
    strata = np.floor((X - opt.lower) / (opt.upper - opt.lower) * 8).astype(int)
    for j in range(2):
        assert sorted(strata[:, j]) == list(range(8))


def test_de_trial_keeps_one_mutant_gene_and_greedy_le() -> None:
    opt = DE(np.zeros(6), np.ones(6), max_iter=3, pop_size=10, rng=4, options={"recombination": 0})
    X = opt.ask()
    opt.tell(X, np.arange(10.0))
    T = opt.ask()
    assert np.all(np.sum(T != X, axis=1) == 1)  # CR = 0: exactly the forced gene changes
    opt.tell(T, np.arange(10.0))  # equal fitness: trial accepted (scipy's <=)
    assert np.array_equal(opt.ask(), opt.ask())  # ask repeats until told


def test_sbx_and_mutation_stay_in_bounds() -> None:
    rng = np.random.default_rng(0)
    lo, hi = np.array([-5.0, 0.0, 1.0]), np.array([10.0, 1.0, 1.5])
    P1 = lo + rng.random((500, 3)) * (hi - lo)
    P2 = lo + rng.random((500, 3)) * (hi - lo)
    c1, c2 = sbx(P1, P2, lo, hi, 0.9, 15.0, rng)
    assert np.all((c1 >= lo) & (c1 <= hi) & (c2 >= lo) & (c2 <= hi))
    assert np.mean(np.any(c1 != P1, axis=1)) > 0.5
    n1, n2 = sbx(P1, P2, lo, hi, 0.0, 15.0, rng)
    assert np.array_equal(n1, P1) and np.array_equal(n2, P2)
    M = polynomial_mutation(P1, lo, hi, 1 / 3, 20.0, rng)
    assert np.all((M >= lo) & (M <= hi))
    assert 0.25 < np.mean(M != P1) < 0.42
    assert np.array_equal(polynomial_mutation(P1, lo, hi, 0.0, 20.0, rng), P1)


def test_ga_elitist_survival() -> None:
    f = shifted_sphere(4)
    res = minimize(f, f.bounds, method="ga", rng=3, max_iter=15, pop_size=8)
    prev = np.sort(res.history[0]["population_fitness"])
    for h in res.history[1:]:
        cur = np.sort(h["population_fitness"])
        assert np.all(cur <= prev)  # (mu + lambda): the k-th best never gets worse
        prev = cur
    assert GA.evals_per_iteration(8) == 8


def test_pso_velocity_clamp() -> None:
    lo, hi = np.zeros(3), np.array([1.0, 10.0, 100.0])
    opt = PSO(lo, hi, max_iter=10, pop_size=6, rng=2, options={"vmax_fraction": 0.1})
    prev = None
    f = shifted_sphere(3)
    while not opt.finished:
        X = opt.ask()
        if prev is not None:
            assert np.all(np.abs(X - prev) <= 0.1 * (hi - lo) + 1e-12)
        opt.tell(X, [f(x) for x in X])
        prev = X


def test_woa_gwo_converge_on_shifted_sphere() -> None:
    f = shifted_sphere(3)
    for cls, options in ((WOA, {"per_dimension": True}), (GWO, {})):
        res = minimize(f, f.bounds, method=cls.name, rng=0, max_evals=1500, options=options)
        assert res.fun < 0.5, cls.name
    scalar = minimize(f, f.bounds, method="woa", rng=0, max_evals=1500)
    assert scalar.options["per_dimension"] is False  # the original per-whale form by default


def _woa_one_signed(per_dimension: bool, seed: int) -> list[bool]:
    """Encircling only (p_spiral 0): x' = r - A |C r - x| with r the leader or a random whale.
    Per whale: does x' - r have one sign in every coordinate for some candidate r?"""
    lo, hi = np.full(6, -1e6), np.full(6, 1e6)
    opt = WOA(lo, hi, max_iter=4, pop_size=8, rng=seed,
              options={"p_spiral": 0.0, "per_dimension": per_dimension})
    X = opt.ask()
    opt.tell(X, np.arange(8.0))
    Y = opt.ask()
    return [any(np.all(Y[i] > X[j]) or np.all(Y[i] < X[j]) for j in range(8)) for i in range(8)]


def test_woa_per_whale_moves_all_coordinates_with_one_sign() -> None:
    """Scalar A and C per whale (the default): -A |C r - x| has one sign across coordinates; per
    dimension it does not."""
    whale = [ok for seed in range(3) for ok in _woa_one_signed(False, seed)]
    per_dim = [ok for seed in range(3) for ok in _woa_one_signed(True, seed)]
    assert all(whale)
    assert not all(per_dim)
