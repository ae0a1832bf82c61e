"""Conformance suite: every registered method obeys the same interface contract."""

from __future__ import annotations

import json
import math
import time

import numpy as np
import pytest

from auv_mj.optim import METHODS, OptimizeResult, SearchSpace, minimize, whole_iterations
from auv_mj.optim.testfunctions import shifted_rastrigin, shifted_sphere

ALL = sorted(METHODS)
POP = 6

# mixed space: raw float, integer (the MPC horizon), log-coordinate weight, unit-coordinate float
BOUNDS = [(-5.0, 10.0), (2, 30), (0.01, 200.0), (-1.0, 1.0)]
INTEGRALITY = [False, True, False, False]
COORDS = ["raw", "raw", "log", "unit"]
LB = np.array([b[0] for b in BOUNDS])
UB = np.array([b[1] for b in BOUNDS])


def mixed(x: np.ndarray) -> float:
    """Smooth function on the mixed space, optimum inside the box."""
    return float(
        (x[0] - 3.3) ** 2 + 0.1 * (x[1] - 17) ** 2 + np.log10(x[2] / 3.0) ** 2 + (x[3] + 0.4) ** 2
    )


class Recorder:
    """Callable that records every point it is called with."""

    def __init__(self, f=mixed) -> None:
        self.f = f
        self.xs: list[np.ndarray] = []

    def __call__(self, x: np.ndarray) -> float:
        self.xs.append(np.array(x, copy=True))
        return self.f(x)


def run(method: str, func=mixed, **kw) -> OptimizeResult:
    kw.setdefault("pop_size", POP)
    kw.setdefault("rng", 123)
    kw.setdefault("max_iter", 5)
    return minimize(func, BOUNDS, method=method, integrality=INTEGRALITY, coords=COORDS, **kw)


def as_json(res: OptimizeResult) -> str:
    """The result without its wall-clock timing (the one field that differs between runs)."""
    d = res.to_dict()
    assert set(d.pop("timing")) == {"optimizer_s", "evaluation_s"}
    return json.dumps(d, sort_keys=True)


@pytest.mark.parametrize("method", ALL)
def test_bounds_and_integrality(method: str) -> None:
    rec = Recorder()
    res = run(method, rec, max_evals=150, max_iter=None)
    X = np.array(rec.xs)
    assert X.shape == (150, 4)
    assert np.all(X >= LB) and np.all(X <= UB)
    assert np.all(X[:, 1] == np.round(X[:, 1]))
    assert np.all(res.x >= LB) and np.all(res.x <= UB) and res.x[1] == round(res.x[1])
    assert res.fun == min(mixed(x) for x in X)
    assert any(np.array_equal(res.x, x) for x in X)


@pytest.mark.parametrize("method", ALL)
def test_same_seed_bit_identical(method: str) -> None:
    a, b = run(method), run(method)
    assert as_json(a) == as_json(b)
    c = run(method, rng=124)
    assert as_json(a) != as_json(c)
    # a Generator works too and is consumed
    g1, g2 = np.random.default_rng(5), np.random.default_rng(5)
    assert as_json(run(method, rng=g1)) == as_json(run(method, rng=g2))


def hand_counted(method: str, pop: int = POP) -> tuple[int, int]:
    """(evaluations of the initial population, evaluations per later iteration), counted from the
    algorithms' definitions, not from their classes: every method evaluates its initial
    population once; BKA evaluates the population twice per iteration (attack, then migration);
    IBKA adds one lens-opposition point; every other method evaluates one population (CMA-ES
    and DE one generation, TPE, GP and random search a batch of pop points)."""
    per = {"bka": 2 * pop, "ibka": 2 * pop + 1}.get(method, pop)
    return pop, per


def test_hand_counts_cover_every_method() -> None:
    assert set(ALL) == {"bka", "cmaes", "de", "ga", "gp", "gwo", "ibka", "pso", "random", "tpe",
                        "woa"}


