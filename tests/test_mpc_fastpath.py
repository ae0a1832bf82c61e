"""Tests of the MPC's fast path: the exact unconstrained shortcut, its counters and warm start, the
lean ``solve``/``solve_preview`` entry points and the direct OSQP session.

The shortcut is checked against the same controller with ``shortcut=False`` (OSQP + certified
refinement) and against an unconstrained minimiser computed here independently (by simulating the
plant, as in tests/test_mpc.py).
"""

from __future__ import annotations

import functools
import pickle
import warnings

import numpy as np
import pytest
from test_mpc import LIM, TS, dive_reference, diving, simulate_qp, steering

from auv_mj.control import MPC
from auv_mj.control import mpc as mpc_module
from auv_mj.control.mpc import SHORTCUT_STATUS
from auv_mj.control.refine import ActiveSetRefiner

INF = np.inf
STEER_Q, STEER_R = np.array([0.1, 0.1, 100.0]), np.array([0.5])
DIVE_Q, DIVE_R = np.array([1.0, 1.0, 1.0, 10.0]), np.array([0.1])
DU = {"steer": np.deg2rad(2.0), "dive": np.deg2rad(10.0)}  # rate bounds (rad per sample)
R_MAX = 0.03  # yaw-rate bound (rad/s) of the steering cases
Q_MAX = 0.2  # pitch-rate bound (rad/s) of the diving cases


def free_minimiser(a, b, q, r, n, x0, ref):
    """Unconstrained minimiser U* (n*nu,) and its predicted states (n, nx), computed here."""
    h, g, gmat, free = simulate_qp(a, b, q, r, n, x0, ref)
    plan = -np.linalg.solve(h, g)
    return plan, (free + gmat @ plan).reshape(n, -1)


def options(plane: str, kind: str) -> dict:
    """Constraint sets: input box only, + rate bound, + soft rate-state bound, or all."""
    kw: dict = {"u_min": -LIM, "u_max": LIM}
    if kind in ("rate", "all"):
        kw["du_max"] = DU[plane]
    if kind in ("soft", "all"):
        if plane == "steer":
            kw["x_min"], kw["x_max"] = [-INF, -R_MAX, -INF], [INF, R_MAX, INF]
        else:
            kw["x_min"], kw["x_max"] = [-INF, -Q_MAX, -INF, -INF], [INF, Q_MAX, INF, INF]
    return kw


@functools.cache
def dive_track() -> np.ndarray:
    """States (400, 4) of a depth-tracking closed loop (Np = 10, input box): after the initial
    transient the unconstrained minimiser is mostly feasible near these states."""
    a, b = diving()
    mpc = MPC(a, b, DIVE_Q, DIVE_R, 10, u_min=-LIM, u_max=LIM)
    x, states = np.array([0.0, 0.0, 0.0, 20.0]), np.empty((400, 4))
    for k in range(400):
        states[k] = x
        x = a @ x + b @ mpc.solve(x, dive_reference(k, 10))
    states.setflags(write=False)
    return states


def random_case(plane, n, rng):
    """A state and reference whose error ranges over decades (both regimes occur)."""
    if plane == "steer":
        scale = 10 ** rng.uniform(-2.0, 0.0)
        x0 = scale * np.array([rng.normal(0, 0.3), rng.normal(0, 0.05), rng.uniform(-0.4, 0.4)])
        return x0, np.tile([0.0, 0.0, scale * np.deg2rad(10)], (n, 1))
    scale = 10 ** rng.uniform(-3.0, 1.0)
    k = int(rng.integers(100, 400))
    x0 = dive_track()[k] + scale * rng.normal(0, 1, 4) * [0.05, 0.01, 0.02, 0.5]
    return x0, dive_reference(k, n)


PLANTS = {"steer": (steering, STEER_Q, STEER_R), "dive": (diving, DIVE_Q, DIVE_R)}


