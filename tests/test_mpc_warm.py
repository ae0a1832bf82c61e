"""Tests of the MPC's certified active-set warm path (auv_mj.control.warmstart.ActiveSetWarm).

The warm path solves the QP on the previous step's active set (shifted one step, or as it is)
and is used only if that solution passes the KKT certificate. Checked here: with the warm path
on and off the answers agree (random states in both regimes, lock-step closed loops that switch
between the paths); an accepted warm solution satisfies the KKT conditions checked here
independently and equals the independent active-set solver's solution; a wrong guess is never
accepted; counters, OSQP's warm start, the fallback policy and pickling.
"""

from __future__ import annotations

import pickle

import numpy as np
import pytest
from test_mpc import LIM, TS, active_set_qp, dive_reference, diving, reference_plan, steering
from test_mpc_fastpath import DU, PLANTS, STEER_Q, STEER_R, options, random_case

from auv_mj.control import MPC
from auv_mj.control.mpc import SHORTCUT_STATUS, WARM_ACTIVE_STATUS
from auv_mj.control.warmstart import ActiveSetWarm

STEP = np.deg2rad(10.0)


def paper_dive_reference(k: int, n: int) -> np.ndarray:
    """The paper's depth reference 20 + 10 sin(0.16 pi t): it saturates the stern planes."""
    t = TS * np.arange(k + 1, k + n + 1)
    ref = np.zeros((n, 4))
    ref[:, 3] = 20 + 10 * np.sin(0.16 * np.pi * t)
    return ref


def kkt_residuals(mpc: MPC, z: np.ndarray, y: np.ndarray) -> tuple[float, float, float, float]:
    """Stationarity, primal infeasibility, wrong multiplier sign (for the bound it is at, or at
    none) and complementarity of (z, y)
    for the QP of the MPC's current step (q, l, u as the last step left them), relative to
    1 + max |q| (dual) and 1 + max |C z| (primal)."""
    qp, q, low, up = mpc._qp, mpc._qv, mpc._lv, mpc._uv
    cz = qp.C @ z
    dual_scale, primal_scale = 1 + np.abs(q).max(), 1 + np.abs(cz).max()
    stat = np.abs(qp.P @ z + q + qp.C.T @ y).max() / dual_scale
    infeas = max((low - cz).max(), (cz - up).max(), 0.0) / primal_scale
    wrong = (
        max(
            np.maximum(y, 0)[cz < up - 1e-7 * primal_scale].max(initial=0.0),
            np.maximum(-y, 0)[cz > low + 1e-7 * primal_scale].max(initial=0.0),
        )
        / dual_scale
    )
    gap = np.abs(y) * np.minimum(np.abs(cz - low), np.abs(up - cz))  # multiplier off bounds
    return stat, infeas, wrong, gap.max() / (dual_scale * primal_scale)  # fmt: skip


def pair(plane, n, kind="box", **extra):
    plant, q, r = PLANTS[plane]
    a, b = plant()
    kw = options(plane, kind) | extra
    return a, b, MPC(a, b, q, r, n, **kw), MPC(a, b, q, r, n, active_set_warm=False, **kw)


# ---------------------------------------------------------------------------- agreement
@pytest.mark.parametrize("kind", ["box", "rate", "soft", "all"])
@pytest.mark.parametrize("n", [2, 10, 30])
@pytest.mark.parametrize("plane", ["steer", "dive"])
def test_warm_path_equals_osqp_on_random_states(plane, n, kind):
    """Pairs of steps: a random state, then a nearby one or another random one (the warm
    path's guess is the first step's active set); both regimes (guess certified or not) occur."""
    _, _, warm, cold = pair(plane, n, kind, shortcut=False)
    rng = np.random.default_rng(sum(map(ord, plane + kind)) + 7 * n)
    taken = rejected = compared = 0
    for _ in range(40):
        x0, ref = random_case(plane, n, rng)
        u_prev = None
        if kind in ("rate", "all"):
            u_prev = np.clip(rng.normal(0, 2 * DU[plane], 1), -LIM, LIM)
        for ctrl in (warm, cold):
            ctrl.reset(u_prev=u_prev)
        if rng.random() < 0.6:
            x1 = x0 * (1 + rng.normal(0, 0.002, x0.size)) + rng.normal(0, 1e-4, x0.size)
        else:
            x1 = random_case(plane, n, rng)[0]
        for x in (x0, x1):
            uw, uc = warm.solve(x, ref), cold.solve(x, ref)
        path = warm.last_status
        taken += path == WARM_ACTIVE_STATUS
        rejected += path not in (WARM_ACTIVE_STATUS, SHORTCUT_STATUS)
        if warm.n_unrefined == cold.n_unrefined == warm.n_fallbacks == cold.n_fallbacks == 0:
            compared += 1
            np.testing.assert_allclose(uw, uc, rtol=0, atol=1e-8)
            np.testing.assert_allclose(warm.plan, cold.plan, rtol=0, atol=1e-8)
        assert cold.n_warm_active == 0
    assert taken > 0 and rejected > 0, (taken, rejected)
    assert compared >= 30


