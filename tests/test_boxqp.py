"""Tests of the compiled box-QP solver (auv_mj.control.boxqp) against independent solvers.

References: the KKT conditions checked here (primal feasibility, stationarity on the free
variables, signed multipliers on the fixed ones), SciPy's bounded least squares (BVLS) on the
equivalent problem ``min 1/2 |L^T x + L^-1 g|^2`` (H = L L^T), and OSQP refined on its active
set (auv_mj.control.refine), on random convex box QPs: saturated, unbounded sides, degenerate
(a bound active with a zero multiplier) and ill-conditioned cases.
"""

from __future__ import annotations

import numpy as np
import osqp
import pytest
import scipy.sparse as sp
from scipy.optimize import lsq_linear

from auv_mj.control.boxqp import FAILED, SOLVED, solve_box_qp, solve_population
from auv_mj.control.refine import ActiveSetRefiner


def kkt_violation(H, g, lo, hi, x, tol=1e-9):
    """Largest violation of the KKT conditions of the box QP at x (0 at the exact solution)."""
    grad = H @ x + g
    at_lo = np.isfinite(lo) & (x <= np.where(np.isfinite(lo), lo, 0) + tol * (1 + np.abs(x)))
    at_hi = np.isfinite(hi) & (x >= np.where(np.isfinite(hi), hi, 0) - tol * (1 + np.abs(x)))
    free = ~(at_lo | at_hi)
    viol = [np.maximum(lo - x, 0).max(), np.maximum(x - hi, 0).max(),
            np.abs(grad[free]).max(initial=0.0), np.maximum(-grad[at_lo], 0).max(initial=0.0),
            np.maximum(grad[at_hi], 0).max(initial=0.0)]
    return max(viol) / (1 + np.abs(g).max())


def random_qp(rng, n, cond=1e3, scale=10.0):
    q, _ = np.linalg.qr(rng.standard_normal((n, n)))
    eig = np.exp(rng.uniform(0, np.log(cond), n))
    H = (q * eig) @ q.T
    H = 0.5 * (H + H.T)
    g = rng.standard_normal(n) * scale
    lo = -rng.uniform(0.05, 1.0, n)
    hi = rng.uniform(0.05, 1.0, n)
    return H, g, lo, hi


def solve(H, g, lo, hi, guess=None):
    n = g.size
    state = np.zeros(n, np.int8) if guess is None else guess.astype(np.int8).copy()
    x = np.empty(n)
    status, iters = solve_box_qp(H, g, lo, hi, state, x)
    return status, x, state, iters


def bvls(H, g, lo, hi):
    L = np.linalg.cholesky(H)
    return lsq_linear(L.T, -np.linalg.solve(L, g), bounds=(lo, hi), method="bvls",
                      tol=1e-15, max_iter=10_000).x


def osqp_refined(H, g, lo, hi):
    n = g.size
    C = np.eye(n)
    solver = osqp.OSQP()
    solver.setup(sp.csc_matrix(np.triu(H)), g, sp.csc_matrix(C), lo, hi, verbose=False,
                 eps_abs=1e-9, eps_rel=1e-9, max_iter=200_000, polishing=False)
    res = solver.solve(raise_error=False)
    ref = ActiveSetRefiner(H, C).refine(g, lo, hi, res.x, res.y)
    assert ref is not None
    return ref[0]


@pytest.mark.parametrize("seed", range(6))
def test_random_box_qps_match_bvls_and_osqp_and_satisfy_kkt(seed):
    rng = np.random.default_rng(seed)
    for _ in range(40):
        n = int(rng.integers(1, 31))
        H, g, lo, hi = random_qp(rng, n, scale=float(rng.choice([0.1, 1.0, 10.0, 100.0])))
        status, x, state, _ = solve(H, g, lo, hi)
        assert status == SOLVED
        assert kkt_violation(H, g, lo, hi, x) < 1e-10
        np.testing.assert_allclose(x, osqp_refined(H, g, lo, hi), rtol=0, atol=1e-8)
        np.testing.assert_allclose(x, bvls(H, g, lo, hi), rtol=0, atol=1e-7)
        # the active set returned matches the solution
        assert np.all(x[state < 0] == lo[state < 0]) and np.all(x[state > 0] == hi[state > 0])


