"""Tests of auv_mj.control (MPC on OSQP), against solvers written here independently.

Plants: the NPS AUV II linear steering and diving models of the model reference (section 8, check
values at U = 1.8288 m/s, scaled to 5 m/s), discretised with a zero-order hold at Ts = 0.1 s.
The independent solver is a textbook primal active-set QP method (Nocedal & Wright, alg. 16.3) on
a QP assembled here by simulating the plant, not by the package's prediction matrices.
"""

from __future__ import annotations

import pickle
from types import SimpleNamespace

import numpy as np
import osqp
import pytest
from scipy.linalg import expm

from auv_mj.control import MPC, WarmStart, get_prediction, reference_preview

TS = 0.1
U_CHECK = 1.8288
LIM = np.deg2rad(20.0)

A_STEER = np.array([[-0.275924, -0.627704, 0.0], [-0.055881, -0.581454, 0.0], [0.0, 1.0, 0.0]])
B_STEER = np.array([[0.127004], [-0.155972], [0.0]])
A_DIVE = np.array(
    [
        [-0.367112, -0.288749, 0.007586, 0.0],
        [0.299130, -0.989458, -0.065536, 0.0],
        [0.0, 1.0, 0.0, 0.0],
        [1.0, 0.0, -1.8288, 0.0],
    ]
)
B_DIVE = np.array([[-0.124540], [-0.202312], [0.0], [0.0]])


def c2d(a: np.ndarray, b: np.ndarray, ts: float = TS) -> tuple[np.ndarray, np.ndarray]:
    """Zero-order-hold discretisation via the matrix exponential of [[A, B], [0, 0]]."""
    nx, nu = b.shape
    m = np.zeros((nx + nu, nx + nu))
    m[:nx, :nx], m[:nx, nx:] = a, b
    e = expm(m * ts)
    return e[:nx, :nx], e[:nx, nx:]


def steering(speed: float = 5.0) -> tuple[np.ndarray, np.ndarray]:
    s = speed / U_CHECK
    a = A_STEER.copy()
    a[:2, :2] *= s
    return c2d(a, B_STEER * s**2)


def diving(speed: float = 5.0) -> tuple[np.ndarray, np.ndarray]:
    s = speed / U_CHECK
    a = A_DIVE.copy()
    a[:2, :2] *= s
    a[3, 2] = -speed
    return c2d(a, B_DIVE * s**2)


# ---------------------------------------------------------------------------- independent solver
def simulate_qp(a, b, q, r, n, x0, ref):
    """H, g with J(U) = U'HU + 2 g'U + c, built by simulating unit pulses (no power caching)."""
    nx, nu = b.shape
    free = np.empty((n, nx))
    x = x0.copy()
    for j in range(n):
        x = a @ x
        free[j] = x
    gmat = np.zeros((n * nx, n * nu))
    for i in range(n * nu):
        step, comp = divmod(i, nu)
        xs = b[:, comp].copy()
        for j in range(step, n):
            gmat[j * nx : (j + 1) * nx, i] = xs
            xs = a @ xs
    w = np.tile(q, n)
    h = gmat.T @ (w[:, None] * gmat) + np.diag(np.tile(r, n))
    g = gmat.T @ (w * (free.ravel() - ref.ravel()))
    return h, g, gmat, free.ravel()