CLOSED_LOOPS = [
    ("steer", "box", 10, "step"), ("steer", "rate", 10, "step"), ("steer", "all", 30, "step"),
    ("dive", "box", 2, "paper"), ("dive", "box", 10, "paper"), ("dive", "box", 30, "paper"),
    ("dive", "rate", 10, "paper"), ("dive", "all", 10, "feasible"), ("dive", "soft", 10, "paper"),
]  # fmt: skip


@pytest.mark.parametrize(("plane", "kind", "n", "ref_kind"), CLOSED_LOOPS)
def test_warm_path_equals_osqp_in_closed_loop(plane, kind, n, ref_kind):
    """Lock-step closed loops (linear plant) switching between shortcut, warm path and OSQP."""
    a, b, warm, cold = pair(plane, n, kind)
    for ctrl in (warm, cold):
        ctrl.reset(u_prev=[0.0])
    x = np.zeros(3) if plane == "steer" else np.array([0.0, 0.0, 0.0, 20.0])
    paths, switches, last = set(), 0, None
    for k in range(300):
        if plane == "steer":
            ref = [0.0, 0.0, STEP if k < 150 else -STEP]
        else:
            ref = (paper_dive_reference if ref_kind == "paper" else dive_reference)(k, n)
        u = warm.solve(x, ref)
        np.testing.assert_allclose(u, cold.solve(x, ref), rtol=0, atol=1e-8)
        np.testing.assert_allclose(warm.plan, cold.plan, rtol=0, atol=1e-8)
        path = warm.last_status
        paths.add(path if path in (WARM_ACTIVE_STATUS, SHORTCUT_STATUS) else "osqp")
        switches += last is not None and path != last
        last = path
        x = a @ x + b @ u
    assert WARM_ACTIVE_STATUS in paths and "osqp" in paths and switches >= 2
    assert warm.n_warm_active > 0 and cold.n_warm_active == 0
    assert warm.n_osqp < cold.n_osqp  # the warm path replaced OSQP solves
    assert warm.n_fallbacks == cold.n_fallbacks == 0


# ---------------------------------------------------------------------------- certificate
@pytest.mark.parametrize(
    ("plane", "kind", "n"),
    [
        ("steer", "rate", 2),
        ("dive", "rate", 10),
        ("dive", "box", 30),
        ("dive", "all", 10),
        ("steer", "soft", 2),
    ],
)
def test_accepted_warm_solutions_are_kkt_points_of_the_qp(plane, kind, n):
    """Every accepted warm step is checked here independently (KKT conditions of the full QP)
    and, for input bounds only, against the independent active-set solver."""
    a, b, mpc, _ = pair(plane, n, kind)
    mpc.reset(u_prev=[0.0])
    x = np.zeros(3) if plane == "steer" else np.array([0.0, 0.0, 0.0, 20.0])
    checked = 0
    _, q, r = PLANTS[plane]
    for k in range(200):
        ref = np.tile([0.0, 0.0, STEP], (n, 1)) if plane == "steer" else paper_dive_reference(k, n)
        u_prev = mpc.u_prev
        u = mpc.solve(x, ref)
        if mpc.last_status == WARM_ACTIVE_STATUS:
            checked += 1
            stat, infeas, wrong, gap = kkt_residuals(mpc, mpc._z, mpc._y)
            assert stat < 1e-9 and infeas < 1e-9 and wrong < 1e-9 and gap < 1e-9
            if kind in ("box", "rate") and k % 5 == 0:
                du = mpc.du_max if kind == "rate" else None
                expected = reference_plan(a, b, q, r, n, x, ref, -LIM, LIM, du=du, u_prev=u_prev)
                np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-6)
        x = a @ x + b @ u
    assert checked > 5


