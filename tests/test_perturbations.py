"""Perturbed plants: seeded sampling, what each family changes, common random numbers, the batched
plant-set evaluation, and the robust-fitness config section."""

from __future__ import annotations

import dataclasses
import math
import textwrap

import numpy as np
import pytest

from auv_mj.closedloop import (
    Controller,
    LoopGains,
    MPCOptions,
    PlantOptions,
    baseline_controller,
    run_episodes,
)
from auv_mj.errors import InputError
from auv_mj.perturbations import (
    DEFAULT_NOISE_STD,
    RobustStatistic,
    evaluate_plant_set,
    fin_saturation,
    linear_sample,
    nominal_sample,
    parse_families,
    parse_family,
    parse_robust_fitness,
    robust_plant_set,
    run_on_plant_set,
    sample_family,
    sample_plants,
)
from auv_mj.scenarios import preset
from auv_mj.vehicle.constants import (
    ADDED_MASS_COEFFICIENTS,
    COEFFICIENTS,
    CONTROL_COEFFICIENTS,
    DAMPING_COEFFICIENTS,
    NPS_AUV_II,
)

MUJOCO = PlantOptions(kind="mujoco", rpm_limit=4500)


def fam(**kw):
    return parse_family(kw)


def short(name: str, duration: float):
    return dataclasses.replace(preset(name), duration=duration)


def _fields_except(params, names):
    return {f.name: getattr(params, f.name) for f in dataclasses.fields(params)
            if f.name not in names}


# ---- sampling -----------------------------------------------------------------------------------
def test_sampling_is_seeded_and_deterministic():
    spec = fam(family="coefficients", spread=0.2, samples=4)
    a = sample_family(spec, MUJOCO, seed=3)
    b = sample_family(spec, MUJOCO, seed=3)
    c = sample_family(spec, MUJOCO, seed=4)
    assert [s.plant.params for s in a] == [s.plant.params for s in b]
    assert [dict(s.values) for s in a] == [dict(s.values) for s in b]
    assert a[0].plant.params != c[0].plant.params
    assert len({s.plant.params.coeff("Yv") for s in a}) == 4  # the samples differ
    # a family's samples depend on its label, seed and index only, not on the rest of the set
    other = fam(family="current", spread=0.3, samples=3)
    alone = sample_plants([other], MUJOCO, 3)
    mixed = sample_plants([spec, other], MUJOCO, 3)
    assert [s.plant.current_ned for s in mixed[4:]] == [s.plant.current_ned for s in alone]
    renamed = sample_family(fam(family="coefficients", spread=0.2, samples=4, name="x"), MUJOCO, 3)
    assert renamed[0].plant.params != a[0].plant.params  # another label, another stream


def test_added_mass_family_changes_only_the_dot_coefficients():
    s = 0.25
    for sample in sample_family(fam(family="coefficients", group="added_mass", spread=s,
                                    samples=5), MUJOCO, 1):
        p = sample.plant.params
        assert _fields_except(p, {"coefficients"}) == _fields_except(MUJOCO.vehicle(),
                                                                      {"coefficients"})
        changed = {k for k in COEFFICIENTS if p.coeff(k) != NPS_AUV_II.coeff(k)}
        assert changed and changed <= set(ADDED_MASS_COEFFICIENTS)
        assert all(k.endswith("dot") for k in changed)
        for k in ADDED_MASS_COEFFICIENTS:
            ratio = p.coeff(k) / NPS_AUV_II.coeff(k)
            assert 1 - s <= ratio <= 1 + s
        assert np.all(np.linalg.eigvalsh(p.mass_matrix() + p.mass_matrix().T) > 0)


def test_damping_and_control_groups():
    dmp = sample_family(fam(family="coefficients", group="damping", spread=0.2, samples=2),
                        MUJOCO, 1)[0].plant.params
    changed = {k for k in COEFFICIENTS if dmp.coeff(k) != NPS_AUV_II.coeff(k)}
    assert changed <= set(DAMPING_COEFFICIENTS) and len(changed) > 10
    assert dmp.cdy != NPS_AUV_II.cdy and dmp.cdz != NPS_AUV_II.cdz  # cross-flow drag is damping
    ctl = sample_family(fam(family="coefficients", group="control", spread=0.2, samples=2,
                            mode="per_group"), MUJOCO, 1)[0]
    p = ctl.plant.params
    changed = {k for k in COEFFICIENTS if p.coeff(k) != NPS_AUV_II.coeff(k)}
    assert changed <= set(CONTROL_COEFFICIENTS) and (p.cdy, p.cdz) == (NPS_AUV_II.cdy,
                                                                     NPS_AUV_II.cdz)
    factor = ctl.values["group_factors"]["control"]
    for k in changed:  # per_group: one factor for the whole group
        assert p.coeff(k) / NPS_AUV_II.coeff(k) == pytest.approx(factor)