# ---------------------------------------------------------------------------- exactness
@pytest.mark.parametrize("kind", ["box", "rate", "soft", "all"])
@pytest.mark.parametrize("n", [2, 10, 30])
@pytest.mark.parametrize("plane", ["steer", "dive"])
def test_shortcut_equals_osqp_on_random_states(plane, n, kind):
    plant, q, r = PLANTS[plane]
    a, b = plant()
    kw = options(plane, kind)
    fast = MPC(a, b, q, r, n, **kw)
    slow = MPC(a, b, q, r, n, shortcut=False, **kw)
    rng = np.random.default_rng(sum(map(ord, plane + kind)) + n)
    taken = compared = 0
    for _ in range(40):
        x0, ref = random_case(plane, n, rng)
        u_prev = None
        if "du_max" in kw:  # half the time near the unconstrained first move: the rate may hold
            plan, _ = free_minimiser(a, b, q, r, n, x0, ref)
            near = rng.random() < 0.5
            u_prev = np.clip(
                plan[:1] + rng.normal(0, DU[plane] / 3 if near else 3 * DU[plane]), -LIM, LIM
            )
        fast.reset(u_prev=u_prev)
        slow.reset(u_prev=u_prev)
        u_fast, u_slow = fast.solve(x0, ref), slow.solve(x0, ref)
        shortcut = fast.last_status == SHORTCUT_STATUS
        taken += shortcut
        # Compare where both answers are exact: a shortcut, or a certified OSQP + refinement.
        # Some soft + rate cases (a tight yaw-rate bound and u_prev far from the plan) exhaust
        # OSQP's 4000 iterations, with or without the shortcut (as before it existed); which of
        # those the refinement rescues depends on the workspace's history (its adapted rho).
        exact_slow = slow.n_fallbacks == 0 and slow.n_unrefined == 0
        exact_fast = fast.n_fallbacks == 0 and fast.n_unrefined == 0
        if shortcut:
            assert exact_slow, "OSQP + refinement must certify the shortcut's problem"
        if exact_fast and exact_slow:
            compared += 1
            np.testing.assert_allclose(u_fast, u_slow, rtol=0, atol=1e-8)
            np.testing.assert_allclose(fast.plan, slow.plan, rtol=0, atol=1e-8)
    assert 0 < taken < 40, f"both regimes should occur (shortcut taken {taken} / 40)"
    assert compared >= (20 if kind == "all" else 36)


@pytest.mark.parametrize(
    ("plane", "kind", "n"),
    [("steer", "rate", 2), ("steer", "rate", 10), ("steer", "all", 30), ("dive", "box", 10),
     ("dive", "all", 10), ("dive", "all", 30)],
)  # fmt: skip
def test_shortcut_equals_osqp_in_closed_loop(plane, kind, n):
    """Lock-step closed loops: warm starts cross from the shortcut to OSQP and back."""
    plant, q, r = PLANTS[plane]
    a, b = plant()
    kw = options(plane, kind)
    fast = MPC(a, b, q, r, n, **kw)
    slow = MPC(a, b, q, r, n, shortcut=False, active_set_warm=False, **kw)  # OSQP every step
    fast.reset(u_prev=[0.0])
    slow.reset(u_prev=[0.0])
    x = np.zeros(3) if plane == "steer" else np.array([0.0, 0.0, 0.0, 20.0])
    switches, last = 0, None
    for k in range(400):
        ref = [0.0, 0.0, np.deg2rad(10)] if plane == "steer" else dive_reference(k, n)
        u = fast.solve(x, ref)
        np.testing.assert_allclose(u, slow.solve(x, ref), rtol=0, atol=1e-8)
        path = fast.last_status == SHORTCUT_STATUS
        switches += last is not None and path != last
        last = path
        x = a @ x + b @ u
    assert fast.n_shortcut > 0 and fast.n_osqp > 0 and switches >= 1
    assert slow.n_shortcut == 0 and slow.n_osqp == slow.n_solves == 400
    assert fast.n_fallbacks == slow.n_fallbacks == 0 and slow.n_unrefined == 0


