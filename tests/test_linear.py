"""Linear models: analytic against the reference check values, numeric against analytic, ZOH."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.integrate import solve_ivp

from auv_mj.linear import linear_model

A_STEER = np.array([[-0.275924, -0.627704, 0], [-0.055881, -0.581454, 0], [0, 1, 0]])
B_STEER = np.array([[0.127004], [-0.155972], [0]])
A_DIVE = np.array([[-0.367112, -0.288749, 0.007586, 0], [0.299130, -0.989458, -0.065536, 0],
                   [0, 1, 0, 0], [1, 0, -1.8288, 0]])
B_DIVE = np.array([[-0.124540], [-0.202312], [0], [0]])
CHECK = {"steering": (A_STEER, B_STEER), "diving": (A_DIVE, B_DIVE)}


def _assert_rel(actual, expected, rtol):
    nz = expected != 0
    np.testing.assert_allclose(actual[nz], expected[nz], rtol=rtol)
    np.testing.assert_allclose(actual[~nz], 0.0, atol=1e-12)


@pytest.mark.parametrize("plane", ["steering", "diving"])
def test_analytic_matches_check_values(plane):
    model = linear_model(plane, 1.8288)
    a, b = CHECK[plane]
    # the check values are printed to 6 digits: relative 1e-4 holds except for rounding of tiny ones
    _assert_rel(model.A, a, 1e-4)
    _assert_rel(model.B, b, 1e-4)


@pytest.mark.parametrize("plane", ["steering", "diving"])
@pytest.mark.parametrize("speed", [1.8288, 5.0])
def test_numeric_matches_analytic_within_2_percent(plane, speed):
    analytic = linear_model(plane, speed)
    numeric = linear_model(plane, speed, method="numeric")
    big = np.abs(analytic.A) > 1e-3
    np.testing.assert_allclose(numeric.A[big], analytic.A[big], rtol=0.02)
    np.testing.assert_allclose(numeric.A[~big], analytic.A[~big], atol=2e-3)
    np.testing.assert_allclose(numeric.B, analytic.B, rtol=0.02, atol=1e-9)


def test_speed_scaling():
    lo, hi = linear_model("diving", 1.0), linear_model("diving", 2.0)
    np.testing.assert_allclose(hi.A[:2, :2], 2 * lo.A[:2, :2])
    np.testing.assert_allclose(hi.A[:2, 2], lo.A[:2, 2])  # the theta column does not scale
    np.testing.assert_allclose(hi.B, 4 * lo.B)
    assert hi.A[3, 2] == -2.0


@pytest.mark.parametrize("plane", ["steering", "diving"])
def test_zoh_discretisation_matches_integration(plane):
    model = linear_model(plane, 5.0, ts=0.1)
    rng = np.random.default_rng(3)
    x0 = rng.normal(size=model.n_states) * 0.1
    u = 0.2
    sol = solve_ivp(lambda t, x: model.A @ x + model.B[:, 0] * u, (0, 0.1), x0, rtol=1e-12,
                    atol=1e-12)
    np.testing.assert_allclose(model.Ad @ x0 + model.Bd[:, 0] * u, sol.y[:, -1], atol=1e-9)


def test_bad_arguments():
    with pytest.raises(ValueError, match="plane"):
        linear_model("rolling", 1.0)
    with pytest.raises(ValueError, match="method"):
        linear_model("diving", 1.0, method="guess")
    with pytest.raises(ValueError, match="speed"):
        linear_model("diving", -1.0)
