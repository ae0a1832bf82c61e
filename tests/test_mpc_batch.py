"""Tests of the batched, compiled MPC step (auv_mj.control.batch) and of the closed loop on it.

The reference is today's per-controller path, kept callable: ``MPC.solve`` (shortcut, active-set
warm path, OSQP + refinement) and ``run_episodes(..., mpc=MPCOptions().per_controller())``.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_mj.bench.common import sample_population
from auv_mj.closedloop import adapters
from auv_mj.closedloop import baseline_controller, run_episodes
from auv_mj.closedloop.episode import build_mpc, mpc_model
from auv_mj.closedloop.options import MPCOptions, PlantOptions
from auv_mj.control import MPC
from auv_mj.control.batch import MPCBatch
from auv_mj.scenarios import PLANES, preset

OLD = MPCOptions().per_controller()
NEW = MPCOptions()
LINEAR = PlantOptions(kind="linear", rpm_limit=4500.0)
MUJOCO = PlantOptions(kind="mujoco", rpm_limit=4500.0)


def controllers(scenario, n=4, seed=1):
    return [baseline_controller(scenario)] + sample_population(scenario, n - 1, seed=seed)


def replay_problems(scenario, ctrl, plane):
    """Measured states (K, nx) of a closed loop on the old path, and the reference table."""
    res = run_episodes(scenario, [ctrl], plant=LINEAR, mpc=OLD)[0]
    t_ref = np.arange(scenario.n_steps + 40) * scenario.ts
    return res.loops[plane].states, scenario.loop(plane).reference_states(t_ref)


@pytest.mark.parametrize("name", ["heading", "depth", "depth_design"])
def test_plans_equal_the_per_controller_path_step_by_step(name):
    """Same problems, step by step: the batch's plans and inputs equal MPC.solve's to 1e-8."""
    scenario = preset(name)
    plane = scenario.planes[0]
    ctrls = controllers(scenario, 5)
    model = mpc_model(plane, scenario.speed, "analytic", scenario.ts)
    old = [build_mpc(model, c.gains[plane], OLD, plane) for c in ctrls]
    batch = MPCBatch([build_mpc(model, c.gains[plane], NEW, plane) for c in ctrls])
    states, ref = replay_problems(scenario, ctrls[1], plane)
    ref = np.ascontiguousarray(ref)
    for m in old:
        m.reset(u_prev=np.zeros(1))
    batch.reset(np.zeros(1))
    active = np.ones(len(ctrls), bool)
    worst = 0.0
    for k, x in enumerate(states):
        xm = np.repeat(x[None], len(ctrls), axis=0)
        u_new = batch.step(k, xm, ref, active)
        for i, m in enumerate(old):
            u_old = m.solve(x, ref[k + 1:k + 1 + m.horizon])
            plan_old, plan_new = m.plan, batch.plan(i)
            scale = 1.0 + np.abs(plan_old).max()
            worst = max(worst, np.abs(plan_new - plan_old).max() / scale)
            np.testing.assert_allclose(u_new[i], u_old, rtol=0, atol=1e-8 * scale)
    assert worst < 1e-8
    batch.flush()
    for m in batch.mpcs:
        assert m.n_solves == len(states)
        assert m.n_shortcut + m.n_warm_active + m.n_osqp + m.n_fallbacks == m.n_solves


def assert_same_results(old, new, rtol=1e-9):
    for a, b in zip(old, new, strict=True):
        assert a.diverged == b.diverged and a.reason == b.reason
        assert a.mpc_solves == b.mpc_solves and a.mpc_fallbacks == b.mpc_fallbacks
        assert math.isclose(a.fitness, b.fitness, rel_tol=rtol, abs_tol=1e-12)
        for plane, la in a.loops.items():
            lb = b.loops[plane]
            for key, va in la.metrics.as_dict().items():
                vb = lb.metrics.as_dict()[key]
                assert math.isclose(va, vb, rel_tol=rtol, abs_tol=1e-12), (plane, key, va, vb)


@pytest.mark.parametrize("name", ["heading", "depth", "heading_design", "depth_design"])
def test_linear_plant_metrics_equal_the_per_controller_path(name):
    scenario = preset(name)
    ctrls = controllers(scenario, 6)
    assert_same_results(run_episodes(scenario, ctrls, plant=LINEAR, mpc=OLD),
                        run_episodes(scenario, ctrls, plant=LINEAR, mpc=NEW))


@pytest.mark.parametrize("name", ["heading", "depth", "heading_design", "depth_design"])
def test_mujoco_plant_metrics_equal_the_per_controller_path(name):
    scenario = preset(name)
    ctrls = controllers(scenario, 4)
    assert_same_results(run_episodes(scenario, ctrls, plant=MUJOCO, mpc=OLD),
                        run_episodes(scenario, ctrls, plant=MUJOCO, mpc=NEW))


def test_controllers_outside_the_box_case_take_their_own_path_exactly():
    """Rate or state bounds: not a box QP; those controllers are solved by MPC.solve (identical
    results), the box ones by the compiled step, in the same batch."""
    scenario = preset("depth")
    model = mpc_model("diving", scenario.speed, "analytic", scenario.ts)
    a, b = model.Ad, model.Bd
    lim = math.radians(20.0)
    q, r = [1.0, 1.0, 1.0, 10.0], [0.1]
    kinds = [dict(), dict(du_max=math.radians(3.0)),
             dict(x_min=[-np.inf, -0.2, -np.inf, -np.inf], x_max=[np.inf, 0.2, np.inf, np.inf]),
             dict(), dict(du_max=math.radians(3.0))]
    batch = MPCBatch([MPC(a, b, q, r, 10, u_min=-lim, u_max=lim, **kw) for kw in kinds])
    ref_mpcs = [MPC(a, b, q, r, 10, u_min=-lim, u_max=lim, **kw) for kw in kinds]
    assert batch.compiled.tolist() == [True, False, False, True, False]
    t_ref = np.arange(200) * scenario.ts
    ref = np.ascontiguousarray(scenario.loop("diving").reference_states(t_ref))
    batch.reset(np.zeros(1))
    for m in ref_mpcs:
        m.reset(u_prev=np.zeros(1))
    rng = np.random.default_rng(0)
    x = np.array([0.0, 0.0, 0.0, 20.0])
    active = np.ones(5, bool)
    for k in range(150):
        xm = np.repeat(x[None], 5, axis=0) + 0.01 * rng.standard_normal((5, 4))
        u_new = batch.step(k, xm, ref, active)
        for i, m in enumerate(ref_mpcs):
            u_old = m.solve(xm[i], ref[k + 1:k + 11])
            if batch.compiled[i]:
                np.testing.assert_allclose(u_new[i], u_old, atol=1e-9)
            else:
                np.testing.assert_array_equal(u_new[i], u_old)
        x = a @ x + b[:, 0] * u_new[0, 0]


def test_non_finite_state_applies_the_controllers_safe_input():
    scenario = preset("depth")
    model = mpc_model("diving", scenario.speed, "analytic", scenario.ts)
    lim = math.radians(20.0)
    make = lambda: MPC(model.Ad, model.Bd, [1, 1, 1, 10], [0.1], 10, u_min=-lim, u_max=lim)  # noqa: E731
    batch, ref_mpc = MPCBatch([make(), make()]), make()
    ref = np.ascontiguousarray(scenario.loop("diving").reference_states(np.arange(60) * 0.1))
    batch.reset(np.zeros(1))
    ref_mpc.reset(u_prev=np.zeros(1))
    x = np.array([0.0, 0.0, 0.0, 20.0])
    active = np.ones(2, bool)
    for k in range(20):
        xs = np.array([x, x])
        if k >= 10:
            xs[0, 2] = np.nan  # controller 0 loses its measurement
        u = batch.step(k, xs, ref, active)
        u_ref = ref_mpc.solve(xs[0], ref[k + 1:k + 11])
        np.testing.assert_allclose(u[0], u_ref, atol=1e-9)
        assert np.isfinite(u).all()
        x = model.Ad @ x + model.Bd[:, 0] * u[1, 0]
    batch.flush()
    m0 = batch.mpcs[0]
    assert m0.n_fallbacks == ref_mpc.n_fallbacks == 10
    assert m0.n_solves == 20
    inactive = np.array([False, True])
    assert batch.step(20, np.array([x, x]), ref, inactive)[0, 0] == 0.0


def test_planes_of_the_batch_must_match():
    scenario = preset("combined")
    ms = [build_mpc(mpc_model(p, scenario.speed, "analytic", scenario.ts),
                    baseline_controller(scenario).gains[p], NEW, p) for p in scenario.planes]
    assert {len(PLANES[p].states) for p in scenario.planes} == {3, 4}
    with pytest.raises(ValueError, match="same nx"):
        MPCBatch(ms)


def test_linear_rollout_exits_agree_with_the_per_controller_path(monkeypatch):
    """The compiled linear rollout hands samples back to Python: rate-bounded controllers (every
    sample), an input delay, a run stopped by the health check (bound lowered here)."""
    scenario = preset("heading")
    ctrls = controllers(scenario, 3)
    rate = MPCOptions(du_max_rad=math.radians(1.0))
    old = run_episodes(scenario, ctrls, plant=LINEAR, mpc=rate.per_controller())
    new = run_episodes(scenario, ctrls, plant=LINEAR, mpc=rate)
    assert_same_results(old, new, rtol=0.0)
    delayed = dataclasses.replace(LINEAR, input_delay_steps=3)
    assert_same_results(run_episodes(scenario, ctrls, plant=delayed, mpc=OLD),
                        run_episodes(scenario, ctrls, plant=delayed, mpc=NEW))
    original = adapters.LinearAdapter.__init__

    def low_bound(self, *args, **kwargs):
        original(self, *args, **kwargs)
        self.bound = 0.15  # psi (rad) passes it on the way to 10 deg

    monkeypatch.setattr(adapters.LinearAdapter, "__init__", low_bound)
    old = run_episodes(scenario, ctrls, plant=LINEAR, mpc=OLD)
    new = run_episodes(scenario, ctrls, plant=LINEAR, mpc=NEW)
    assert [r.diverged for r in old] == [r.diverged for r in new]
    assert any(r.diverged and len(r.t) < scenario.n_steps for r in new)
    assert [len(r.t) for r in old] == [len(r.t) for r in new]
    assert_same_results(old, new)
