"""Tests of auv_mj.metrics: hand-computed cases, the paper's tables, weight parsing."""

from __future__ import annotations

import math

import numpy as np
import pytest

from auv_mj.metrics import (
    METRIC_NAMES,
    WEIGHTS,
    Metrics,
    Weights,
    compute_metrics,
    fitness,
    iae,
    iavu,
    itae,
    overshoot,
    parse_weights,
)

TS = 0.1


# ---------------------------------------------------------------------------- hand-computed
def test_iae_itae_hand_computed():
    e = np.array([1.0, -2.0, 0.5, 0.0])
    t = TS * np.arange(4)  # 0, 0.1, 0.2, 0.3
    assert iae(e, TS) == pytest.approx((1 + 2 + 0.5) * 0.1)
    assert itae(e, t, TS) == pytest.approx((0 * 1 + 0.1 * 2 + 0.2 * 0.5 + 0.3 * 0) * 0.1)


def test_iavu_hand_computed():
    assert iavu([0.0, 2.0, 1.0, 1.0, -3.0]) == pytest.approx(2 + 1 + 0 + 4)
    assert iavu([5.0]) == 0.0
    two = np.array([[0.0, 0.0], [1.0, -1.0], [1.0, 1.0]])
    assert iavu(two) == pytest.approx(1 + 1 + 0 + 2)


def test_overshoot_positive_and_negative_steps():
    assert overshoot([0.0, 5.0, 10.5, 10.0], 10.0) == pytest.approx(5.0)
    assert overshoot([0.0, 5.0, 9.9, 10.0], 10.0) == 0.0
    # negative step from 0 to -10: undershoot below -10 is the overshoot, relative to |y_ss|
    assert overshoot([0.0, -8.0, -11.0, -10.0], -10.0) == pytest.approx(10.0)
    assert overshoot([0.0, 1.0, -9.0], -10.0) == 0.0  # going the wrong way is not overshoot
    # step down from 30 m to 20 m: relative to |y_ss| = 20 (the paper's normalisation)
    assert overshoot([30.0, 22.0, 19.0, 20.0], 20.0) == pytest.approx(5.0)
    # step to zero: normalised by the step amplitude
    assert overshoot([4.0, 1.0, -0.2, 0.0], 0.0) == pytest.approx(5.0)
    with pytest.raises(ValueError, match="zero amplitude"):
        overshoot([0.0, 0.1], 0.0)


def test_compute_metrics_step_scenario():
    y_ref = np.full(5, 10.0)
    y = np.array([0.0, 6.0, 10.4, 10.2, 10.0])
    u = np.array([20.0, 5.0, -2.0, 0.0, 0.0])
    m = compute_metrics(None, y_ref, y, u, TS, step=True)
    e = np.abs(y_ref - y)
    assert m.ov == pytest.approx(4.0)
    assert m.iae == pytest.approx(e.sum() * TS)
    assert m.itae == pytest.approx((TS * np.arange(5) * e).sum() * TS)
    assert m.iavu == pytest.approx(15 + 7 + 2)
    assert list(m.as_dict()) == list(METRIC_NAMES)
    # explicit times and y_ss
    m2 = compute_metrics(TS * np.arange(5), y_ref, y, u, TS, step=True, y_ss=10.2)
    assert m2.ov == pytest.approx(0.2 / 10.2 * 100)
    assert m2.itae == pytest.approx(m.itae)


def test_compute_metrics_tracking_scenario_has_no_overshoot():
    t = TS * np.arange(50)
    y_ref = 20 + 10 * np.sin(0.16 * np.pi * t)
    y = y_ref + 3.0  # far above the reference: still OV = 0 for tracking
    m = compute_metrics(t, y_ref, y, np.zeros(50), TS, step=False)
    assert m.ov == 0.0
    assert m.iae == pytest.approx(3.0 * 50 * TS)
    assert m.iavu == 0.0


def test_non_finite_samples_give_inf_not_nan():
    y_ref = np.full(4, 10.0)
    y = np.array([0.0, 5.0, np.nan, 9.0])
    u = np.array([0.0, 1.0, np.inf, 0.0])
    m = compute_metrics(None, y_ref, y, u, TS, step=True)
    assert m.ov == math.inf and m.iae == math.inf and m.itae == math.inf and m.iavu == math.inf
    assert fitness(m, "W1") == math.inf
    tracking = compute_metrics(None, y_ref, y, np.zeros(4), TS, step=False)
    assert tracking.ov == 0.0 and tracking.iavu == 0.0 and tracking.iae == math.inf
    # a zero weight ignores its metric: no 0 * inf = NaN
    assert fitness(Metrics(math.inf, 1.0, 1.0, 1.0), "W3") == pytest.approx(111.0)
    assert fitness({"OV": 0.0, "IAE": math.nan, "ITAE": 1.0, "IAVU": 1.0}, "W3") == math.inf


def test_compute_metrics_shape_errors():
    with pytest.raises(ValueError, match="y_ref must have 3 samples"):
        compute_metrics(None, np.zeros(2), np.zeros(3), np.zeros(3), TS, step=False)
    with pytest.raises(ValueError, match="u must have shape"):
        compute_metrics(None, np.zeros(3), np.zeros(3), np.zeros(4), TS, step=False)
    with pytest.raises(ValueError, match="ts must be"):
        compute_metrics(None, np.zeros(3), np.zeros(3), np.zeros(3), 0.0, step=False)
    with pytest.raises(ValueError, match="t must have 3 samples"):
        compute_metrics(np.zeros(2), np.zeros(3), np.zeros(3), np.zeros(3), TS, step=False)