def active_set_qp(h, g, a_in, b_in, z0, max_iter=2000):
    """min 1/2 z'Hz + g'z s.t. A z <= b, from a feasible z0: primal active-set method."""
    n = z0.size
    z = z0.astype(float).copy()
    assert np.all(a_in @ z <= b_in + 1e-12), "start point must be feasible"
    work: list[int] = []
    at_eqp_minimum = False  # after a full, unblocked step z minimises the EQP of the working set
    lam_tol = 1e-10 * (1.0 + np.abs(g).max() + np.abs(h).max())
    for _ in range(max_iter):
        aw = a_in[work]
        kkt = np.block([[h, aw.T], [aw, np.zeros((len(work), len(work)))]])
        rhs = np.concatenate([-(h @ z + g), np.zeros(len(work))])
        sol = np.linalg.lstsq(kkt, rhs, rcond=None)[0]
        p, lam = sol[:n], sol[n:]
        if at_eqp_minimum or np.linalg.norm(p) <= 1e-12 * (1.0 + np.linalg.norm(z)):
            at_eqp_minimum = False
            if not work or lam.min() >= -lam_tol:
                return z
            work.pop(int(np.argmin(lam)))
            continue
        alpha, block = 1.0, None
        ap = a_in @ p
        for i in np.flatnonzero(ap > 1e-14):
            if i in work:
                continue
            step = (b_in[i] - a_in[i] @ z) / ap[i]
            if step < alpha:
                alpha, block = max(step, 0.0), int(i)
        z = z + alpha * p
        if block is None:
            at_eqp_minimum = True
        else:
            work.append(block)
    raise AssertionError("active-set solver did not converge")


def reference_plan(a, b, q, r, n, x0, ref, u_lo, u_hi, du=None, u_prev=None):
    """Independent MPC plan (n*nu,) with input bounds and optional rate bounds."""
    nu = b.shape[1]
    h, g, _, _ = simulate_qp(a, b, q, r, n, x0, ref)
    eye = np.eye(n * nu)
    rows = [eye, -eye]
    rhs = [np.tile(u_hi, n), -np.tile(u_lo, n)]
    if du is not None:
        diff = eye[nu:] - eye[:-nu]
        rows += [diff, -diff]
        rhs += [np.tile(du, n - 1), np.tile(du, n - 1)]
        if u_prev is not None:
            first = eye[:nu]
            rows += [first, -first]
            rhs += [u_prev + du, du - u_prev]
    start = np.clip(np.zeros(nu) if u_prev is None else u_prev, u_lo, u_hi)
    return active_set_qp(2 * h, 2 * g, np.vstack(rows), np.concatenate(rhs), np.tile(start, n))


def riccati_plan(a, b, q, r, n, x0):
    """Finite-horizon LQ (terminal weight Q, zero reference): the optimal input sequence."""
    qm, rm = np.diag(q), np.diag(r)
    p = qm.copy()
    gains = []
    for _ in range(n):
        k = np.linalg.solve(rm + b.T @ p @ b, b.T @ p @ a)
        gains.append(k)
        p = qm + a.T @ p @ (a - b @ k)
    x, plan = x0.copy(), []
    for k in reversed(gains):
        u = -k @ x
        plan.append(u)
        x = a @ x + b @ u
    return np.concatenate(plan)


# ---------------------------------------------------------------------------- fixtures
STEER_WEIGHTS = [
    ([0.1, 0.1, 100.0], [0.5]),
    ([0.11, 5.09, 20.0], [0.41]),
    ([0.2, 5.18, 14.66], [0.1]),
]
DIVE_WEIGHTS = [([1.0, 1.0, 1.0, 10.0], [0.1]), ([1.9, 0.01, 0.4, 48.35], [0.02])]


def random_steer_state(rng):
    return np.array([rng.normal(0, 0.3), rng.normal(0, 0.05), rng.uniform(-0.4, 0.4)])


def random_dive_state(rng):
    return np.array(
        [rng.normal(0, 0.2), rng.normal(0, 0.03), rng.normal(0, 0.1), 20 + rng.normal(0, 3)]
    )


def dive_reference(k, n):
    t = TS * np.arange(k + 1, k + n + 1)
    ref = np.zeros((n, 4))
    ref[:, 3] = 20 + 10 * np.sin(0.05 * np.pi * t)
    return ref


CASES = [
    pytest.param(steering, q, r, n, id=f"steer-q{q[2]}-Np{n}")
    for q, r in STEER_WEIGHTS
    for n in (2, 10, 30)
] + [
    pytest.param(diving, q, r, n, id=f"dive-q{q[3]}-Np{n}")
    for q, r in DIVE_WEIGHTS
    for n in (2, 10, 30)
]