def test_current_speeds_lie_within_the_spread_in_random_directions():
    spread = 0.4
    samples = sample_family(fam(family="current", spread=spread, samples=40), MUJOCO, 9)
    c = np.array([s.plant.current_ned for s in samples])
    speed = np.linalg.norm(c, axis=1)
    assert np.all(speed <= spread + 1e-12) and speed.max() > 0.6 * spread
    assert np.all(c[:, 2] == 0.0)  # horizontal
    np.testing.assert_allclose(speed, [s.values["current_speed"] for s in samples])
    directions = np.degrees(np.arctan2(c[:, 1], c[:, 0])) % 360
    assert np.ptp(directions) > 180
    assert all(s.plant.params == MUJOCO.vehicle() for s in samples)  # only the water moves


def test_hydrostatic_cg_servo_delay_speed_and_noise_families():
    base = MUJOCO.vehicle()
    for s in sample_family(fam(family="weight_buoyancy", spread=0.01, samples=6), MUJOCO, 2):
        p = s.plant.params
        assert p.weight == base.weight and abs(p.buoyancy / p.weight - 1) <= 0.01
        assert s.values["buoyancy_minus_weight_N"] == pytest.approx(p.buoyancy - p.weight)
    for s in sample_family(fam(family="cg_offset", spread=0.02, samples=6, axes=["x", "z"]),
                           MUJOCO, 2):
        d = np.subtract(s.plant.params.r_g, base.r_g)
        assert abs(d[0]) <= 0.02 and d[1] == 0 and abs(d[2]) <= 0.02 and d[0] != 0
    taus = [s.plant.params.fin_time_constant
            for s in sample_family(fam(family="fin_servo", spread=3.0, samples=8), MUJOCO, 2)]
    assert all(0.1 <= t <= 0.4 for t in taus) and len(set(taus)) == 8
    delays = [s.plant.input_delay_steps
              for s in sample_family(fam(family="input_delay", spread=3, samples=20), MUJOCO, 2)]
    assert set(delays) <= {1, 2, 3} and len(set(delays)) > 1
    sc = preset("heading")
    for s in sample_family(fam(family="speed", spread=0.2, samples=6), MUJOCO, 2):
        assert 0.8 <= s.speed_factor <= 1.2
        assert s.scenario(sc).speed == pytest.approx(5.0 * s.speed_factor)
        assert s.plant.params == base
    noisy = sample_family(fam(family="sensor_noise", spread=2.0, samples=3), MUJOCO, 2)
    for s in noisy:
        for plane, std in DEFAULT_NOISE_STD.items():
            np.testing.assert_allclose(s.plant.feedback_noise[plane], 2.0 * np.array(std))
    assert len({s.plant.noise_seed for s in noisy}) == 3
    combo = sample_family(fam(family="combined", samples=2, members=[
        {"family": "current", "spread": 0.3}, {"family": "input_delay", "spread": 2},
        {"family": "coefficients", "group": "damping", "spread": 0.1}]), MUJOCO, 2)
    for s in combo:
        assert np.linalg.norm(s.plant.current_ned) <= 0.3 and s.plant.input_delay_steps in (1, 2)
        assert s.plant.params.coeff("Yv") != base.coeff("Yv")
        assert s.plant.params.coeff("Yvdot") == base.coeff("Yvdot")


def test_vehicle_families_need_the_mujoco_plant():
    lin = PlantOptions(kind="linear")
    with pytest.raises(InputError, match="needs the mujoco plant"):
        sample_family(fam(family="coefficients", spread=0.1, samples=1), lin, 0)
    with pytest.raises(InputError, match="needs the mujoco plant"):  # the linear model has no water
        sample_family(fam(family="current", spread=0.1, samples=1), lin, 0)
    # families that only touch the loop work on the linear plant
    (s,) = sample_family(fam(family="input_delay", spread=2, samples=1), lin, 0)
    assert s.plant.kind == "linear" and s.plant.input_delay_steps >= 1


# ---- evaluation ---------------------------------------------------------------------------------
CTRL_B = Controller({"steering": LoopGains((0.1, 0.1, 3.0), (0.3,), 5)})