# ---------------------------------------------------------------------------- the paper's tables
# (weights, fitness, OV %, IAE, ITAE, IAVU): Tables 3-10 of the paper (protocol section 10).
PAPER_ROWS = {
    "W1 IBKA": ("W1", 306.400, 1.7e-3, 14.717, 140.870, 14.497),
    "W1 non-optimised": ("W1", 352.699, 3.13, 15.652, 172.288, 14.761),
    "W2 IBKA": ("W2", 308.152, 6.7e-2, 14.668, 143.862, 14.704),
    "W2 BKA": ("W2", 313.993, 4.8e-2, 15.047, 164.673, 14.701),
    "W2 non-optimised": ("W2", 324.494, 3.13, 15.652, 172.288, 14.761),
    "W3 IBKA": ("W3", 383.85, 0.0, 1.098, 18.049, 25.772),
    "W3 BKA": ("W3", 392.29, 0.0, 1.142, 20.316, 25.774),
    "W3 non-optimised": ("W3", 1946.89, 0.0, 13.492, 345.682, 25.907),
    "W3 WOA": ("W3", 395.66, 0.0, 1.166, 20.663, 25.835),
    "W3 PSO": ("W3", 397.11, 0.0, 1.179, 20.780, 25.846),
    "W3 GA": ("W3", 399.93, 0.0, 1.202, 20.238, 25.882),
    "W3 GWO": ("W3", 397.63, 0.0, 1.185, 20.737, 25.841),
}


@pytest.mark.parametrize("row", list(PAPER_ROWS))
def test_paper_rows_satisfy_the_fitness_definition(row):
    weights, reported, *values = PAPER_ROWS[row]
    metrics = Metrics(*values)
    assert fitness(metrics, weights) == pytest.approx(reported, rel=5e-3)
    assert fitness(metrics.as_dict(), WEIGHTS[weights]) == fitness(metrics, weights)


def test_paper_bka_w1_row_is_inconsistent_in_the_paper():
    """Table 3/5, BKA with W1: 309.649 reported, but the printed metrics give 319.48 (+3.2%).

    With IAVU = 14.524 instead of the printed 15.524 (a one-digit slip) it fits to 0.06%.
    """
    printed = Metrics(3.2e-3, 14.887, 153.425, 15.524)
    assert fitness(printed, "W1") == pytest.approx(319.48, abs=0.01)
    assert fitness(printed, "W1") != pytest.approx(309.649, rel=5e-3)
    assert fitness(Metrics(3.2e-3, 14.887, 153.425, 14.524), "W1") == pytest.approx(
        309.649, rel=1e-3
    )


# ---------------------------------------------------------------------------- weights
def test_named_and_literal_weights():
    assert WEIGHTS["W1"].as_tuple() == (10, 10, 0.1, 10)
    assert WEIGHTS["W2"].as_tuple() == (1, 10, 0.1, 10)
    assert WEIGHTS["W3"].as_tuple() == (0, 100, 1, 10)
    assert parse_weights("w2") is WEIGHTS["W2"]
    assert parse_weights(" W3 ") is WEIGHTS["W3"]
    assert parse_weights("1, 2,3 ,4").as_tuple() == (1, 2, 3, 4)
    assert parse_weights([0, 0, 0, 1e-3]) == Weights(0, 0, 0, 1e-3)
    assert parse_weights(WEIGHTS["W1"]) is WEIGHTS["W1"]
    assert fitness(Metrics(1, 2, 3, 4), "1,1,1,1") == pytest.approx(10)


@pytest.mark.parametrize(
    ("spec", "message"),
    [
        ("W4", "unknown weights"),
        ("1,2,3", "expected 4 values"),
        ("1,2,3,4,5", "expected 4 values"),
        ([1, 2], "expected 4 values"),
        ("1,2,x,4", "not a number"),
        ("1,-2,3,4", ">= 0"),
        ("1,2,nan,4", "finite"),
        ([1, 2, math.inf, 4], "finite"),
        ("0,0,0,0", "all be zero"),
        (None, "expected 4 numbers"),
    ],
)
def test_parse_weights_errors(spec, message):
    with pytest.raises(ValueError, match=message):
        parse_weights(spec)


def test_fitness_mapping_needs_all_metrics():
    with pytest.raises(ValueError, match="lacks"):
        fitness({"OV": 1.0, "IAE": 1.0}, "W1")


@pytest.mark.parametrize("weights,step,y_ss", [("W1", True, 10.0), ("W3", False, None),
                                               ("1,2,3,4", True, -5.0), ("W2", True, 0.0)])
def test_running_fitness_adds_up_to_the_fitness(weights, step, y_ss):
    """The per-sample contributions of n runs sum to each run's fitness of compute_metrics."""
    from auv_mj.metrics import RunningFitness

    rng = np.random.default_rng(3)
    n, k, ts = 4, 200, 0.1
    t = np.arange(k) * ts
    ref = np.where(t > 0.5, 10.0, 0.0)[:, None] * np.ones(n) if step else np.sin(t)[:, None] * np.ones(n)
    y = np.cumsum(rng.normal(0.0, 0.3, (k, n)), axis=0) + (ref if y_ss != 0.0 else 1.0)
    u = rng.normal(0.0, 5.0, (k, n))
    run = RunningFitness(weights, ts, n, step=step, y_ss=y_ss)
    total = sum(run.update(t[j], ref[j], y[j], u[j]) for j in range(k))
    for i in range(n):
        m = compute_metrics(t, ref[:, i], y[:, i], u[:, i], ts, step=step, y_ss=y_ss)
        assert total[i] == pytest.approx(fitness(m, weights), rel=1e-12)
