"""Convergence curves of tuning runs: the best-so-far per iteration or as a step function of
evaluations, and every run truncated to an equal evaluation budget.

The run dicts and the conventions (best-so-far as a step function, ends of runs) are described in
:mod:`auv_mj.report.stats`, which re-exports these functions.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from auv_mj.report.basics import as_fitness, group_by_algorithm, mean_band, quantile

__all__ = ["Curve", "best_at_evaluations", "convergence_by_evaluations", "convergence_by_iteration"]


@dataclass(frozen=True, eq=False)
class Curve:
    """Best-so-far of one algorithm's runs on a common x grid (iterations or evaluations).

    ``values[i, j]`` is run i's best-so-far at ``x[j]`` (+inf before its first record). ``mean``,
    ``lower``, ``upper`` are over the ``n_finite[j]`` finite values (see :func:`mean_band`);
    ``median`` is over all runs (+inf counts). ``n_active[j]`` runs actually reached ``x[j]``.
    """

    algorithm: str
    x_label: str  # "iteration" or "evaluations"
    x: np.ndarray
    values: np.ndarray
    mean: np.ndarray
    lower: np.ndarray
    upper: np.ndarray
    median: np.ndarray
    n_finite: np.ndarray
    n_active: np.ndarray
    confidence: float

    @property
    def n_runs(self) -> int:
        """Number of runs."""
        return int(self.values.shape[0])

    def to_dict(self) -> dict[str, Any]:
        """JSON-friendly dict (lists; non-finite floats become None)."""

        def lst(a: np.ndarray) -> list[Any]:
            return [None if not math.isfinite(v) else v for v in np.asarray(a, float).tolist()]

        return {
            "algorithm": self.algorithm,
            "x_label": self.x_label,
            "x": np.asarray(self.x).tolist(),
            "mean": lst(self.mean),
            "lower": lst(self.lower),
            "upper": lst(self.upper),
            "median": lst(self.median),
            "n_finite": self.n_finite.tolist(),
            "n_active": self.n_active.tolist(),
            "n_runs": self.n_runs,
            "confidence": self.confidence,
        }


def _history(run: Mapping[str, Any]) -> list[Mapping[str, Any]]:
    h = run.get("history")
    if not h:
        raise ValueError(
            f"run {run.get('run')!r} of {run.get('algorithm')!r} has no history entries"
        )
    return list(h)


def _step(xs: np.ndarray, ys: np.ndarray, grid: np.ndarray) -> np.ndarray:
    """Right-continuous step function through (xs, ys) (xs ascending) on grid; +inf before xs[0]."""
    if xs.size == 0:
        return np.full(grid.shape, np.inf)
    idx = np.searchsorted(xs, grid, side="right") - 1
    return np.where(idx >= 0, ys[np.maximum(idx, 0)], np.inf)


def _iteration_series(
    run: Mapping[str, Any], include_incomplete: bool
) -> tuple[np.ndarray, np.ndarray]:
    h = [e for e in _history(run) if include_incomplete or e.get("complete", True)]
    its = np.array([int(e["nit"]) for e in h], dtype=int)
    best = as_fitness([e["best_so_far"] for e in h])
    order = np.argsort(its, kind="stable")
    return its[order], np.minimum.accumulate(best[order])


def _evaluation_series(run: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    h = _history(run)
    ev = [int(e["nfev_so_far"]) for e in h]
    best = [e["best_so_far"] for e in h]
    if run.get("nfev") is not None and int(run["nfev"]) > ev[-1] and "best_fitness" in run:
        ev.append(int(run["nfev"]))
        best.append(run["best_fitness"])
    ev_a, best_a = np.array(ev, dtype=int), as_fitness(best)
    order = np.argsort(ev_a, kind="stable")
    ev_a, best_a = ev_a[order], np.minimum.accumulate(best_a[order])
    last = np.r_[ev_a[1:] != ev_a[:-1], True]  # equal counts: keep the last (best) record
    return ev_a[last], best_a[last]


def _improvement_series(run: Mapping[str, Any]) -> tuple[np.ndarray, np.ndarray]:
    """The run's ``improvements`` (evaluation count, new best) as ascending arrays."""
    imp = run.get("improvements") or []
    xs = np.array([int(n) for n, _ in imp], dtype=int)
    return xs, np.minimum.accumulate(as_fitness([f for _, f in imp])) if imp else np.empty(0)


def _curve(
    alg: str,
    label: str,
    grid: np.ndarray,
    series: list[tuple[np.ndarray, np.ndarray]],
    confidence: float,
) -> Curve:
    values = np.array([_step(xs, ys, grid) for xs, ys in series]).reshape(len(series), grid.size)
    mean, lower, upper, n_finite = mean_band(values, confidence, axis=0)
    ends = np.array([xs[-1] if xs.size else -1 for xs, _ in series])
    return Curve(
        algorithm=alg,
        x_label=label,
        x=grid,
        values=values,
        mean=mean,
        lower=lower,
        upper=upper,
        median=np.asarray(quantile(values, 0.5, axis=0), dtype=float).reshape(grid.size),
        n_finite=np.asarray(n_finite, dtype=int),
        n_active=(ends[:, None] >= grid[None, :]).sum(axis=0).astype(int),
        confidence=confidence,
    )


