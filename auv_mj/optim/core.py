"""Driver of :mod:`auv_mj.optim`: :func:`minimize` and :func:`schedule_length`.

The package is layered, from the user inwards:

* :mod:`~auv_mj.optim.space`: :class:`SearchSpace` maps user coordinates to the internal
  coordinates the algorithms search in and rounds integer dimensions.
* :mod:`~auv_mj.optim.algorithm`: the ask/tell base class :class:`Algorithm`, the
  :data:`METHODS` registry and :func:`register`.
* :mod:`~auv_mj.optim.evaluate`: batch evaluation (serial, process pool or a user map).
* :mod:`~auv_mj.optim.result`: :class:`OptimizeResult`.
* this module: :func:`minimize`, a generic driver over the ask/tell loop: budgets, evaluation,
  NaN handling, best-so-far tracking, history, callback.

The names that used to live here (``SearchSpace``, ``Algorithm``, ``register``, ...) are
re-exported, so ``from auv_mj.optim.core import ...`` keeps working.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import asdict
from typing import Any

import numpy as np

from auv_mj.optim.algorithm import (
    ITERATION_END,
    METHODS,
    Algorithm,
    Batch,
    NoOptions,
    as_generator,
    register,
)
from auv_mj.optim.evaluate import evaluator
from auv_mj.optim.result import OptimizeResult
from auv_mj.optim.space import COORDS, SearchSpace

__all__ = [
    "COORDS",
    "ITERATION_END",
    "METHODS",
    "Algorithm",
    "Batch",
    "NoOptions",
    "OptimizeResult",
    "SearchSpace",
    "as_generator",
    "minimize",
    "register",
    "schedule_length",
    "whole_iterations",
]


def schedule_length(
    cls: type[Algorithm], pop_size: int, max_iter: int | None, max_evals: int | None
) -> int:
    """Iterations T the algorithm's schedules are built for: ``max_iter``, or the iterations that
    ``max_evals`` reaches (a final partial iteration counts), whichever is smaller."""
    if max_iter is None and max_evals is None:
        raise ValueError("give a budget: max_iter and/or max_evals")
    T = math.inf
    if max_iter is not None:
        if (
            isinstance(max_iter, bool)
            or not isinstance(max_iter, (int, np.integer))
            or max_iter < 0
        ):
            raise ValueError(f"max_iter must be an int >= 0, got {max_iter!r}")
        T = int(max_iter)
    if max_evals is not None:
        if (
            isinstance(max_evals, bool)
            or not isinstance(max_evals, (int, np.integer))
            or max_evals < 1
        ):
            raise ValueError(f"max_evals must be an int >= 1, got {max_evals!r}")
        rest = int(max_evals) - cls.initial_evals(pop_size)
        T = min(T, max(0, -(-rest // cls.evals_per_iteration(pop_size))))
    return int(T)


def whole_iterations(cls: type[Algorithm], pop_size: int, max_evals: int) -> int:
    """The most whole iterations T whose evaluations, ``initial_evals + T * evals_per_iteration``,
    do not exceed ``max_evals``: the algorithm's full schedule closest to an evaluation budget
    from below (e.g. pop 10 and 640 evaluations: IBKA 30 iterations = 640 evaluations, BKA 31 =
    630, PSO 63 = 640). ValueError when not even the initial population fits."""
    if isinstance(max_evals, bool) or not isinstance(max_evals, (int, np.integer)):
        raise ValueError(f"max_evals must be an int, got {max_evals!r}")
    rest = int(max_evals) - cls.initial_evals(pop_size)
    if rest < 0:
        raise ValueError(f"{max_evals} evaluations do not cover {cls.name}'s initial population "
                         f"({cls.initial_evals(pop_size)})")
    return rest // cls.evals_per_iteration(pop_size)


def minimize(
    func: Callable[[np.ndarray], float],
    bounds: Any,
    *,
    method: str = "ibka",
    options: Mapping[str, Any] | None = None,
    integrality: bool | Sequence[bool] | None = None,
    coords: str | Sequence[str] | Mapping[str, str] | None = None,
    pop_size: int | None = None,
    rng: int | np.random.Generator | None = None,
    workers: int | Callable[..., Iterable[float]] = 1,
    max_iter: int | None = None,
    max_evals: int | None = None,
    callback: Callable[[OptimizeResult], bool | None] | None = None,
    x0: Any = None,
) -> OptimizeResult:
    """Minimise ``func`` over a box with one of :data:`METHODS` (see docs/optim.md).

    ``bounds`` may also be a :class:`SearchSpace` (then ``integrality`` and ``coords`` must be
    None).
    ``coords`` defaults to "raw". ``rng=None`` draws OS entropy (recorded in ``result.seed``).
    ``workers``: 1 serial, n > 1 a process pool of n (-1: all cores), or ``workers(func, xs)`` map.
    """
    if not callable(func):
        raise TypeError("func must be callable")
    if not isinstance(method, str) or method not in METHODS:
        raise ValueError(f"unknown method {method!r}; choose from {sorted(METHODS)}")
    cls = METHODS[method]
    if isinstance(bounds, SearchSpace):
        if integrality is not None or coords is not None:
            raise ValueError("with a SearchSpace, give integrality and coords to the SearchSpace")
        space = bounds
    else:
        space = SearchSpace(bounds, integrality, "raw" if coords is None else coords)
    opts = cls.resolve_options(options)
    pop = cls.check_pop_size(pop_size, space.dim)
    T = schedule_length(cls, pop, max_iter, max_evals)
    if callback is not None and not callable(callback):
        raise TypeError("callback must be callable")
    gen, seed = as_generator(rng)
    z0 = None if x0 is None else space.to_internal(np.asarray(x0, dtype=float).ravel())
    alg = cls(
        space.lower,
        space.upper,
        max_iter=T,
        pop_size=pop,
        rng=gen,
        options=opts,
        x0=z0,
        space=space,
    )

    best_x: np.ndarray | None = None
    best_f = math.inf
    nfev = 0
    nit_done = 0
    history: list[dict[str, Any]] = []
    improvements: list[list[float]] = []  # [evaluation count, new best] at every improvement
    reasons: list[str] = []
    clock = {"optimizer_s": 0.0, "evaluation_s": 0.0}  # wall-clock seconds in ask/tell, in func

    def snapshot(message: str) -> OptimizeResult:
        x = np.full(space.dim, np.nan) if best_x is None else best_x.copy()
        return OptimizeResult(
            x=x,
            fun=best_f,
            nfev=nfev,
            nit=nit_done,
            history=list(history),
            message=message,
            success=math.isfinite(best_f),
            method=method,
            options=asdict(alg.options),
            pop_size=pop,
            max_iter=T,
            max_evals=max_evals,
            seed=seed,
            space=space.to_dict(),
            diagnostics=alg.diagnostics,
            timing=dict(clock),
            improvements=[list(e) for e in improvements],
        )

    def record(it: int, complete: bool) -> None:
        history.append(
            {
                "nit": it,
                "nfev_so_far": nfev,
                "best_so_far": best_f,
                "population_fitness": alg.population_fitness.tolist(),
                "complete": complete,
            }
        )

    with evaluator(func, workers) as evaluate:
        while True:
            t0 = time.perf_counter()
            Z = alg.ask()
            t1 = time.perf_counter()
            it = alg.current_iteration
            k = Z.shape[0] if max_evals is None else min(Z.shape[0], max_evals - nfev)
            X = space.to_user(Z[:k])
            F = evaluate([row.copy() for row in X])
            t2 = time.perf_counter()
            if best_x is None:
                best_x = X[0].copy()
            if k:
                i = int(np.argmin(F))
                if F[i] < best_f:
                    running = np.minimum.accumulate(np.r_[best_f, F])
                    for j in np.flatnonzero(running[1:] < running[:-1]):
                        improvements.append([nfev + int(j) + 1, float(F[j])])
                    best_f, best_x = float(F[i]), X[i].copy()
            nfev += k
            alg.tell(Z[:k], F)
            clock["optimizer_s"] += t1 - t0 + time.perf_counter() - t2
            clock["evaluation_s"] += t2 - t1
            out_of_evals = max_evals is not None and nfev >= max_evals
            if alg.iteration_done and k == Z.shape[0]:
                nit_done = it
                record(it, True)
                if callback is not None and callback(snapshot("in progress")):
                    reasons.append("stopped by callback")
                    break
                if it >= T:
                    reasons.append("maximum number of iterations reached")
            elif out_of_evals:
                record(it, False)
            if out_of_evals:
                reasons.append("maximum number of function evaluations reached")
            if alg.stop_reason is not None:
                reasons.append(f"algorithm stopped: {alg.stop_reason}")
            if reasons:
                break
    message = " and ".join(dict.fromkeys(reasons))
    if not math.isfinite(best_f):
        message += (
            "; no finite function value was found (all evaluations NaN or inf): "
            "x is the first evaluated point"
        )
    return snapshot(message)