# ---------------------------------------------------------------------------- accuracy
@pytest.mark.parametrize(("plant", "q", "r", "n"), CASES)
def test_matches_independent_qp_with_input_bounds(plant, q, r, n):
    a, b = plant()
    rng = np.random.default_rng(n)
    nx = a.shape[0]
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM)
    n_active = 0
    for k in range(15):
        if nx == 3:
            x0, ref = random_steer_state(rng), np.tile([0.0, 0.0, np.deg2rad(10)], (n, 1))
        else:
            x0, ref = random_dive_state(rng), dive_reference(k, n)
        u = mpc.solve(x0, ref)
        expected = reference_plan(a, b, np.array(q), np.array(r), n, x0, ref, -LIM, LIM)
        assert u == pytest.approx(expected[:1], abs=1e-5)
        np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-5)
        n_active += int(np.any(np.isclose(np.abs(expected), LIM)))
        mpc.reset()
    assert mpc.n_fallbacks == 0
    assert n_active > 0, "the cases should exercise active input bounds"


@pytest.mark.parametrize("n", [1, 2, 10, 30])
@pytest.mark.parametrize("plant", [steering, diving])
def test_unconstrained_equals_finite_horizon_lq(plant, n):
    a, b = plant(1.8288)
    nx = a.shape[0]
    q, r = np.linspace(1.0, 3.0, nx), np.array([0.3])
    mpc = MPC(a, b, q, r, n, u_min=-np.inf, u_max=np.inf)
    rng = np.random.default_rng(7)
    for _ in range(10):
        x0 = rng.normal(size=nx) * 0.2
        u = mpc.solve(x0)
        expected = riccati_plan(a, b, q, r, n, x0)
        assert u == pytest.approx(expected[:1], rel=1e-6, abs=1e-9)
        np.testing.assert_allclose(mpc.plan.ravel(), expected, rtol=1e-6, atol=1e-9)


def test_rate_bounds_match_independent_qp_and_hold_in_closed_loop():
    a, b = steering()
    n, du = 10, np.deg2rad(1.5)
    q, r = np.array([0.1, 0.1, 100.0]), np.array([0.5])
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM, du_max=du)
    mpc.reset(u_prev=[0.0])
    x, ref = np.zeros(3), np.tile([0, 0, np.deg2rad(10)], (n, 1))
    applied = [np.zeros(1)]
    for k in range(80):
        u_prev = mpc.u_prev
        u = mpc.solve(x, ref)
        if k % 8 == 0:
            expected = reference_plan(a, b, q, r, n, x, ref, -LIM, LIM, du=du, u_prev=u_prev)
            np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-5)
        plan = mpc.plan.ravel()
        assert np.all(np.abs(np.diff(plan)) <= du + 1e-9)
        assert np.all(np.abs(plan) <= LIM + 1e-9)
        applied.append(u)
        x = a @ x + b @ u
    steps = np.abs(np.diff(np.concatenate(applied)))
    assert steps.max() <= du + 1e-12
    assert steps.max() == pytest.approx(du, rel=1e-6), "the rate bound should be active"
    assert mpc.n_fallbacks == 0


def test_input_bounds_never_violated_in_closed_loop():
    a, b = diving()
    n, lo, hi = 10, np.deg2rad(-5.0), np.deg2rad(8.0)
    mpc = MPC(a, b, [1, 1, 1, 10], 0.1, n, u_min=lo, u_max=hi)
    x = np.array([0, 0, 0, 20.0])
    inputs = np.empty(300)
    for k in range(300):
        u = mpc.solve(x, dive_reference(k, n))
        inputs[k] = u[0]
        assert np.all(mpc.plan >= lo - 1e-9) and np.all(mpc.plan <= hi + 1e-9)
        x = a @ x + b @ u
    assert inputs.min() >= lo and inputs.max() <= hi
    assert np.isclose(inputs.min(), lo) and np.isclose(inputs.max(), hi)
    assert mpc.n_fallbacks == 0