def test_shortcut_equals_independent_unconstrained_minimiser():
    a, b = diving()
    n = 10
    mpc = MPC(a, b, DIVE_Q, DIVE_R, n, u_min=-LIM, u_max=LIM)
    x0, ref = dive_track()[300] + [0.0, 0.0, 0.0, 0.01], dive_reference(300, n)
    plan, _ = free_minimiser(a, b, DIVE_Q, DIVE_R, n, x0, ref)
    assert np.abs(plan).max() < 0.5 * LIM
    u = mpc.solve(x0, ref)
    assert mpc.last_status == SHORTCUT_STATUS and mpc.last_iter == 0
    np.testing.assert_allclose(mpc.plan.ravel(), plan, rtol=1e-9, atol=1e-12)
    assert u == pytest.approx(plan[:1], rel=1e-9)


# ---------------------------------------------------------------------------- never when binding
def _check_not_taken(mpc, x0, ref):
    mpc.solve(x0, ref)
    assert mpc.last_status != SHORTCUT_STATUS and mpc.last_status == "solved"
    assert mpc.n_shortcut == 0 and mpc.n_osqp == mpc.n_solves == 1


def test_not_taken_when_an_input_bound_would_be_violated():
    a, b = steering()
    n = 10
    x0, ref = np.zeros(3), np.tile([0.0, 0.0, np.deg2rad(10)], (n, 1))
    plan, _ = free_minimiser(a, b, STEER_Q, STEER_R, n, x0, ref)
    assert np.abs(plan).max() > LIM  # the unconstrained plan leaves the box
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM)
    _check_not_taken(mpc, x0, ref)
    assert np.abs(mpc.plan).max() == pytest.approx(LIM)
    # the same state with a box wide enough: the shortcut applies and gives that plan
    wide = MPC(a, b, STEER_Q, STEER_R, n, u_min=-1.01 * np.abs(plan).max(), u_max=INF)
    wide.solve(x0, ref)
    assert wide.last_status == SHORTCUT_STATUS
    np.testing.assert_allclose(wide.plan.ravel(), plan, rtol=1e-9, atol=1e-12)


def test_not_taken_when_a_rate_bound_would_be_violated():
    a, b = diving()
    n = 10
    x0, ref = dive_track()[300], dive_reference(300, n)
    plan, _ = free_minimiser(a, b, DIVE_Q, DIVE_R, n, x0, ref)
    assert np.abs(plan).max() < 0.5 * LIM  # inside the box ...
    steps = np.abs(np.diff(plan))
    du = 1.5 * steps.max()  # ... and no rate bound within the plan binds ...
    kw = {"u_min": -LIM, "u_max": LIM, "du_max": du}
    free_start = MPC(a, b, DIVE_Q, DIVE_R, n, **kw)
    free_start.solve(x0, ref)  # (no previous input: the first move is free)
    assert free_start.last_status == SHORTCUT_STATUS
    mpc = MPC(a, b, DIVE_Q, DIVE_R, n, **kw)
    u_prev = plan[:1] - 2 * du * np.sign(plan[0])  # ... but u_prev is too far from the first move
    mpc.reset(u_prev=u_prev)
    _check_not_taken(mpc, x0, ref)
    assert abs(mpc.plan[0, 0] - u_prev[0]) == pytest.approx(du)
    assert np.all(np.abs(np.diff(mpc.plan[:, 0])) <= du + 1e-9)
    # an interior rate bound (j >= 1) binding also rules the shortcut out
    tight = MPC(a, b, DIVE_Q, DIVE_R, n, u_min=-LIM, u_max=LIM, du_max=0.9 * steps.max())
    _check_not_taken(tight, x0, ref)