def _guess_after(mpc: MPC, x0, ref0, x1, ref1):
    """Solve at (x0, ref0) with OSQP, then put (x1, ref1) into the controller's QP vectors
    (as a step would) and return the warm path's verdict on the guessed active sets."""
    mpc.reset(u_prev=[0.0])
    mpc.solve(x0, ref0)
    assert mpc.last_status == "solved" and mpc._warm.ready
    mpc._vx[...] = x1
    mpc._vref2d[...] = ref1
    mpc._vu[...] = mpc.plan[0]
    mpc._update_vectors()
    cands = mpc._warm.candidates()
    return mpc._warm.solve(mpc._qv, mpc._lv, mpc._uv), cands


def _eqp(mpc: MPC, J: np.ndarray):
    """Independent EQP solution on the one-sided rows J: (z, y) from the full KKT system."""
    qp, m = mpc._qp, mpc._qp.C.shape[0]
    rows, upper = J % m, J >= m
    ca = qp.C[rows]
    b = np.where(upper, mpc._uv[rows], mpc._lv[rows])
    nz, na = qp.P.shape[0], rows.size
    kkt = np.block([[qp.P, ca.T], [ca, np.zeros((na, na))]])
    sol = np.linalg.solve(kkt, np.concatenate([-mpc._qv, b]))
    y = np.zeros(m)
    y[rows] = sol[nz:]
    return sol[:nz], y


@pytest.mark.parametrize("case", ["fewer_saturated", "no_longer_saturated", "other_side"])
def test_wrong_guess_is_never_accepted(case):
    """The first step saturates the rudder for a few steps; the second state needs a different
    active set. The EQP on each guessed set fails the KKT conditions (checked independently),
    the warm path rejects it, and solve() falls through to OSQP with the right answer."""
    a, b = steering()
    n = 10
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, shortcut=False)
    ref0 = np.tile([0.0, 0.0, STEP], (n, 1))
    x0 = np.zeros(3)
    scale = {"fewer_saturated": 0.4, "no_longer_saturated": 0.05, "other_side": -1.0}[case]
    ref1 = np.tile([0.0, 0.0, scale * STEP], (n, 1))
    sol, cands = _guess_after(mpc, x0, ref0, x0, ref1)
    assert sol is None
    for pat in cands:
        z, y = _eqp(mpc, np.sort(pat.J))
        stat, infeas, wrong, gap = kkt_residuals(mpc, z, y)
        assert stat < 1e-9 and gap < 1e-9  # an exact EQP solution ...
        assert max(infeas, wrong) > 1e-6  # ... that is not a KKT point of the QP
    # through solve(): OSQP answers, and correctly
    mpc.reset(u_prev=[0.0])
    mpc.solve(x0, ref0)
    u = mpc.solve(x0, ref1)
    assert mpc.last_status == "solved" and mpc.n_warm_active == 0 and mpc.n_osqp == 2
    expected = reference_plan(a, b, STEER_Q, STEER_R, n, x0, ref1, -LIM, LIM)
    np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-7)
    assert u == pytest.approx(expected[:1], abs=1e-7)


def test_warm_verdict_matches_an_independent_kkt_check_on_random_perturbations():
    """Random q, l, u near a saturated solution: the warm path accepts a candidate iff the
    independent EQP solution on it is a KKT point (away from the tolerance); an accepted answer
    equals the independent QP solution."""
    a, b = diving()
    n = 10
    _, q, r = PLANTS["dive"]
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM, du_max=DU["dive"], shortcut=False)
    rng = np.random.default_rng(3)
    verdicts = {True: 0, False: 0}
    for _ in range(80):
        k = int(rng.integers(0, 100))
        ref = paper_dive_reference(k, n)
        x = np.array([0.0, 0.0, 0.0, ref[0, 3]]) + rng.normal(0, 1, 4) * [0.05, 0.01, 0.02, 1.0]
        x1 = x + rng.normal(0, 1, 4) * [0.05, 0.01, 0.02, 1.0] * 10 ** rng.uniform(-3, 0)
        sol, cands = _guess_after(mpc, x, ref, x1, paper_dive_reference(k + 1, n))
        independent = []
        for pat in cands:
            try:
                z, y = _eqp(mpc, np.sort(pat.J))
            except np.linalg.LinAlgError:  # dependent rows: never tried by the warm path
                assert pat.degenerate
                independent.append(False)
                continue
            _, infeas, wrong, _ = kkt_residuals(mpc, z, y)
            worst = max(infeas, wrong)
            if 1e-10 < worst < 1e-6:
                break  # too close to the tolerance to call
            independent.append(worst <= 1e-10)
        else:
            assert (sol is not None) == any(independent)
            verdicts[sol is not None] += 1
            if sol is not None:  # the independent primal active-set solver, from u_prev held
                qp = mpc._qp
                exp = active_set_qp(
                    qp.P, mpc._qv, np.vstack([qp.C, -qp.C]),
                    np.concatenate([mpc._uv, -mpc._lv]), np.full(n, mpc._vu[0]),
                )  # fmt: skip
                np.testing.assert_allclose(sol[0], exp, atol=1e-7)
    assert verdicts[True] > 5 and verdicts[False] > 5, verdicts