def test_multi_input_plant():
    rng = np.random.default_rng(3)
    ac = rng.normal(size=(4, 4)) * 0.5 - np.eye(4)
    a, b = c2d(ac, rng.normal(size=(4, 2)))
    q, r, n = np.array([1.0, 2.0, 0.5, 3.0]), np.array([0.2, 0.4]), 8
    lo, hi = np.array([-0.3, -0.1]), np.array([0.3, 0.2])
    mpc = MPC(a, b, q, r, n, u_min=lo, u_max=hi)
    for _ in range(10):
        x0, ref = rng.normal(size=4), rng.normal(size=(n, 4))
        u = mpc.solve(x0, ref)
        expected = reference_plan(a, b, q, r, n, x0, ref, lo, hi)
        assert u.shape == (2,)
        np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-5)


# ---------------------------------------------------------------------------- soft state bounds
def soft_reference_plan(a, b, q, r, n, x0, ref, comp, x_hi, rho1, rho2):
    """Independent soft-bound QP: variables [U, S], S one slack per step on state ``comp``."""
    h, g, gmat, free = simulate_qp(a, b, q, r, n, x0, ref)
    nx = a.shape[0]
    gc, fc = gmat[comp::nx], free[comp::nx]
    hh = np.zeros((2 * n, 2 * n))
    hh[:n, :n], hh[n:, n:] = 2 * h, 2 * rho2 * np.eye(n)
    gg = np.concatenate([2 * g, np.full(n, rho1)])
    eye = np.eye(n)
    zero = np.zeros((n, n))
    rows = np.vstack(
        [
            np.hstack([gc, -eye]),
            np.hstack([zero, -eye]),
            np.hstack([eye, zero]),
            np.hstack([-eye, zero]),
        ]
    )
    rhs = np.concatenate([x_hi - fc, np.zeros(n), np.full(n, LIM), np.full(n, LIM)])
    start = np.concatenate([np.zeros(n), np.maximum(fc - x_hi, 0.0) + 1.0])
    return active_set_qp(hh, gg, rows, rhs, start)


def test_soft_bound_reachable_is_exact():
    a, b = steering()
    n, q, r = 10, np.array([0.1, 0.1, 100.0]), np.array([0.5])
    r_max = 0.03  # yaw-rate bound [rad/s] that the unconstrained step response exceeds
    free = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM)
    soft = MPC(
        a,
        b,
        q,
        r,
        n,
        u_min=-LIM,
        u_max=LIM,
        x_min=[-np.inf, -r_max, -np.inf],
        x_max=[np.inf, r_max, np.inf],
    )
    ref = np.tile([0, 0, np.deg2rad(10)], (n, 1))
    x0 = np.zeros(3)
    free.solve(x0, ref)
    _, g_pred = get_prediction(a, b).matrices(n)
    rates = (g_pred @ free.plan.ravel())[1::3]
    assert np.abs(rates).max() > r_max * 1.2, "the bound must bite"
    soft.solve(x0, ref)
    rates = (g_pred @ soft.plan.ravel())[1::3]
    assert np.abs(rates).max() <= r_max + 1e-7
    # hard-constrained QP (independent): exact penalty => same plan
    h, g, gmat, _ = simulate_qp(a, b, q, r, n, x0, ref)
    gc = gmat[1::3]
    eye = np.eye(n)
    rows = np.vstack([gc, -gc, eye, -eye])
    rhs = np.concatenate([np.full(2 * n, r_max), np.full(2 * n, LIM)])
    hard = active_set_qp(2 * h, 2 * g, rows, rhs, np.zeros(n))
    np.testing.assert_allclose(soft.plan.ravel(), hard, atol=1e-5)


