"""SearchSpace: coordinates, integrality, names."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import Bounds

from auv_mj.optim import SearchSpace, minimize


def test_log_coords_within_bounds_and_round_trip() -> None:
    s = SearchSpace([(0.01, 200.0)] * 3, coords="log")
    assert np.allclose(s.lower, -2.0) and np.allclose(s.upper, np.log10(200.0))
    rng = np.random.default_rng(0)
    Z = s.lower + rng.random((5000, 3)) * (s.upper - s.lower)
    Z[0], Z[1] = s.lower, s.upper  # the corners map exactly onto the bounds
    X = s.to_user(Z)
    assert X.min() >= 0.01 and X.max() <= 200.0
    assert np.all(X[0] == 0.01) and np.all(X[1] == 200.0)
    assert np.allclose(s.to_internal(X), Z, rtol=0, atol=1e-12)
    x = np.array([0.01, 1.234, 200.0])
    assert np.allclose(s.to_user(s.to_internal(x)), x, rtol=1e-13)
    # log-uniform sampling: about half the samples below the geometric mean
    assert abs(np.mean(X[:, 0] < np.sqrt(0.01 * 200.0)) - 0.5) < 0.03


def test_minimize_log_coords_stays_in_bounds() -> None:
    seen: list[np.ndarray] = []

    def f(x: np.ndarray) -> float:
        seen.append(x.copy())
        return float(np.sum(np.log10(x / 3.0) ** 2))

    for method in ("ibka", "bka", "pso", "cmaes"):
        res = minimize(f, [(0.01, 200.0)] * 4, method=method, coords="log", rng=0, max_evals=300)
        assert 0.01 <= res.x.min() and res.x.max() <= 200.0
    X = np.array(seen)
    assert X.min() >= 0.01 and X.max() <= 200.0


def test_integer_dimension_rounding_uniform() -> None:
    s = SearchSpace([(2, 30), (-1.0, 1.0)], integrality=[True, False])
    assert s.lower[0] == 1.5 and s.upper[0] == 30.5
    z = np.array([[1.5, 0.0], [30.5, 0.0], [2.49999, 0.0], [2.5, 0.0], [29.5, 0.3]])
    assert s.to_user(z)[:, 0].tolist() == [2.0, 30.0, 2.0, 3.0, 30.0]
    rng = np.random.default_rng(1)
    u = s.lower[0] + rng.random(290_000) * (s.upper[0] - s.lower[0])
    counts = np.bincount(s.to_user(np.column_stack([u, np.zeros_like(u)]))[:, 0].astype(int))[2:]
    assert counts.size == 29 and abs(counts / counts.mean() - 1).max() < 0.05
    assert s.to_internal([7.0, 0.5]).tolist() == [7.0, 0.5]


def test_integer_with_unit_and_log_coords() -> None:
    s = SearchSpace([(2, 30), (2, 30)], integrality=True, coords=["unit", "log"])
    assert s.lower.tolist() == [0.0, np.log10(1.5)] and s.upper.tolist() == [1.0, np.log10(30.5)]
    for k in range(2, 31):
        x = np.array([k, k], dtype=float)
        assert s.to_user(s.to_internal(x)).tolist() == [k, k]
    X = s.to_user(np.array([s.lower, s.upper]))
    assert X.tolist() == [[2, 2], [30, 30]]


def test_unit_coords() -> None:
    s = SearchSpace([(-5.0, 10.0), (0.0, 2.0)], coords="unit")
    assert s.lower.tolist() == [0, 0] and s.upper.tolist() == [1, 1]
    assert s.to_user([0.5, 0.25]).tolist() == [2.5, 0.5]
    assert s.to_internal([2.5, 0.5]).tolist() == [0.5, 0.25]


def test_named_space() -> None:
    s = SearchSpace.from_named(
        {"q_psi": (0.1, 200.0), "r": (0.1, 1.0), "Np": (5, 30)},
        integer=["Np"],
        coords={"q_psi": "log", "r": "log"},
    )
    assert s.names == ("q_psi", "r", "Np") and s.coords == ("log", "log", "raw")
    assert s.integrality.tolist() == [False, False, True]
    assert s.as_dict([1.0, 0.5, 10.0]) == {"q_psi": 1.0, "r": 0.5, "Np": 10.0}
    with pytest.raises(ValueError, match="unknown"):
        SearchSpace.from_named({"a": (0, 1)}, integer=["b"])
    with pytest.raises(ValueError, match="unknown"):
        SearchSpace([(1, 2)], coords={"zz": "log"}, names=["a"])
    res = minimize(
        lambda x: (x[0] - 3) ** 2 + (x[2] - 12) ** 2, s, method="ga", rng=0, max_evals=400
    )
    assert res.space["names"] == ["q_psi", "r", "Np"] and res.x[2] == round(res.x[2])


@pytest.mark.parametrize(
    "bounds, integrality, coords, match",
    [
        ([(0.5, 3.0)], [True], "raw", "integers"),
        ([(0.0, 3.0)], None, "log", "positive"),
        ([(0, 3)], [True], "log", "positive"),
        ([(0.0, 1.0)], [True, False], "raw", "integrality"),
        ([(0.0, 1.0)], None, ["raw", "raw"], "coords"),
        ([], None, "raw", "shape|dimension"),
    ],
)
def test_space_errors(bounds, integrality, coords, match) -> None:
    with pytest.raises(ValueError, match=match):
        SearchSpace(bounds, integrality, coords)


def test_bounds_object_and_points_outside() -> None:
    s = SearchSpace(Bounds([0.0, 1.0], [1.0, 2.0]))
    assert s.dim == 2
    with pytest.raises(ValueError, match="outside"):
        s.to_internal([2.0, 1.5])
    with pytest.raises(ValueError, match="shape"):
        s.to_user([0.0, 1.0, 2.0])