def _mixed_set():
    families = parse_families([
        {"family": "coefficients", "spread": 0.2, "samples": 2},
        {"family": "current", "spread": 0.5, "samples": 2},
        {"family": "input_delay", "spread": 2, "samples": 1},
        {"family": "sensor_noise", "spread": 1.0, "samples": 1},
        {"family": "speed", "spread": 0.2, "samples": 1},
        {"family": "fin_servo", "spread": 2.0, "samples": 1},
    ])
    return [linear_sample(MUJOCO), nominal_sample(MUJOCO)] + sample_plants(families, MUJOCO, 5)


def test_batched_plant_set_evaluation_equals_per_pair_run_episodes():
    sc = short("heading", 4.0)
    ctrls = [baseline_controller(sc), CTRL_B]
    plants = _mixed_set()
    table = evaluate_plant_set(sc, ctrls, plants, weights="W1")
    fit = run_on_plant_set(sc, ctrls, plants, weights="W1")
    assert fit.shape == (2, len(plants))
    for j, s in enumerate(plants):
        scen = s.scenario(sc)
        mpc = MPCOptions() if s.speed_factor == 1.0 else MPCOptions(model_speed=sc.speed)
        for i, c in enumerate(ctrls):
            plant = s.plant
            if s.speed_factor != 1.0 and plant.params.rpm_for_speed(scen.speed) > 4500:
                plant = dataclasses.replace(plant, rpm_limit=6000.0)
            (single,) = run_episodes(scen, [c], plant=plant, mpc=mpc, weights="W1",
                                     vehicles=None if plant.kind == "linear" else [plant.params])
            ep = table[i][j]
            assert ep.fitness == pytest.approx(single.fitness, rel=1e-9)
            assert fit[i, j] == ep.fitness
            np.testing.assert_allclose(ep.loops["steering"].output,
                                       single.loops["steering"].output, rtol=1e-9, atol=1e-9)
    # the plants really differ: the perturbed fitness values are not all the nominal one
    assert len(set(np.round(fit[1], 9))) > 5


def test_common_random_numbers_across_controllers():
    sc = short("heading", 3.0)
    plants = _mixed_set()
    both = run_on_plant_set(sc, [baseline_controller(sc), CTRL_B], plants, weights="W1")
    alone = run_on_plant_set(sc, [CTRL_B], plants, weights="W1")
    np.testing.assert_allclose(both[1], alone[0], rtol=1e-12)
    twice = run_on_plant_set(sc, [CTRL_B, CTRL_B], plants, weights="W1")
    np.testing.assert_array_equal(twice[0], twice[1])  # same noise, same current, same vehicle


def test_speed_mismatch_keeps_the_nominal_mpc_model():
    sc = short("heading", 3.0)
    (s,) = sample_family(fam(family="speed", spread=0.2, samples=1), MUJOCO, 0)
    (ep,) = evaluate_plant_set(sc, [CTRL_B], [s], weights="W1")[0]
    wrong_model = run_episodes(s.scenario(sc), [CTRL_B], plant=MUJOCO, weights="W1")[0]
    right_model = run_episodes(s.scenario(sc), [CTRL_B], plant=MUJOCO, weights="W1",
                               mpc=MPCOptions(model_speed=sc.speed))[0]
    assert ep.fitness == pytest.approx(right_model.fitness, rel=1e-12)
    assert ep.fitness != pytest.approx(wrong_model.fitness, rel=1e-6)


def test_fin_saturation_fraction():
    sc = short("heading", 3.0)
    ep = run_episodes(sc, [Controller({"steering": LoopGains((0.1, 0.1, 200.0), (0.01,), 5)})],
                      weights="W1")[0]
    frac = fin_saturation(ep, math.radians(20.0))["steering"]
    u = np.abs(ep.loops["steering"].command)
    assert frac == pytest.approx(np.mean(u >= math.radians(20.0) * 0.999))
    assert 0 < frac < 1


# ---- robust fitness -----------------------------------------------------------------------------
def test_robust_statistics():
    row = np.array([3.0, 1.0, 10.0, 4.0, 2.0])
    assert RobustStatistic("mean")(row) == pytest.approx(4.0)
    assert RobustStatistic("median")(row) == 3.0
    assert RobustStatistic("worst")(row) == 10.0
    assert RobustStatistic("percentile", 90.0)(row) == pytest.approx(np.percentile(row, 90))
    assert RobustStatistic("percentile", 75.0)(row) == pytest.approx(4.0)
    assert RobustStatistic("percentile", 100.0)(row) == 10.0