def test_saturated_and_unbounded_cases():
    rng = np.random.default_rng(7)
    n = 20
    H, _, lo, hi = random_qp(rng, n)
    # every variable saturated at its upper (then lower) bound
    for sign, bound in ((-1.0, hi), (1.0, lo)):
        status, x, _, _ = solve(H, sign * 1e6 * np.ones(n) * np.abs(H).sum(1), lo, hi)
        assert status == SOLVED
        np.testing.assert_array_equal(x, bound)
    # one side unbounded: matches the unconstrained minimiser where it is not clipped
    g = rng.standard_normal(n)
    lo_inf = np.full(n, -np.inf)
    status, x, state, _ = solve(H, g, lo_inf, np.full(n, np.inf))
    assert status == SOLVED and not state.any()
    np.testing.assert_allclose(x, np.linalg.solve(H, -g), rtol=1e-10, atol=1e-12)
    status, x, state, _ = solve(H, g, lo_inf, hi, guess=-np.ones(n))  # impossible guess
    assert status == SOLVED and (state >= 0).all()
    assert kkt_violation(H, g, lo_inf, hi, x) < 1e-10


def test_degenerate_active_bound_with_zero_multiplier():
    # the unconstrained minimiser lies exactly on a bound: active with a zero multiplier
    H = np.array([[2.0, 0.5], [0.5, 1.0]])
    x_star = np.array([1.0, -0.25])
    g = -H @ x_star
    lo, hi = np.array([-1.0, -1.0]), np.array([1.0, 1.0])
    for guess in (np.zeros(2), np.array([1, 0]), np.array([1, -1]), np.array([-1, 1])):
        status, x, _, _ = solve(H, g, lo, hi, guess)
        assert status == SOLVED
        np.testing.assert_allclose(x, x_star, atol=1e-14)


def test_warm_start_from_the_solution_takes_one_iteration_and_any_guess_is_safe():
    rng = np.random.default_rng(3)
    H, g, lo, hi = random_qp(rng, 30, scale=30.0)
    status, x, state, iters_cold = solve(H, g, lo, hi)
    assert status == SOLVED and state.any()
    status, x2, _, iters = solve(H, g, lo, hi, guess=state)
    assert status == SOLVED and iters == 1
    np.testing.assert_array_equal(x, x2)
    for _ in range(20):  # random guesses: same solution
        status, x3, _, _ = solve(H, g, lo, hi, guess=rng.integers(-1, 2, 30))
        assert status == SOLVED
        np.testing.assert_allclose(x3, x, atol=1e-12)


def test_not_certifiable_problems_fail_cleanly():
    n = 4
    H = -np.eye(n)  # not positive definite
    status, *_ = solve(H, np.ones(n), -np.ones(n), np.ones(n))
    assert status == FAILED
    status, *_ = solve(np.eye(n), np.full(n, np.nan), -np.ones(n), np.ones(n))
    assert status == FAILED
    status, _, _, iters = solve(np.eye(n), np.ones(n), -np.ones(n), np.ones(n))
    assert status == SOLVED and iters >= 1


def test_population_call_equals_one_by_one():
    rng = np.random.default_rng(11)
    probs = [random_qp(rng, int(n)) for n in rng.integers(1, 31, 12)]
    sizes = np.array([p[1].size for p in probs], dtype=np.int64)
    x_off = np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)
    h_off = np.concatenate([[0], np.cumsum(sizes**2)[:-1]]).astype(np.int64)
    h_flat = np.concatenate([p[0].ravel() for p in probs])
    g_flat, lo_flat, hi_flat = (np.concatenate([p[j] for p in probs]) for j in (1, 2, 3))
    state = np.zeros(sizes.sum(), np.int8)
    x_flat = np.empty(sizes.sum())
    todo = np.ones(sizes.size, bool)
    todo[3] = False
    status = np.full(sizes.size, -1, np.int64)
    iters = np.zeros(sizes.size, np.int64)
    solve_population(h_flat, h_off, g_flat, lo_flat, hi_flat, x_off, sizes, state, x_flat, todo,
                     status, iters)
    for i, (H, g, lo, hi) in enumerate(probs):
        if i == 3:
            assert status[i] == -1
            continue
        st, x, _, _ = solve(H, g, lo, hi)
        assert status[i] == st == SOLVED
        np.testing.assert_array_equal(x_flat[x_off[i]:x_off[i] + sizes[i]], x)