def test_degenerate_active_sets_are_never_tried():
    """Both bounds of one row, or dependent rows, make no pattern (OSQP handles them)."""
    a, b = steering()
    n = 5
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, du_max=DU["steer"])
    mpc.solve(np.zeros(3), np.tile([0.0, 0.0, STEP], (n, 1)))
    warm = mpc._warm
    assert isinstance(warm, ActiveSetWarm)
    m = mpc._qp.C.shape[0]
    both = warm._pattern(np.array([0, m], dtype=np.intp))  # row 0 at both bounds
    assert warm._attempt(both, np.zeros(n), 1.0) is None and both.degenerate
    # u_0, u_1 at their bounds and the rate row u_1 - u_0: three rows on two inputs' span
    rate0 = n  # first rate row (u_1 - u_0)
    dep = warm._pattern(np.array([0, 1 + m, rate0 + m], dtype=np.intp))
    z_free = -(mpc._refiner.p_inv @ mpc._qv)
    assert warm._attempt(dep, z_free, 1e-9) is None and dep.degenerate


# ---------------------------------------------------------------------------- bookkeeping
def test_counters_osqp_warm_start_and_fallback_with_the_warm_path():
    a, b = diving()
    n = 10
    _, q, r = PLANTS["dive"]
    mpc = MPC(a, b, q, r, n, u_min=-LIM, u_max=LIM)
    starts = []
    real = mpc._solver.warm_start
    mpc._solver.warm_start = lambda x, y: (starts.append((x.copy(), y.copy())), real(x, y))[1]
    x = np.array([0.0, 0.0, 0.0, 20.0])
    last_warm = None
    checked = 0
    for k in range(300):
        before = len(starts)
        u = mpc.solve(x, paper_dive_reference(k, n))
        if mpc.last_status == "solved" and last_warm is not None:
            assert len(starts) == before + 1  # OSQP started from the warm step's solution
            np.testing.assert_array_equal(starts[-1][0], last_warm[0])
            np.testing.assert_array_equal(starts[-1][1], last_warm[1])
            checked += 1
        last_warm = (
            (mpc._z.copy(), mpc._y.copy()) if mpc.last_status == WARM_ACTIVE_STATUS else None
        )
        assert mpc.n_shortcut + mpc.n_warm_active + mpc.n_osqp + mpc.n_fallbacks == mpc.n_solves
        assert mpc.n_osqp_calls == mpc.n_osqp and mpc.last_iter >= 0
        x = a @ x + b @ u
    assert checked > 0 and mpc.n_warm_active > 100 and mpc.n_fallbacks == 0
    assert mpc.total_iter > 0
    # OSQP raising: the warm path still answers while its guess is certified, and when it is
    # not, the fallback walks the last plan
    mpc._solver.solve = lambda raise_error=None: (_ for _ in ()).throw(RuntimeError("boom"))
    ref = paper_dive_reference(300, n)
    ref[:, 3] = x[3]  # an easy step: the saturated guess fails, OSQP raises
    plan = mpc.plan
    u = mpc.solve(x, ref)
    if mpc.last_fallback:
        assert u == pytest.approx(plan[1]) and mpc.last_status.startswith("exception")
    else:
        assert mpc.last_status in (WARM_ACTIVE_STATUS, SHORTCUT_STATUS)
    assert mpc.n_shortcut + mpc.n_warm_active + mpc.n_osqp + mpc.n_fallbacks == mpc.n_solves
    mpc.reset()
    assert mpc.n_warm_active == 0 and not mpc._warm.ready