def convergence_by_iteration(
    runs: Iterable[Mapping[str, Any]],
    *,
    confidence: float = 0.95,
    include_incomplete: bool = False,
) -> dict[str, Curve]:
    """Best-so-far per iteration, per algorithm: mean, t-band, median over runs.

    x is every iteration number recorded by the algorithm's runs (0 = initial population). By
    default only complete iterations are used; ``include_incomplete=True`` adds a final
    iteration cut short by ``max_evals`` (as that iteration number, although it did less work).
    """
    out: dict[str, Curve] = {}
    for alg, group in group_by_algorithm(runs).items():
        series = [_iteration_series(r, include_incomplete) for r in group]
        grid = np.unique(np.concatenate([xs for xs, _ in series])).astype(int)
        out[alg] = _curve(alg, "iteration", grid, series, confidence)
    return out


def convergence_by_evaluations(
    runs: Iterable[Mapping[str, Any]],
    grid: Any = None,
    *,
    confidence: float = 0.95,
) -> dict[str, Curve]:
    """Best-so-far as a step function of evaluations, per algorithm, on a common grid.

    The value at n is the best found with at most n evaluations (see the module docstring for the
    step-function convention). ``grid`` (evaluation counts; default: every evaluation count
    recorded by any run of any algorithm) is shared by all algorithms, so they can be compared at
    equal evaluations; each algorithm's curve stops at its longest run.
    """
    run_list = list(runs)
    groups = group_by_algorithm(run_list)
    series = {alg: [_evaluation_series(r) for r in group] for alg, group in groups.items()}
    if grid is None:
        g = np.unique(np.concatenate([xs for s in series.values() for xs, _ in s]))
    else:
        g = np.asarray(grid, dtype=float).ravel()
        if g.size == 0 or not np.all(np.isfinite(g)) or np.any(g < 0):
            raise ValueError("grid must be a non-empty sequence of evaluation counts >= 0")
        g = np.unique(g)
        if np.all(g == np.round(g)):
            g = g.astype(int)
    out: dict[str, Curve] = {}
    for alg, s in series.items():
        end = max(xs[-1] for xs, _ in s)
        out[alg] = _curve(alg, "evaluations", g[g <= end], s, confidence)
    return out


def best_at_evaluations(
    runs: Iterable[Mapping[str, Any]], n_evals: int, *, require_budget: bool = True
) -> list[dict[str, Any]]:
    """Every run truncated to at most ``n_evals`` evaluations, as a run dict.

    A run that lists its ``improvements`` (every evaluation count that improved on the best so
    far, :class:`auv_mj.optim.OptimizeResult`) is read exactly: its best after exactly
    ``n_evals`` evaluations, also inside an iteration (``exact`` True, ``nfev`` = n_evals when
    reached). A run without them (older records) is read from its iteration-end records, the
    conservative step function (``exact`` False, ``nfev`` the count of the record used).

    Each returned dict has ``algorithm``, ``run``, ``seed``, ``n_evals``, ``best_fitness`` (the
    best-so-far after at most n_evals evaluations; +inf if nothing was recorded by then),
    ``nfev`` (see above, 0 if none), ``reached`` (the run did at least n_evals evaluations),
    ``exact`` and ``history`` (the entries with ``nfev_so_far <= n_evals``), so
    the result feeds straight into :func:`summary_by_algorithm` and :func:`ranksum_vs` for
    equal-evaluation tables. With ``require_budget`` (default) a run with fewer than
    ``n_evals`` evaluations raises ValueError instead of silently entering the comparison with a
    smaller budget.
    """
    if isinstance(n_evals, bool) or not isinstance(n_evals, (int, np.integer)) or n_evals < 0:
        raise ValueError(f"n_evals must be an int >= 0, got {n_evals!r}")
    out: list[dict[str, Any]] = []
    short: list[str] = []
    for r in runs:
        xs, ys = _evaluation_series(r)
        reached = bool(xs[-1] >= n_evals)
        if not reached:
            short.append(f"{r.get('algorithm')}#{r.get('run')} ({int(xs[-1])} evaluations)")
        exact = r.get("improvements") is not None
        i = int(np.searchsorted(xs, n_evals, side="right")) - 1
        best, used = (float(ys[i]), int(xs[i])) if i >= 0 else (math.inf, 0)
        if exact:  # every improvement with its evaluation count: the value after exactly n_evals
            ix, iy = _improvement_series(r)
            j = int(np.searchsorted(ix, n_evals, side="right")) - 1
            best = float(iy[j]) if j >= 0 else math.inf
            used = int(n_evals) if reached else int(xs[-1])
        out.append(
            {
                "algorithm": r["algorithm"],
                "run": r.get("run"),
                "seed": r.get("seed"),
                "n_evals": int(n_evals),
                "best_fitness": best,
                "nfev": used,
                "reached": reached,
                "exact": exact,
                "history": [e for e in _history(r) if int(e["nfev_so_far"]) <= n_evals],
            }
        )
    if require_budget and short:
        raise ValueError(
            f"{len(short)} run(s) did fewer than {n_evals} evaluations: {', '.join(short[:5])}"
            + (" ..." if len(short) > 5 else "")
            + "; pass require_budget=False to use their final best"
        )
    return out
