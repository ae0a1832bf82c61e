"""``Algorithm.budget_independent``: a method that claims it is run at a small budget is exactly the
first evaluations of its same-seed run at a larger budget, and a method that does not claim it is
not (its schedule is built for the budget). The tuners study (experiments/tuners.yaml) relies on
this to read such methods at 100 and 300 evaluations from one run at the largest budget."""

from __future__ import annotations

import numpy as np
import pytest

from auv_mj.optim import METHODS, minimize

from .test_conformance import BOUNDS, COORDS, INTEGRALITY, mixed

POP = 5
SMALL, LARGE = 20, 45  # both at the end of an iteration (pop initially, pop per iteration)


class Recorder:
    def __init__(self) -> None:
        self.xs: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> float:
        self.xs.append(np.array(x, copy=True))
        return mixed(x)


def _run(method: str, max_evals: int, seed: int) -> tuple[object, np.ndarray]:
    rec = Recorder()
    res = minimize(rec, BOUNDS, method=method, integrality=INTEGRALITY, coords=COORDS,
                   pop_size=POP, rng=seed,
                   max_evals=max_evals)
    return res, np.array(rec.xs)


def _comparable(history: list[dict]) -> list[tuple]:
    return [(h["nit"], h["nfev_so_far"], h["best_so_far"], tuple(h["population_fitness"]),
             h["complete"]) for h in history]


@pytest.mark.parametrize("method", sorted(METHODS))
def test_budget_independent_methods_are_prefixes_of_their_longer_runs(method: str) -> None:
    small, xs_small = _run(method, SMALL, 7)
    large, xs_large = _run(method, LARGE, 7)
    assert small.nfev == SMALL and large.nfev == LARGE
    prefix = np.array_equal(xs_small, xs_large[:SMALL])
    if METHODS[method].budget_independent:
        assert prefix, "the evaluated points differ from the first ones of the longer run"
        n = len(small.history)
        assert _comparable(small.history) == _comparable(large.history[:n])
        assert small.history[-1]["nfev_so_far"] == SMALL
        assert small.fun == large.history[n - 1]["best_so_far"]
    else:  # the schedule (IBKA's lens, BKA's n, PSO's inertia, a of WOA/GWO) follows the budget
        assert not prefix