def test_fallback_when_the_guess_fails_and_osqp_raises():
    a, b = steering()
    n = 5
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, shortcut=False)
    x, ref = np.zeros(3), np.tile([0.0, 0.0, STEP], (n, 1))
    mpc.solve(x, ref)
    plan = mpc.plan
    mpc._solver.solve = lambda raise_error=None: (_ for _ in ()).throw(RuntimeError("boom"))
    u = mpc.solve(x, -ref)  # the other way: the saturated guess is wrong
    assert mpc.last_fallback and u == pytest.approx(plan[1])
    assert mpc.n_fallbacks == 1 and mpc.n_warm_active == 0 and not mpc._warm.ready
    u = mpc.solve(x, -ref)  # no guess after a fallback: OSQP again
    assert mpc.n_fallbacks == 2 and u == pytest.approx(plan[2])


def test_option_off_pickling_and_availability():
    a, b = steering()
    kw = {"u_min": -LIM, "u_max": LIM}
    for flag in (True, False):
        mpc = MPC(a, b, STEER_Q, STEER_R, 10, active_set_warm=flag, **kw)
        clone = pickle.loads(pickle.dumps(mpc))
        assert mpc.active_set_warm is flag and clone.active_set_warm is flag
        x = np.zeros(3)
        for _ in range(60):
            ref = [0.0, 0.0, STEP]
            u = mpc.solve(x, ref)
            np.testing.assert_array_equal(clone.solve(x, ref), u)
            x = a @ x + b @ u
        assert (mpc.n_warm_active > 0) is flag and clone.n_warm_active == mpc.n_warm_active
        assert mpc.n_shortcut + mpc.n_warm_active + mpc.n_osqp == 60
    # the warm path needs the refinement
    assert MPC(a, b, STEER_Q, STEER_R, 10, refine=False, **kw).active_set_warm is False


def test_warm_path_after_a_shortcut_step_is_not_tried():
    """After a shortcut step there is no guess (its active set is the shortcut's own), so the
    next constrained step goes to OSQP."""
    a, b = steering()
    n = 10
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM)
    mpc.solve(np.zeros(3), np.tile([0.0, 0.0, STEP], (n, 1)))  # saturated: OSQP
    mpc.solve(np.zeros(3), np.tile([0.0, 0.0, 0.01 * STEP], (n, 1)))
    assert mpc.last_status == SHORTCUT_STATUS and not mpc._warm.ready
    mpc.solve(np.zeros(3), np.tile([0.0, 0.0, STEP], (n, 1)))
    assert mpc.last_status == "solved" and mpc.n_warm_active == 0 and mpc.n_osqp == 2


def test_back_off_after_repeated_failures():
    """Saturating on alternate sides makes every guess wrong: after BACKOFF_AFTER failed steps
    the warm path is not tried on the next 1, 2, 4, ... steps; answers stay OSQP's; a certified
    step or reset() ends the back-off."""
    from auv_mj.control import warmstart

    a, b = steering()
    n = 10
    mpc = MPC(a, b, STEER_Q, STEER_R, n, u_min=-LIM, u_max=LIM, shortcut=False)
    ref = np.tile([0.0, 0.0, STEP], (n, 1))
    mpc.solve(np.zeros(3), ref)  # OSQP: the guess is now "saturated up"
    tried = []
    real = mpc._warm._attempt
    mpc._warm._attempt = lambda *args: (tried.append(len(steps)), real(*args))[1]
    steps: list[int] = []
    for k in range(1, 20):
        steps.append(k)
        sign = -1.0 if k % 2 else 1.0
        mpc.solve(np.zeros(3), sign * ref)
        assert mpc.last_status == "solved"
        expected = reference_plan(a, b, STEER_Q, STEER_R, n, np.zeros(3), sign * ref, -LIM, LIM)
        np.testing.assert_allclose(mpc.plan.ravel(), expected, atol=1e-7)
    attempted = sorted(set(tried))
    after, cap = warmstart.BACKOFF_AFTER, warmstart.BACKOFF_MAX
    expect, k, fails = [], 1, 0
    while k < 20:
        expect.append(k)
        fails += 1
        skip = min(2 ** (fails - after), cap) if fails >= after else 0
        k += 1 + skip
    assert attempted == expect and mpc.n_warm_active == 0
    mpc.reset(u_prev=[0.0])
    assert mpc._warm._fails == 0 and mpc._warm._skip == 0