def test_not_taken_when_a_soft_state_bound_would_be_violated():
    a, b = steering()
    n = 10
    x0, ref = np.zeros(3), np.tile([0.0, 0.0, np.deg2rad(1)], (n, 1))
    plan, states = free_minimiser(a, b, STEER_Q, STEER_R, n, x0, ref)
    assert np.abs(plan).max() < LIM  # inputs inside the box, but the yaw rate exceeds r_max
    r_max = 0.8 * np.abs(states[:, 1]).max()
    bounds = {"x_min": [-INF, -r_max, -INF], "x_max": [INF, r_max, INF]}
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, **bounds)
    _check_not_taken(mpc, x0, ref)
    _, g_pred = mpc_module.get_prediction(a, b).matrices(n)
    assert np.abs((g_pred @ mpc.plan.ravel())[1::3]).max() <= r_max + 1e-7
    loose = {"x_min": [-INF, -1.2 * r_max / 0.8, -INF], "x_max": [INF, 1.2 * r_max / 0.8, INF]}
    ok = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, **loose)
    ok.solve(x0, ref)
    assert ok.last_status == SHORTCUT_STATUS
    np.testing.assert_allclose(ok.plan.ravel(), plan, rtol=1e-9, atol=1e-12)


@pytest.mark.parametrize("plane", ["steer", "dive"])
def test_shortcut_taken_exactly_when_the_free_minimiser_is_feasible(plane):
    """Over random states: shortcut <=> the independent free minimiser meets every constraint."""
    plant, q, r = PLANTS[plane]
    a, b = plant()
    n = 10
    kw = options(plane, "all")
    mpc = MPC(a, b, q, r, n, **kw)
    comp, bound = (1, R_MAX) if plane == "steer" else (1, Q_MAX)
    rng = np.random.default_rng(5)
    seen = {True: 0, False: 0}
    for _ in range(150):
        x0, ref = random_case(plane, n, rng)
        plan, states = free_minimiser(a, b, q, r, n, x0, ref)
        u_prev = np.clip(plan[:1] + rng.normal(0, DU[plane]), -LIM, LIM)
        moves = np.diff(np.concatenate([u_prev, plan]))
        slack = min(LIM - np.abs(plan).max(), DU[plane] - np.abs(moves).max(),
                    bound - np.abs(states[:, comp]).max())  # fmt: skip
        if abs(slack) < 1e-9:
            continue  # too close to call in floating point
        mpc.reset(u_prev=u_prev)
        mpc.solve(x0, ref)
        assert (mpc.last_status == SHORTCUT_STATUS) == (slack > 0)
        seen[slack > 0] += 1
    assert seen[True] > 10 and seen[False] > 10


# ---------------------------------------------------------------------------- counters, warm start
def test_counters_add_up():
    a, b = diving()
    n = 10
    mpc = MPC(a, b, DIVE_Q, DIVE_R, n, **options("dive", "all"))
    x = np.array([0.0, 0.0, 0.0, 20.0])
    real_solve = mpc._solver.solve

    def flaky(raise_error=None):
        if mpc.n_solves % 7 == 0:
            raise RuntimeError("injected")
        return real_solve(raise_error=raise_error)

    mpc._solver.solve = flaky
    osqp_failures = 0
    for k in range(300):
        xk = np.full(4, np.nan) if k % 50 == 49 else x
        calls = mpc.n_osqp_calls
        u = mpc.solve(xk, dive_reference(k, n))
        osqp_failures += mpc.last_fallback and mpc.n_osqp_calls > calls
        x = a @ x + b @ u
        assert (
            mpc.n_shortcut + mpc.n_warm_active + mpc.n_osqp + mpc.n_fallbacks
            == mpc.n_solves
            == k + 1
        )
        assert mpc.n_osqp_calls == mpc.n_osqp + osqp_failures
    assert mpc.n_shortcut > 0 and mpc.n_osqp > 0 and osqp_failures > 0
    assert mpc.n_fallbacks == osqp_failures + 6  # and the six NaN states
    mpc.reset()
    assert mpc.n_solves == mpc.n_shortcut == mpc.n_osqp == mpc.n_osqp_calls == 0
    assert mpc.n_warm_active == 0