class Counter:
    """Objective that counts its calls, and the count at every iteration end (callback)."""

    def __init__(self) -> None:
        self.calls = 0
        self.at_ends: list[int] = []

    def __call__(self, x: np.ndarray) -> float:
        self.calls += 1
        return mixed(x)

    def callback(self, _res: OptimizeResult) -> None:
        self.at_ends.append(self.calls)


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("iters", [0, 1, 4])
def test_evaluation_counts_max_iter(method: str, iters: int) -> None:
    init, per = hand_counted(method)
    count = Counter()
    res = run(method, count, max_iter=iters, callback=count.callback)
    assert count.calls == res.nfev == init + iters * per
    # the objective's own count at each iteration end: the initial population, then one
    # iteration's worth each time
    assert np.diff([0] + count.at_ends).tolist() == [init] + [per] * iters
    # and the class's declared counts agree with the objective's
    cls = METHODS[method]
    assert (cls.initial_evals(POP), cls.evals_per_iteration(POP)) == (init, per)
    assert res.nit == iters and len(res.history) == iters + 1
    steps = np.diff([0] + [h["nfev_so_far"] for h in res.history])
    assert steps.tolist() == [init] + [per] * iters
    assert [h["nit"] for h in res.history] == list(range(iters + 1))
    assert all(h["complete"] for h in res.history)
    assert "iterations" in res.message and res.success
    best = [h["best_so_far"] for h in res.history]
    assert best == sorted(best, reverse=True) and best[-1] == res.fun


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("evals", [1, 4, 37, 41, 64])
def test_max_evals_never_exceeded(method: str, evals: int) -> None:
    rec = Recorder()
    res = run(method, rec, max_iter=None, max_evals=evals)
    assert res.nfev == len(rec.xs) == evals
    assert res.history[-1]["nfev_so_far"] == evals
    assert "evaluations" in res.message
    assert np.isfinite(res.fun)
    # max_iter and max_evals together: whichever binds first
    rec2 = Recorder()
    res2 = run(method, rec2, max_iter=2, max_evals=evals)
    assert res2.nfev == len(rec2.xs) <= evals
    assert res2.nit <= 2


def nan_half(x: np.ndarray) -> float:
    """NaN on the upper half of dimension 0, inf on a strip, finite elsewhere."""
    if x[0] > 2.5:
        return float("nan")
    if x[0] < -4.0:
        return float("inf")
    return mixed(x)


@pytest.mark.parametrize("method", ALL)
def test_nan_and_inf_fitness(method: str) -> None:
    res = run(method, nan_half, max_iter=8)
    assert np.isfinite(res.fun) and res.success
    assert -4.0 <= res.x[0] <= 2.5
    assert all(np.isfinite(h["best_so_far"]) or h["nit"] == 0 for h in res.history)
    json.dumps(res.to_dict(), allow_nan=False)  # inf/nan serialised as null


@pytest.mark.parametrize("method", ALL)
def test_all_nonfinite(method: str) -> None:
    rec = Recorder(lambda x: float("nan"))
    res = run(method, rec, max_iter=3)
    assert res.fun == np.inf and not res.success
    assert np.array_equal(res.x, rec.xs[0])
    assert "no finite" in res.message
    assert res.to_dict()["fun"] is None


@pytest.mark.parametrize("method", ALL)
def test_constant_function(method: str) -> None:
    init, per = hand_counted(method)
    res = run(method, lambda x: 1.0, max_iter=30)
    assert res.nfev == init + 30 * per
    assert res.fun == 1.0


@pytest.mark.parametrize("method", ALL)
def test_process_pool_matches_serial(method: str) -> None:
    f = shifted_rastrigin(4)
    kw = {
        "method": method,
        "pop_size": POP,
        "rng": 7,
        "max_evals": 61,
        "integrality": [False, True, False, False],
    }
    serial = minimize(f, f.bounds, **kw)
    pooled = minimize(f, f.bounds, workers=2, **kw)
    assert as_json(serial) == as_json(pooled)


@pytest.mark.parametrize("method", ALL)
def test_map_like_callable(method: str) -> None:
    calls: list[int] = []

    def my_map(func, xs):
        calls.append(len(xs))
        return [func(x) for x in xs]

    serial = run(method, max_iter=3)
    mapped = run(method, max_iter=3, workers=my_map)
    assert as_json(serial) == as_json(mapped)
    assert sum(calls) == mapped.nfev
    assert calls[0] == hand_counted(method)[0]  # the whole initial population in one map call


@pytest.mark.parametrize("method", ALL)
def test_callback_stops(method: str) -> None:
    seen: list[int] = []

    def cb(r: OptimizeResult) -> bool:
        assert isinstance(r, OptimizeResult)
        seen.append(r.nit)
        return r.nit == 2

    res = run(method, max_iter=10, callback=cb)
    assert seen == [0, 1, 2] and res.nit == 2 and "callback" in res.message
    assert res.nfev == res.history[-1]["nfev_so_far"]