def test_soft_bound_unreachable_still_solves():
    a, b = steering()
    n, q, r = 10, np.array([0.1, 0.1, 100.0]), np.array([0.5])
    psi_max = -0.2  # the vehicle starts at psi = 0.3 rad: unreachable within the horizon
    inf = np.inf
    kw = {"u_min": -LIM, "u_max": LIM, "x_min": [-inf, -inf, -inf], "x_max": [inf, inf, psi_max]}
    mpc = MPC(a, b, q, r, n, soft_weight=50.0, soft_weight_quad=5.0, **kw)
    x0 = np.array([0.0, 0.0, 0.3])
    ref = np.tile([0, 0, 0.3], (n, 1))
    u = mpc.solve(x0, ref)
    assert mpc.n_fallbacks == 0 and mpc.last_status == "solved"
    assert np.all(np.isfinite(u)) and np.all(np.abs(mpc.plan) <= LIM + 1e-9)
    expected = soft_reference_plan(a, b, q, r, n, x0, ref, 2, psi_max, 50.0, 5.0)
    np.testing.assert_allclose(mpc.plan.ravel(), expected[:n], atol=1e-5)
    # with the default (large) penalty the controller steers hardest towards the bound
    strict = MPC(a, b, q, r, n, **kw)
    assert strict.solve(x0, ref)[0] == pytest.approx(LIM)
    assert strict.n_fallbacks == 0


def test_soft_bounds_with_rate_bounds_in_closed_loop():
    a, b = diving()
    n, q_max = 10, 0.2  # pitch-rate bound [rad/s]; the depth reference asks for more
    inf = np.inf
    mpc = MPC(
        a, b, [1, 1, 1, 10], 0.1, n, u_min=-LIM, u_max=LIM, du_max=np.deg2rad(2.0),
        x_min=[-inf, -q_max, -inf, -inf], x_max=[inf, q_max, inf, inf],
    )  # fmt: skip
    free = MPC(a, b, [1, 1, 1, 10], 0.1, n, u_min=-LIM, u_max=LIM, du_max=np.deg2rad(2.0))
    x, xf, q_seen, qf_seen = np.array([0, 0, 0, 20.0]), np.array([0, 0, 0, 20.0]), 0.0, 0.0
    for k in range(150):
        x = a @ x + b @ mpc.solve(x, dive_reference(k, n))
        xf = a @ xf + b @ free.solve(xf, dive_reference(k, n))
        q_seen, qf_seen = max(q_seen, abs(x[1])), max(qf_seen, abs(xf[1]))
    assert qf_seen > 1.2 * q_max, "the bound must bite"
    assert q_seen <= q_max + 1e-6
    assert mpc.n_fallbacks == 0


# ---------------------------------------------------------------------------- fallback
STATUS_TEXT = {
    osqp.SolverStatus.OSQP_SOLVED: "solved",
    osqp.SolverStatus.OSQP_SOLVED_INACCURATE: "solved inaccurate",
    osqp.SolverStatus.OSQP_MAX_ITER_REACHED: "maximum iterations reached",
}


def _fake_result(status, x, y):
    info = SimpleNamespace(status=STATUS_TEXT[status], status_val=status, iter=1)
    return SimpleNamespace(x=x, y=y, info=info)


def test_fallback_on_exception_walks_the_previous_plan():
    a, b = steering()
    n = 5
    # (OSQP's failure is the subject: the active-set warm path would answer these steps)
    mpc = MPC(a, b, [0.1, 0.1, 100.0], 0.5, n, u_min=-LIM, u_max=LIM, active_set_warm=False)
    x, ref = np.zeros(3), np.tile([0, 0, np.deg2rad(10)], (n, 1))
    mpc.solve(x, ref)
    plan = mpc.plan

    def boom(raise_error=None):
        raise RuntimeError("solver exploded")

    mpc._solver.solve = boom
    for step in range(1, n):
        u = mpc.solve(x, ref)
        assert u == pytest.approx(plan[step])
        assert mpc.n_fallbacks == step and mpc.last_fallback
        assert mpc.last_status.startswith("exception")
    # plan exhausted: hold the previous input
    assert mpc.solve(x, ref) == pytest.approx(plan[n - 1])
    assert mpc.n_fallbacks == n and mpc.n_solves == n + 1