def test_osqp_is_warm_started_from_the_shortcut_solution():
    a, b = diving()
    n = 10
    kw = options("dive", "soft")
    mpc = MPC(a, b, DIVE_Q, DIVE_R, n, **kw)
    starts = []
    real = mpc._solver.warm_start
    mpc._solver.warm_start = lambda x, y: (starts.append((x.copy(), y.copy())), real(x, y))[1]
    mpc.solve(dive_track()[300], dive_reference(300, n))
    assert mpc.last_status == SHORTCUT_STATUS and not starts
    plan = mpc.plan
    mpc.solve(dive_track()[301] + [0.0, 0.0, 0.0, 5.0], dive_reference(301, n))  # saturates
    assert mpc.last_status == "solved" and len(starts) == 1
    z0, y0 = starts[0]
    n_s = mpc.n_variables - n
    np.testing.assert_array_equal(z0, np.concatenate([plan.ravel(), np.zeros(n_s)]))
    np.testing.assert_array_equal(y0[-n_s:], np.full(n_s, -mpc.soft_weight))  # S >= 0 rows
    np.testing.assert_array_equal(y0[:-n_s], 0.0)


def test_shortcut_false_always_calls_osqp_and_pickling_keeps_the_option():
    a, b = steering()
    for flag in (True, False):
        mpc = MPC(
            a, b, STEER_Q, STEER_R, 10, u_min=-LIM, u_max=LIM, du_max=DU["steer"], shortcut=flag,
            active_set_warm=flag,  # both off: OSQP on every step
        )  # fmt: skip
        clone = pickle.loads(pickle.dumps(mpc))
        assert clone.shortcut is flag and clone.active_set_warm is flag and clone.n_solves == 0
        for ctrl in (mpc, clone):
            ctrl.reset(u_prev=[0.0])
        x = np.zeros(3)
        for _ in range(80):
            u = mpc.solve(x, [0.0, 0.0, np.deg2rad(10)])
            np.testing.assert_allclose(clone.solve(x, [0.0, 0.0, np.deg2rad(10)]), u, atol=1e-12)
            x = a @ x + b @ u
        for ctrl in (mpc, clone):
            assert (ctrl.n_shortcut > 0) is flag and (flag or ctrl.n_warm_active == 0)
            assert ctrl.n_osqp + ctrl.n_shortcut + ctrl.n_warm_active == 80


# ---------------------------------------------------------------------------- entry points
def test_solve_preview_and_reference_shapes():
    a, b = diving()
    n = 10
    mpc = MPC(a, b, DIVE_Q, DIVE_R, n, u_min=-LIM, u_max=LIM)
    x0 = np.array([0.0, 0.01, 0.0, 20.2])
    table = dive_reference(0, n + 5)  # the caller's preview table; rows are passed as views
    view = table[1 : n + 1]
    expected = mpc.solve(x0, view)
    assert mpc.solve_preview(x0, np.ascontiguousarray(view).ravel()) == pytest.approx(expected)
    assert mpc.solve(list(x0), view.tolist()) == pytest.approx(expected)  # slow path, same answer
    assert mpc.solve(x0, table[0]) == pytest.approx(mpc.solve(x0, np.tile(table[0], (n, 1))))
    assert mpc.solve(x0[None, :], view) == pytest.approx(expected)  # (1, nx) is flattened
    np.testing.assert_array_equal(table, dive_reference(0, n + 5))  # inputs not modified
    u = mpc.solve(x0, view)
    u[0] = 123.0  # the returned array is the caller's
    assert mpc.u_prev == pytest.approx(expected)
    with pytest.raises(ValueError, match="x_ref must have shape"):
        mpc.solve(x0, table[: n - 1])
    with pytest.raises(ValueError, match="ref_flat must have shape"):
        mpc.solve_preview(x0, view)
    with pytest.raises(ValueError, match="x must have shape"):
        mpc.solve(x0[:3], view)
    # x_ref=None after a preview: the zero reference is restored
    mpc_zero = MPC(a, b, DIVE_Q, DIVE_R, n, u_min=-LIM, u_max=LIM)
    assert mpc.solve(x0) == pytest.approx(mpc_zero.solve(x0, np.zeros((n, 4))))