@pytest.mark.parametrize("method", ALL)
def test_x0_is_evaluated_first(method: str) -> None:
    rec = Recorder()
    x0 = np.array([1.0, 7.0, 0.5, 0.25])
    run(method, rec, max_iter=1, x0=x0)
    if method == "cmaes":  # x0 is the initial mean, not a sample
        return
    assert np.allclose(rec.xs[0], x0)


@pytest.mark.parametrize("method", ALL)
def test_manual_ask_tell_matches_minimize(method: str) -> None:
    space = SearchSpace(BOUNDS, INTEGRALITY, COORDS)
    opt = METHODS[method](space.lower, space.upper, max_iter=4, pop_size=POP, rng=123, space=space)
    while not opt.finished:
        Z = opt.ask()
        opt.tell(Z, [mixed(x) for x in space.to_user(Z)])
    res = run(method, max_iter=4)
    assert opt.nit == 4
    assert np.array_equal(opt.population_fitness, res.history[-1]["population_fitness"])
    with pytest.raises(RuntimeError):
        opt.ask()


@pytest.mark.parametrize("method", ALL)
def test_bad_inputs(method: str) -> None:
    f = shifted_sphere(3)
    with pytest.raises(ValueError, match="option"):
        minimize(f, f.bounds, method=method, max_iter=2, options={"no_such_option": 1})
    with pytest.raises(ValueError, match="lower bound"):
        minimize(f, [(0, 1), (2, 2), (0, 1)], method=method, max_iter=2)
    with pytest.raises(ValueError, match="budget"):
        minimize(f, f.bounds, method=method)
    with pytest.raises(ValueError, match="pop_size"):
        minimize(f, f.bounds, method=method, max_iter=2, pop_size=1)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        ({"method": "nope"}, "unknown method"),
        ({"bounds": [(0, 1, 2)]}, "shape"),
        ({"bounds": [0, 1]}, "shape"),
        ({"bounds": [(1, 0)]}, "lower bound"),
        ({"bounds": [(0, np.inf)]}, "finite"),
        ({"max_iter": -1}, "max_iter"),
        ({"max_evals": 0}, "max_evals"),
        ({"rng": "seed"}, "rng"),
        ({"rng": -3}, "rng"),
        ({"workers": 0}, "workers"),
        ({"x0": [50.0, 0.0]}, "outside"),
        ({"x0": [0.0]}, "shape"),
        ({"integrality": [True]}, "integrality"),
        ({"coords": "polar"}, "coordinate"),
        ({"coords": "log"}, "positive lower bound"),
        ({"options": {"preset": "nope"}}, "preset"),
        ({"options": {"p": "high"}}, "number"),
        ({"options": {"r_per_run": 1}}, "bool"),
    ],
)
def test_bad_inputs_messages(kwargs: dict, match: str) -> None:
    base = {"bounds": [(-1.0, 1.0), (-2.0, 3.0)], "method": "ibka", "max_iter": 2, "rng": 0}
    base.update(kwargs)
    bounds = base.pop("bounds")
    with pytest.raises(ValueError, match=match):
        minimize(lambda x: float(np.sum(x**2)), bounds, **base)


def test_nonconforming_map_raises() -> None:
    with pytest.raises(ValueError, match="returned"):
        minimize(mixed, BOUNDS, max_iter=1, rng=0, workers=lambda f, xs: [1.0])


def test_tell_checks_rows() -> None:
    opt = METHODS["pso"]([0.0, 0.0], [1.0, 1.0], max_iter=2, pop_size=4, rng=0)
    Z = opt.ask()
    with pytest.raises(ValueError):
        opt.tell(Z[::-1], np.zeros(4))
    with pytest.raises(ValueError):
        opt.tell(Z, np.zeros(3))
    opt.tell(Z[:2], [1.0, np.nan])  # truncated tell: the rest counts as +inf
    assert opt.iteration_done and np.isinf(opt.population_fitness[1:]).all()


def test_default_rng_none_is_recorded_and_reproducible() -> None:
    f = shifted_sphere(3)
    a = minimize(f, f.bounds, method="pso", max_iter=3, rng=None)
    assert isinstance(a.seed, int)
    b = minimize(f, f.bounds, method="pso", max_iter=3, rng=a.seed)
    assert as_json(a) == as_json(b)