def test_fallback_without_history_is_zero_clamped_to_bounds():
    a, b = steering()
    mpc = MPC(a, b, [1, 1, 1], 1.0, 3, u_min=0.05, u_max=0.2)
    mpc._solver.solve = lambda raise_error=None: _fake_result(
        osqp.SolverStatus.OSQP_MAX_ITER_REACHED, np.full(3, np.nan), np.full(3, np.nan)
    )
    assert mpc.solve(np.zeros(3)) == pytest.approx([0.05])
    assert mpc.n_fallbacks == 1
    mpc.reset(u_prev=[0.1])
    assert mpc.solve(np.zeros(3)) == pytest.approx([0.1])
    assert mpc.n_fallbacks == 1


def test_fallback_on_max_iter_with_real_osqp():
    a, b = diving()
    settings = {"max_iter": 1, "check_termination": 1}
    mpc = MPC(
        a, b, [1, 1, 1, 10], 0.1, 10, u_min=-LIM, u_max=LIM, settings=settings, warm_start=False,
        refine=False,
    )  # fmt: skip
    mpc.reset(u_prev=[0.01])
    u = mpc.solve(np.array([0, 0, 0, 20.0]), dive_reference(0, 10))
    assert mpc.last_status == "maximum iterations reached"
    assert mpc.n_fallbacks == 1 and u == pytest.approx([0.01])


def test_unfinished_osqp_iterate_is_rescued_when_certified():
    a, b = diving()
    n = 10
    q, r = np.array([1.0, 1.0, 1.0, 10.0]), np.array([0.1])
    settings = {"max_iter": 25, "check_termination": 25}
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM, settings=settings)
    rng = np.random.default_rng(11)
    for k in range(20):
        x0 = random_dive_state(rng)
        mpc.solve(x0, dive_reference(k, n))
        if not mpc.last_fallback:
            expected = reference_plan(a, b, q, r, n, x0, dive_reference(k, n), -LIM, LIM)
            np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-6)
    assert mpc.n_rescued > 0


def test_fallback_input_is_clamped_to_the_bounds():
    a, b = steering()
    mpc = MPC(a, b, [1, 1, 1], 1.0, 3, u_min=-LIM, u_max=LIM, du_max=np.deg2rad(1.0))
    mpc._solver.solve = lambda raise_error=None: _fake_result(
        osqp.SolverStatus.OSQP_SOLVED, np.full(3, np.nan), np.zeros(5)
    )
    mpc.reset(u_prev=[0.5])  # outside the box: clamped to u_max
    assert mpc.u_prev == pytest.approx([LIM])
    assert mpc.solve(np.zeros(3)) == pytest.approx([LIM])
    assert mpc.n_fallbacks == 1 and mpc.last_status == "solved (non-finite iterate)"


def test_non_finite_inputs_fall_back_without_raising():
    a, b = steering()
    mpc = MPC(a, b, [1, 1, 1], 1.0, 4, u_min=-LIM, u_max=LIM)
    u0 = mpc.solve(np.array([0, 0, 0.2]))
    assert mpc.solve(np.array([np.nan, 0, 0])).shape == (1,)
    assert mpc.solve(np.zeros(3), np.array([0, 0, np.inf])).shape == (1,)
    assert mpc.n_fallbacks == 2 and mpc.last_status == "non-finite input"
    assert np.isfinite(u0).all()
    assert mpc.solve(np.array([0, 0, 0.2])).shape == (1,) and not mpc.last_fallback