ROBUST = {"statistic": "percentile", "percentile": 80, "seed": 4,
          "families": [{"family": "coefficients", "spread": 0.2, "samples": 2},
                       {"family": "current", "spread": 0.3, "samples": 1}]}


def test_parse_robust_fitness_fills_defaults_and_round_trips():
    cfg = parse_robust_fitness(ROBUST)
    assert cfg["include_nominal"] is True and cfg["percentile"] == 80.0
    assert cfg["families"][0] == {"name": "coefficients", "family": "coefficients", "samples": 2,
                                  "spread": 0.2, "group": "all", "mode": "per_coefficient",
                                  "crossflow": True}
    assert parse_robust_fitness(cfg) == cfg
    plants, reduce = robust_plant_set(cfg, MUJOCO)
    assert [p.condition for p in plants] == ["nominal", "coefficients", "coefficients", "current"]
    assert reduce == RobustStatistic("percentile", 80.0)
    again, _ = robust_plant_set(cfg, MUJOCO)
    assert [p.plant for p in again] == [p.plant for p in plants]
    no_nom, _ = robust_plant_set({**ROBUST, "include_nominal": False}, MUJOCO)
    assert len(no_nom) == 3
    assert parse_robust_fitness({"families": ROBUST["families"]})["statistic"] == "mean"


@pytest.mark.parametrize("bad, message", [
    ({**ROBUST, "families": [{"family": "tides", "spread": 1, "samples": 1}]},
     "unknown perturbation family 'tides'"),
    ({**ROBUST, "families": [{"family": "current", "spread": -0.1, "samples": 1}]},
     r"families\[0\].spread: must be >= 0"),
    ({**ROBUST, "families": [{"family": "coefficients", "spread": 1.5, "samples": 1}]},
     "spread below 1"),
    ({**ROBUST, "families": [{"family": "current", "spread": 0.1, "samples": 0}]},
     r"families\[0\].samples"),
    ({**ROBUST, "families": [{"family": "input_delay", "spread": 1.5, "samples": 1}]},
     "integer"),
    ({**ROBUST, "families": [{"family": "current", "spread": 0.1, "samples": 1, "gust": 1}]},
     "unknown key"),
    ({"statistic": "percentile", "families": ROBUST["families"]}, "give the percentile"),
    ({**ROBUST, "percentile": 120}, r"\[0, 100\]"),
    ({**ROBUST, "statistic": "mean"}, "only with 'statistic: percentile'"),
    ({**ROBUST, "statistic": "cvar"}, "unknown value 'cvar'"),
    ({**ROBUST, "families": []}, "non-empty list"),
    ({"statistic": "mean"}, "missing key 'families'"),
    ({**ROBUST, "shots": 3}, "unknown key"),
    ({**ROBUST, "families": [{"family": "current", "spread": 0.1, "samples": 1},
                             {"family": "current", "spread": 0.2, "samples": 1}]},
     "duplicate family label"),
])
def test_robust_config_errors(bad, message):
    with pytest.raises(InputError, match=message):
        parse_robust_fitness(bad)


def test_experiment_config_robust_section_and_tuning_problem(tmp_path):
    from auv_mj.experiment.config import load_config
    from auv_mj.experiment.problem import TuningProblem

    path = tmp_path / "r.yaml"
    path.write_text(textwrap.dedent("""\
        name: r
        scenario: {preset: heading, duration: 3}
        plant: {kind: mujoco, rpm_limit: 4500}
        weights: W1
        search: {coords: log}
        algorithms: [ibka]
        budget: {pop_size: 4, iterations: 1}
        runs: 1
        seed: 1
        robust:
          statistic: worst
          families:
            - {family: current, spread: 0.5, samples: 2}
            - {family: coefficients, group: control, spread: 0.2, samples: 1}
        """))
    (cfg,) = load_config(path)
    problem = TuningProblem.from_config(cfg)
    assert len(problem.plant_set) == 4
    xs = [[0.1, 0.1, 3.0, 0.3, 5], [0.1, 0.1, 100.0, 0.5, 10]]
    fit = problem.evaluate(xs)
    table = run_on_plant_set(cfg.scenario, [problem.controller(x) for x in xs], problem.plant_set,
                             mpc=cfg.mpc, weights=cfg.weights)
    assert fit == pytest.approx(table.max(axis=1).tolist(), rel=1e-12)
    assert problem.n_episodes == table.size
    bad = path.read_text().replace("spread: 0.5", "spread: -0.5")
    path.write_text(bad)
    with pytest.raises(InputError, match=r"r.yaml:\d+: robust: families\[0\].spread: must be >= 0"):
        load_config(path)