def test_non_finite_inputs_fall_back_without_warnings():
    a, b = steering()
    mpc = MPC(a, b, STEER_Q, STEER_R, 10, u_min=-LIM, u_max=LIM)
    u0 = mpc.solve(np.array([0.0, 0.0, 0.01]))
    assert mpc.last_status == SHORTCUT_STATUS
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for x, ref in (
            ([np.inf, 0, 0], None),
            ([0, 0, 0], [0, -np.inf, 0]),
            ([np.nan, 1, 0], None),
        ):
            u = mpc.solve(np.array(x, dtype=float), ref)
            assert mpc.last_fallback and mpc.last_status == "non-finite input"
            assert np.isfinite(u).all()
    assert mpc.n_fallbacks == 3 and mpc.solve(np.zeros(3)) == pytest.approx(0 * u0)


def test_public_osqp_api_gives_the_same_answers(monkeypatch):
    a, b = diving()
    n = 10
    kw = options("dive", "all")
    kw |= {"shortcut": False, "active_set_warm": False}  # OSQP on every step
    direct = MPC(a, b, DIVE_Q, DIVE_R, n, **kw)
    assert direct._solver.direct
    monkeypatch.setattr(mpc_module._OsqpSession, "_direct_setup", staticmethod(lambda *a: None))
    public = MPC(a, b, DIVE_Q, DIVE_R, n, **kw)
    assert not public._solver.direct
    x = np.array([0.0, 0.0, 0.0, 20.0])
    for k in range(100):
        u = direct.solve(x, dive_reference(k, n))
        np.testing.assert_allclose(public.solve(x, dive_reference(k, n)), u, atol=1e-8)
        x = a @ x + b @ u
    assert direct.n_fallbacks == public.n_fallbacks == 0


def test_unknown_osqp_setting_is_rejected_at_construction():
    a, b = steering()
    with pytest.raises(ValueError):
        MPC(a, b, STEER_Q, STEER_R, 5, u_min=-LIM, u_max=LIM, settings={"no_such_setting": 1})


def test_refiner_cache_is_bounded_and_consistent():
    a, b = steering()
    mpc = MPC(a, b, STEER_Q, STEER_R, 10, u_min=-LIM, u_max=LIM, du_max=DU["steer"], shortcut=False)
    mpc.reset(u_prev=[0.0])
    x = np.zeros(3)
    for _ in range(100):
        x = a @ x + b @ mpc.solve(x, [0.0, 0.0, np.deg2rad(10)])
    refiner = mpc._refiner
    assert 0 < len(refiner._cache) <= refiner.cache_size
    fresh = ActiveSetRefiner(mpc._qp.P, mpc._qp.C)  # own Cholesky, empty cache
    rng = np.random.default_rng(2)
    qv, lv, uv = mpc._qv.copy(), mpc._lv.copy(), mpc._uv.copy()
    for _ in range(5):
        z = mpc._z + rng.normal(0, 1e-7, mpc._z.size)
        first, second = fresh.refine(qv, lv, uv, z, mpc._y), refiner.refine(qv, lv, uv, z, mpc._y)
        assert first is not None and second is not None
        np.testing.assert_allclose(first[0], second[0], atol=1e-12)
        np.testing.assert_allclose(first[1], second[1], atol=1e-9)


def test_sample_time_is_the_test_plants():
    assert TS == 0.1  # the helpers above build their plants at this sample time