def test_inaccurate_solution_accepted_or_not():
    a, b = steering()
    for accept, fallbacks in ((True, 0), (False, 1)):
        mpc = MPC(
            a, b, [1, 1, 1], 1.0, 3, u_min=-LIM, u_max=LIM, accept_inaccurate=accept, refine=False,
            shortcut=False,  # x = 0 is unconstrained: without this OSQP would not be called
        )  # fmt: skip
        mpc._solver.solve = lambda raise_error=None: _fake_result(
            osqp.SolverStatus.OSQP_SOLVED_INACCURATE, np.array([0.1, 0.0, 0.0]), np.zeros(3)
        )
        u = mpc.solve(np.zeros(3))
        assert mpc.n_fallbacks == fallbacks and mpc.n_inaccurate == 1 - fallbacks
        assert u == pytest.approx([0.1 if accept else 0.0])


# ---------------------------------------------------------------------------- warm start, horizons
def _closed_loop(mode, q, r, n, du=None, steps=200):
    a, b = diving()
    # OSQP's warm start is the subject: OSQP on every constrained step (no active-set warm path)
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM, du_max=du, warm_start=mode,
              active_set_warm=False)  # fmt: skip
    x, inputs = np.array([0, 0, 0, 20.0]), np.empty(steps)
    for k in range(steps):
        u = mpc.solve(x, dive_reference(k, n))
        inputs[k] = u[0]
        x = a @ x + b @ u
    return inputs, mpc


@pytest.mark.parametrize(
    ("q", "r", "n", "du"),
    [([1, 1, 1, 10], 0.1, 10, np.deg2rad(2.0)), ([30, 30, 30, 200], 0.01, 30, None)],
)
def test_warm_start_same_answer_fewer_iterations(q, r, n, du):
    cold, mpc_cold = _closed_loop(WarmStart.COLD, q, r, n, du)
    warm, mpc_warm = _closed_loop(WarmStart.PREVIOUS, q, r, n, du)
    np.testing.assert_allclose(warm, cold, atol=1e-6)
    assert mpc_warm.total_iter < 0.8 * mpc_cold.total_iter
    shifted, mpc_shift = _closed_loop("shift", q, r, n, du)  # same answer; iterations vary
    np.testing.assert_allclose(shifted, cold, atol=1e-6)
    assert mpc_cold.n_fallbacks == mpc_warm.n_fallbacks == mpc_shift.n_fallbacks == 0


@pytest.mark.parametrize("n", [1, 2, 30])
@pytest.mark.parametrize("du", [None, 0.02])
def test_horizons(n, du):
    a, b = steering()
    mpc = MPC(a, b, [0.1, 0.1, 100.0], 0.5, n, u_min=-LIM, u_max=LIM, du_max=du)
    x = np.zeros(3)
    for _ in range(50):
        u = mpc.solve(x, [0, 0, np.deg2rad(10)])
        x = a @ x + b @ u
    assert mpc.plan.shape == (n, 1) and mpc.n_variables == n
    assert mpc.n_fallbacks == 0 and x[2] > 0


# ---------------------------------------------------------------------------- validation, helpers
@pytest.mark.parametrize(
    ("kwargs", "message"),
    [
        ({"q": [1, 1]}, "q must have length 3"),
        ({"q": [1, -1, 1]}, "q must be > 0"),
        ({"q": [1, np.nan, 1]}, "q must be finite"),
        ({"r": 0.0}, "r must be > 0"),
        ({"r": [1, 1]}, "r must have length 1"),
        ({"horizon": 0}, "horizon"),
        ({"horizon": 2.5}, "horizon"),
        ({"horizon": True}, "horizon"),
        ({"horizon": "10"}, "horizon"),
        ({"u_min": 0.5}, "u_min must be <= u_max"),
        ({"du_max": 0.0}, "du_max must be > 0"),
        ({"x_min": [0, 0]}, "x_min must have length 3"),
        ({"warm_start": "hot"}, "warm_start"),
        ({"soft_weight_quad": 0.0}, "soft_weight_quad"),
    ],
)
def test_validation(kwargs, message):
    a, b = steering()
    args = {"q": [1, 1, 1], "r": 1.0, "horizon": 5, "u_min": -0.3, "u_max": 0.3} | kwargs
    with pytest.raises(ValueError, match=message):
        MPC(a, b, args.pop("q"), args.pop("r"), args.pop("horizon"), **args)