def test_bounds_object_and_search_space_accepted() -> None:
    from scipy.optimize import Bounds

    f = shifted_sphere(3)
    a = minimize(f, Bounds([-5.0] * 3, [10.0] * 3), method="de", max_iter=3, rng=1)
    b = minimize(f, SearchSpace(f.bounds), method="de", max_iter=3, rng=1)
    assert as_json(a) == as_json(b)
    with pytest.raises(ValueError, match="SearchSpace"):
        minimize(f, SearchSpace(f.bounds), coords="unit", max_iter=1)


@pytest.mark.parametrize("method", ALL)
def test_optimizer_overhead_is_timed(method: str) -> None:
    def slow(x: np.ndarray) -> float:
        time.sleep(0.002)
        return mixed(x)

    res = run(method, slow, max_iter=2)
    t = res.timing
    assert t["optimizer_s"] >= 0.0
    assert t["evaluation_s"] >= 0.002 * res.nfev  # the sleeps count as evaluation, not overhead


def test_result_fields() -> None:
    res = run("ibka", max_iter=2)
    d = res.to_dict()
    for key in ("x", "fun", "nfev", "nit", "history", "message", "success", "method", "options"):
        assert key in d
    assert d["method"] == "ibka" and d["options"]["preset"] == "reference"
    h = d["history"][0]
    assert set(h) == {"nit", "nfev_so_far", "best_so_far", "population_fitness", "complete"}
    assert len(h["population_fitness"]) == POP


def test_space_must_match_the_internal_box() -> None:
    space = SearchSpace(BOUNDS, INTEGRALITY, COORDS)
    with pytest.raises(ValueError, match="space"):
        METHODS["tpe"](space.lower, space.upper + 1.0, max_iter=1, pop_size=POP, space=space)


@pytest.mark.parametrize("method", ["tpe", "gp"])
def test_model_based_integer_log_dimension(method: str) -> None:
    """An integer dimension in log coordinates (TPE: IntDistribution(log=True)) stays integral."""
    rec = Recorder(lambda x: float((x[0] - 0.3) ** 2 + (np.log(x[1]) - np.log(9)) ** 2))
    res = minimize(
        rec,
        [(-1.0, 1.0), (1, 40)],
        method=method,
        integrality=[False, True],
        coords=["raw", "log"],
        pop_size=4,
        max_evals=24,
        rng=3,
    )
    X = np.array(rec.xs)
    assert np.all(X[:, 1] == np.round(X[:, 1])) and np.all((X[:, 1] >= 1) & (X[:, 1] <= 40))
    assert res.nfev == 24


def test_whole_iterations_at_the_paper_budget_by_hand() -> None:
    """Population 10, 640 evaluations: IBKA 10 + 30 x 21 = 640, BKA 10 + 31 x 20 = 630 (32
    would need 650), one-population methods 10 + 63 x 10 = 640."""
    counts = {m: whole_iterations(METHODS[m], 10, 640) for m in ("ibka", "bka", "pso", "de")}
    assert counts == {"ibka": 30, "bka": 31, "pso": 63, "de": 63}
    with pytest.raises(ValueError, match="initial population"):
        whole_iterations(METHODS["pso"], 10, 9)


@pytest.mark.parametrize("method", ALL)
@pytest.mark.parametrize("budget", [6, 40, 61])
def test_whole_iterations_are_the_most_that_fit(method: str, budget: int) -> None:
    init, per = hand_counted(method)
    T = whole_iterations(METHODS[method], POP, budget)
    assert T == max(t for t in range(budget + 1) if init + t * per <= budget)
    count = Counter()
    res = run(method, count, max_iter=T)
    assert count.calls == res.nfev == init + T * per <= budget < init + (T + 1) * per
    assert all(h["complete"] for h in res.history)


@pytest.mark.parametrize("method", ALL)
def test_improvements_are_the_running_minimum_of_every_evaluation(method: str) -> None:
    rec = Recorder()
    res = run(method, rec, max_evals=47, max_iter=None)  # a final iteration cut short
    values = [mixed(x) for x in rec.xs]
    expected, best = [], math.inf
    for n, v in enumerate(values, start=1):
        if v < best:
            best = v
            expected.append([n, v])
    assert res.improvements == expected
    assert res.improvements[-1][1] == res.fun
    assert res.to_dict()["improvements"] == expected
