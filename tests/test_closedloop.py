"""Closed-loop episodes on the linear and the MuJoCo plant."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_mj.closedloop import (
    Controller, LoopGains, MPCOptions, PlantOptions, baseline_controller, run_episode, run_episodes,
)
from auv_mj.closedloop.episode import mpc_model
from auv_mj.errors import InputError
from auv_mj.metrics import WEIGHTS, compute_metrics, fitness
from auv_mj.scenarios import preset

MUJOCO_5 = PlantOptions(kind="mujoco", rpm_limit=4500.0)


def short(name: str, duration: float = 10.0):
    return dataclasses.replace(preset(name), duration=duration)


def test_linear_plant_is_the_discrete_model_exactly():
    sc = short("heading")
    ep = run_episode(sc)
    lp = ep.loops["steering"]
    model = mpc_model("steering", sc.speed, "analytic", sc.ts)
    x = np.zeros(3)
    for k in range(len(ep.t)):
        np.testing.assert_allclose(lp.states[k], x, atol=1e-12)
        x = model.Ad @ x + model.Bd[:, 0] * lp.applied[k]
    # and every command is the first move of the MPC's QP on the recorded state, solved here
    # independently (bounded least squares, not the package's MPC or OSQP)
    g = ep.controller.gains["steering"]
    ref = sc.loop("steering").reference_states(np.arange(len(ep.t) + g.horizon + 1) * sc.ts)
    for k in range(len(ep.t)):
        u = independent_first_move(model.Ad, model.Bd, np.asarray(g.q), np.asarray(g.r),
                                   g.horizon, lp.states[k], ref[k + 1:k + 1 + g.horizon],
                                   math.radians(20))
        assert u[0] == pytest.approx(lp.command[k], abs=1e-5)


def independent_first_move(a, b, q, r, n, x0, ref, limit):
    """First input of min sum_{j=1..n} |x_j - ref_j|^2_Q + |u_{j-1}|^2_R subject to
    |u| <= limit, x_{j+1} = a x_j + b u_j: the condensed problem built by simulating the model,
    as a bounded linear least-squares problem (scipy.optimize.lsq_linear, BVLS)."""
    from scipy.optimize import lsq_linear

    nx, nu = b.shape
    free, x = np.empty((n, nx)), np.asarray(x0, dtype=float)
    for j in range(n):
        x = a @ x
        free[j] = x
    gmat = np.zeros((n * nx, n * nu))
    for i in range(n):
        xs = b.copy()
        for j in range(i, n):
            gmat[j * nx:(j + 1) * nx, i * nu:(i + 1) * nu] = xs
            xs = a @ xs
    sw, sr = np.sqrt(np.tile(q, n)), np.sqrt(np.tile(r, n))
    lhs = np.vstack([sw[:, None] * gmat, np.diag(sr)])
    rhs = np.concatenate([sw * (np.asarray(ref, dtype=float).ravel() - free.ravel()),
                          np.zeros(n * nu)])
    sol = lsq_linear(lhs, rhs, bounds=(-limit, limit), method="bvls", tol=1e-12)
    return sol.x[:nu]


def test_metrics_and_fitness_from_the_traces():
    sc = short("heading")
    ep = run_episode(sc)
    lp = ep.loops["steering"]
    np.testing.assert_allclose(lp.output, np.degrees(lp.states[:, 2]))
    np.testing.assert_allclose(lp.reference, 10.0)
    m = compute_metrics(ep.t, lp.reference, lp.output, np.degrees(lp.command), sc.ts, step=True)
    assert m == lp.metrics
    e = np.abs(lp.reference - lp.output)
    assert lp.metrics.iae == pytest.approx(e.sum() * 0.1)
    assert lp.metrics.itae == pytest.approx((ep.t * e).sum() * 0.1)
    assert lp.metrics.iavu == pytest.approx(np.abs(np.diff(np.degrees(lp.command))).sum())
    assert lp.metrics.ov == pytest.approx(max(0.0, lp.output.max() - 10.0) / 10.0 * 100)
    assert ep.fitness == pytest.approx(fitness(m, WEIGHTS["W1"]))
    assert not ep.diverged and ep.mpc_fallbacks == 0 and ep.mpc_solves == sc.n_steps


@pytest.mark.parametrize("name", ["heading", "depth_feasible", "heading_design", "depth_design"])
@pytest.mark.parametrize("kind", ["linear", "mujoco"])
def test_baselines_run_on_both_plants_at_both_speeds(name, kind):
    sc = short(name, 8.0)
    ep = run_episode(sc, plant=dataclasses.replace(MUJOCO_5, kind=kind))
    assert not ep.diverged, ep.reason
    assert len(ep.t) == sc.n_steps
    lp = next(iter(ep.loops.values()))
    assert np.all(np.abs(lp.command) <= math.radians(20) + 1e-12)
    assert np.isfinite(ep.fitness)
    if kind == "mujoco":
        assert ep.pose.shape == (sc.n_steps, 6)
        # the propeller holds the scenario's surge speed in straight flight
        assert abs(ep.actuators[0, 4] - 1.2566e-3 ** -1 * sc.speed) / (sc.speed / 1.2566e-3) < 0.01


def test_mujoco_plant_tracks_heading_like_the_linear_model():
    sc = preset("heading_design")
    lin = run_episode(sc)
    nl = run_episode(sc, plant=PlantOptions(kind="mujoco"))
    out_l, out_n = lin.loops["steering"].output, nl.loops["steering"].output
    assert abs(out_n[-1] - 10.0) < 0.2 and abs(out_l[-1] - 10.0) < 0.2
    assert np.abs(out_n - out_l).max() < 3.0  # deg: the same response, up to the mismatch


def test_combined_scenario_controls_both_planes():
    sc = short("combined", 15.0)
    ep = run_episode(sc, plant=MUJOCO_5)
    assert set(ep.loops) == {"steering", "diving"}
    assert ep.fitness == pytest.approx(sum(lp.fitness for lp in ep.loops.values()))
    assert abs(ep.loops["steering"].output[-1] - 10.0) < 1.0
    assert abs(ep.loops["diving"].output[-1] - 25.0) < 1.0
    assert ep.summary()["metrics"].keys() == {"steering", "diving"}


def test_population_equals_individual_episodes():
    sc = short("depth_design", 10.0)
    ctrls = [baseline_controller(sc),
             Controller({"diving": LoopGains((2.0, 0.5, 3.0, 50.0), (0.2,), 4)}),
             Controller({"diving": LoopGains((0.1, 0.1, 0.1, 200.0), (0.01,), 25)})]
    for kind in ("linear", "mujoco"):
        plant = PlantOptions(kind=kind)
        batch = run_episodes(sc, ctrls, plant=plant)
        for c, b in zip(ctrls, batch):
            single = run_episode(sc, c, plant=plant)
            assert single.fitness == pytest.approx(b.fitness, rel=1e-9)
            np.testing.assert_allclose(single.loops["diving"].output, b.loops["diving"].output,
                                       atol=1e-9)


def test_episodes_are_deterministic():
    sc = short("heading", 5.0)
    a = run_episode(sc, plant=MUJOCO_5)
    b = run_episode(sc, plant=MUJOCO_5)
    assert a.fitness == b.fitness
    np.testing.assert_array_equal(a.pose, b.pose)


def test_divergence_is_a_result_with_a_finite_penalty():
    sc = short("depth", 20.0)
    plant = dataclasses.replace(MUJOCO_5, max_pitch_deg=10.0)
    ok, bad = run_episodes(sc, [Controller({"diving": LoopGains((1, 1, 1, 1e-2), (1.0,), 5)}),
                                baseline_controller(sc)], plant=plant)
    assert bad.diverged and "pitch" in bad.reason
    assert bad.diverged_at < sc.duration and len(bad.t) < sc.n_steps
    assert math.isfinite(bad.fitness) and bad.fitness >= plant.divergence_penalty
    assert not ok.diverged  # its neighbour in the batch went on
    assert len(ok.t) == sc.n_steps


def test_perturbation_hooks():
    sc = short("heading", 5.0)
    delayed = run_episode(sc, plant=PlantOptions(input_delay_steps=3))
    lp = delayed.loops["steering"]
    np.testing.assert_allclose(lp.applied[3:], lp.command[:-3])
    assert np.all(lp.applied[:3] == 0)
    noisy = run_episode(sc, plant=PlantOptions(feedback_noise={"steering": [0.0, 0.0, 0.01]}))
    clean = run_episode(sc)
    assert noisy.fitness != clean.fitness
    again = run_episode(sc, plant=PlantOptions(feedback_noise={"steering": [0.0, 0.0, 0.01]}))
    assert again.fitness == noisy.fitness  # seeded
    slow = run_episode(sc, mpc=MPCOptions(model_speed=4.0))
    assert slow.fitness != clean.fitness


def test_bad_options_are_input_errors():
    sc = short("heading", 5.0)
    with pytest.raises(InputError, match="rpm"):
        run_episode(sc, plant=PlantOptions(kind="mujoco"))  # 5 m/s needs more than 1500 rpm
    with pytest.raises(InputError, match="plant"):
        PlantOptions(kind="ode")
    with pytest.raises(InputError, match="no gains"):
        run_episode(sc, Controller({"diving": LoopGains((1, 1, 1, 1), (1,), 2)}))