def test_shape_errors_and_integral_float_horizon():
    a, b = steering()
    with pytest.raises(ValueError, match="B must have shape"):
        MPC(a, np.ones((2, 1)), [1, 1, 1], 1.0, 5, u_min=-1, u_max=1)
    mpc = MPC(a, b, [1, 1, 1], 1.0, 5.0, u_min=-1, u_max=1)
    assert mpc.horizon == 5
    with pytest.raises(ValueError, match="x_ref must have shape"):
        mpc.solve(np.zeros(3), np.zeros((4, 3)))
    with pytest.raises(ValueError, match="x must have shape"):
        mpc.solve(np.zeros(4))


def test_prediction_matrices_and_cache():
    a, b = diving()
    pred = get_prediction(a, b)
    assert get_prediction(a.copy(), b.copy()) is pred
    f, g = pred.matrices(6)
    assert pred.matrices(6)[1] is g
    _, _, gmat, free = simulate_qp(
        a, b, np.ones(4), np.ones(1), 6, np.arange(4.0), np.zeros((6, 4))
    )
    np.testing.assert_allclose(g, gmat, atol=1e-14)
    np.testing.assert_allclose(f @ np.arange(4.0), free, atol=1e-12)
    f30, _ = pred.matrices(30)
    np.testing.assert_allclose(f30[: 6 * 4], f, atol=1e-14)
    with pytest.raises(ValueError):
        g[0, 0] = 1.0  # shared matrices are read-only


def test_reference_preview():
    samples = np.arange(10.0)[:, None] * [1.0, 2.0]
    out = reference_preview(samples, 7, 4)
    np.testing.assert_array_equal(out[:, 0], [8, 9, 9, 9])
    fn = reference_preview(lambda t: [0.0, t], 2, 3, ts=0.5)
    np.testing.assert_allclose(fn, [[0, 1.5], [0, 2.0], [0, 2.5]])
    assert reference_preview(lambda t: 2 * t, 0, 2, ts=0.1).shape == (2, 1)
    with pytest.raises(ValueError, match="ts"):
        reference_preview(lambda t: t, 0, 2)


def test_reset_reproduces_the_episode_and_pickling_rebuilds():
    a, b = steering()
    mpc = MPC(a, b, [0.1, 0.1, 100.0], 0.5, 10, u_min=-LIM, u_max=LIM, du_max=0.03)

    def episode(ctrl):
        ctrl.reset(u_prev=[0.0])
        x, out = np.zeros(3), np.empty(60)
        for k in range(60):
            out[k] = ctrl.solve(x, [0, 0, np.deg2rad(10)])[0]
            x = a @ x + b @ out[k : k + 1]
        return out

    first = episode(mpc)
    np.testing.assert_allclose(episode(mpc), first, atol=1e-9)
    clone = pickle.loads(pickle.dumps(mpc))
    assert clone.n_solves == 0 and clone.du_max == pytest.approx([0.03])
    np.testing.assert_allclose(episode(clone), first, atol=1e-9)


def test_refinement_error_keeps_the_osqp_iterate():
    a, b = steering()
    mpc = MPC(a, b, [0.1, 0.1, 100.0], 0.5, 10, u_min=-LIM, u_max=LIM)

    def broken(*args):
        raise np.linalg.LinAlgError("SVD did not converge")

    mpc._refiner.refine = broken
    u = mpc.solve(np.zeros(3), [0, 0, np.deg2rad(10)])
    assert mpc.n_fallbacks == 0 and mpc.n_unrefined == 1 and np.isfinite(u).all()
