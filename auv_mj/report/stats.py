"""Statistics over tuning runs: summaries, rank-sum tests and convergence curves.

Every function takes a list of *run dicts*, one per tuning run, as the experiment runner stores
them (see :func:`run_record`)::

    {"algorithm": "ibka", "run": 0, "seed": 1, "best_fitness": 0.12, "nfev": 640,
     "history": [{"nit": 0, "nfev_so_far": 10, "best_so_far": 3.1,
                  "population_fitness": [...], "complete": True}, ...]}

``history`` is ``OptimizeResult.to_dict()["history"]``. Other keys are ignored. Runs are grouped
by ``algorithm``; the groups keep the order in which the algorithms first appear.

Conventions (documented once, used everywhere):

* **Non-finite fitness.** ``None`` (JSON's rendering of inf), NaN, +inf and -inf all count as
  +inf, as in :func:`auv_mj.optim.minimize`: a failed run is worse than every finite one. Order
  statistics (best, quartiles, median, worst) and the rank-sum test include these +inf values.
  Means, standard deviations and confidence bands use only the finite values; every such result
  carries the count it was computed from (``n_finite``).
* **Quantiles** are numpy's default (linear interpolation, "type 7"), extended to +inf: a quantile
  that interpolates towards +inf is +inf.
* **Confidence bands** are ``mean +/- t_{(1+c)/2, n-1} s / sqrt(n)`` over the finite values at
  each point (s the sample standard deviation, ddof = 1); NaN where fewer than 2 values are finite.
* **Best-so-far as a step function.** A run's best-so-far is only known where the history records
  it: at the end of each iteration (and of a budget-truncated last batch). The value "after at
  most n evaluations" is the value at the last record with ``nfev_so_far <= n`` (+inf before the
  first record). Within an iteration improvements are credited when the iteration ends, so the
  curve is conservative (never better than the truth). If the run dict's ``nfev`` exceeds the
  last record's, ``(nfev, best_fitness)`` is added as a final record.
* **Ends of runs.** Curves extend to the longest run of each algorithm; a run that ended earlier
  keeps its final best-so-far (``n_active`` counts the runs that actually reached each point).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
from scipy import stats as sps

# rank-sum test: exact permutation distribution (tie-aware) up to this many partitions
EXACT_PERMUTATION_LIMIT = 50_000

__all__ = [
    "EXACT_PERMUTATION_LIMIT",
    "Curve",
    "a12",
    "as_fitness",
    "best_at_evaluations",
    "convergence_by_evaluations",
    "convergence_by_iteration",
    "group_by_algorithm",
    "mean_band",
    "quantile",
    "ranksum_test",
    "ranksum_vs",
    "run_record",
    "summary_by_algorithm",
]


# --------------------------------------------------------------------------------------------------
# Basics
# --------------------------------------------------------------------------------------------------


def as_fitness(values: Any) -> np.ndarray:
    """Float array of fitness values with None, NaN and +-inf mapped to +inf."""
    try:
        arr = np.array(values, dtype=float)
    except TypeError:  # None inside (JSON null): replace it element-wise
        obj = np.array(values, dtype=object)
        obj[np.equal(obj, None)] = np.inf
        arr = obj.astype(float)
    return np.where(np.isfinite(arr), arr, np.inf)


def quantile(values: Any, p: float | Sequence[float], axis: int = 0) -> np.ndarray:
    """Linear-interpolation quantile (numpy's default) of values that may contain +inf.

    Non-finite values count as +inf. A quantile whose interpolation involves +inf is +inf, so the
    median of [1, inf] is inf and the median of [1, 2, inf] is 2. NaN for an empty axis.
    """
    x = np.sort(as_fitness(values), axis=axis)
    x = np.moveaxis(x, axis, 0)
    ps = np.atleast_1d(np.asarray(p, dtype=float))
    if np.any((ps < 0) | (ps > 1)):
        raise ValueError("quantile: p must lie in [0, 1]")
    n = x.shape[0]
    if n == 0:
        out = np.full((ps.size, *x.shape[1:]), np.nan)
    else:
        h = (n - 1) * ps
        lo = np.floor(h).astype(int)
        hi = np.minimum(lo + 1, n - 1)
        g = (h - lo).reshape((-1,) + (1,) * (x.ndim - 1))
        a, b = x[lo], x[hi]
        with np.errstate(invalid="ignore"):
            out = np.where(g == 0, a, np.where(np.isinf(b), np.inf, a + g * (b - a)))
    return out[0] if np.ndim(p) == 0 else out


def mean_band(
    values: Any, confidence: float = 0.95, axis: int = 0
) -> tuple[np.ndarray, np.ndarray, np.ndarray, np.ndarray]:
    """(mean, lower, upper, n_finite) along ``axis`` over the finite values only.

    The band is the t-interval ``mean +/- t_{(1+c)/2, n-1} s / sqrt(n)``. The mean is NaN where no
    value is finite, lower and upper are NaN where fewer than 2 are.
    """
    if not 0 < confidence < 1:
        raise ValueError("confidence must lie in (0, 1)")
    x = np.moveaxis(as_fitness(values), axis, 0)
    ok = np.isfinite(x)
    n = ok.sum(axis=0)
    xs = np.where(ok, x, 0.0)
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(n > 0, xs.sum(axis=0) / np.maximum(n, 1), np.nan)
        dev = np.where(ok, x - mean, 0.0)
        var = (dev**2).sum(axis=0) / np.maximum(n - 1, 1)
        half = sps.t.ppf(0.5 + confidence / 2, np.maximum(n - 1, 1)) * np.sqrt(
            var / np.maximum(n, 1)
        )
    half = np.where(n >= 2, half, np.nan)
    return mean, mean - half, mean + half, n


def group_by_algorithm(runs: Iterable[Mapping[str, Any]]) -> dict[str, list[Mapping[str, Any]]]:
    """Runs grouped by their ``algorithm``, in order of first appearance."""
    groups: dict[str, list[Mapping[str, Any]]] = {}
    for i, r in enumerate(runs):
        if not isinstance(r, Mapping) or "algorithm" not in r:
            raise ValueError(f"run {i}: expected a dict with an 'algorithm' key")
        groups.setdefault(str(r["algorithm"]), []).append(r)
    return groups


def run_record(result: Any, run: int = 0, algorithm: str | None = None) -> dict[str, Any]:
    """Run dict from an :class:`~auv_mj.optim.OptimizeResult` or its ``to_dict()``.

    ``algorithm`` defaults to the result's ``method`` (give it to tell apart e.g. presets).
    """
    d = result.to_dict() if hasattr(result, "to_dict") else dict(result)
    return {
        "algorithm": d["method"] if algorithm is None else algorithm,
        "run": int(run),
        "seed": d.get("seed"),
        "best_fitness": d["fun"],
        "nfev": d["nfev"],
        "history": d["history"],
    }


def _values(group: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    try:
        return as_fitness([r[key] for r in group])
    except KeyError:
        raise ValueError(f"every run needs the key {key!r}") from None


# --------------------------------------------------------------------------------------------------
# Summary table
# --------------------------------------------------------------------------------------------------


def summary_by_algorithm(
    runs: Iterable[Mapping[str, Any]], key: str = "best_fitness"
) -> dict[str, dict[str, float | int]]:
    """Per algorithm: ``n``, ``n_finite``, ``best`` (min), ``q1``, ``median``, ``q3``, ``iqr``,
    ``worst`` (max), ``mean``, ``std`` of ``run[key]``.

    Order statistics include non-finite values as +inf (so ``worst`` and ``q3`` may be inf; ``iqr``
    is inf if only q3 is, NaN if q1 is too). ``mean`` and ``std`` (ddof = 1) are over the
    ``n_finite`` finite values: NaN for none (mean) or fewer than 2 (std).
    """
    out: dict[str, dict[str, float | int]] = {}
    for alg, group in group_by_algorithm(runs).items():
        x = _values(group, key)
        fin = x[np.isfinite(x)]
        q1, med, q3 = (float(v) for v in quantile(x, [0.25, 0.5, 0.75]))
        out[alg] = {
            "n": int(x.size),
            "n_finite": int(fin.size),
            "best": float(x.min()),
            "q1": q1,
            "median": med,
            "q3": q3,
            "iqr": q3 - q1 if math.isfinite(q1) else math.nan,
            "worst": float(x.max()),
            "mean": float(fin.mean()) if fin.size else math.nan,
            "std": float(fin.std(ddof=1)) if fin.size >= 2 else math.nan,
        }
    return out


# --------------------------------------------------------------------------------------------------
# Rank-sum tests
# --------------------------------------------------------------------------------------------------


def a12(x: Any, y: Any) -> float:
    """Vargha-Delaney A12 for minimisation: P(X < Y) + P(X = Y) / 2 (0.5: no effect; > 0.5: x
    tends to be better, i.e. smaller). Non-finite values count as +inf (equal to each other)."""
    x, y = as_fitness(x).ravel(), as_fitness(y).ravel()
    if x.size == 0 or y.size == 0:
        return math.nan
    less = (x[:, None] < y[None, :]).sum()
    ties = (x[:, None] == y[None, :]).sum()
    return float((less + 0.5 * ties) / (x.size * y.size))


def _magnitude(a: float) -> str:
    """Vargha & Delaney (2000) thresholds on |A - 0.5|: 0.06, 0.14, 0.21."""
    if math.isnan(a):
        return "n/a"
    d = abs(a - 0.5)
    return "negligible" if d < 0.06 else "small" if d < 0.14 else "medium" if d < 0.21 else "large"


def ranksum_test(x: Any, y: Any) -> dict[str, Any]:
    """Two-sided Mann-Whitney U (Wilcoxon rank-sum) test of two samples of fitness values.

    Non-finite values count as +inf (tied with each other). The p-value method is chosen by
    the data:

    * fewer than 2 values in either sample: no test, ``p_value = NaN``, ``method = "n<2"``;
    * all pooled values equal: ``p_value = 1.0``, ``method = "all-equal"``;
    * no ties: scipy's ``"exact"`` if min(n1, n2) <= 8 or n1 + n2 <= 40, else ``"asymptotic"``;
    * ties: scipy's exact permutation distribution (``PermutationMethod``, every one of the
      C(n1 + n2, n1) partitions, so tie-aware and exact) when there are at most
      :data:`EXACT_PERMUTATION_LIMIT` partitions; otherwise ``"asymptotic"`` (normal
      approximation with tie and continuity correction). scipy < 1.13 has no permutation
      method for mannwhitneyu and falls back to ``"asymptotic"``.

    Returns ``U`` (scipy's statistic for x), ``p_value``, ``method``, ``a12`` (see :func:`a12`) and
    ``rank_biserial`` = 2 A12 - 1 (+1: every x better than every y).
    """
    x, y = as_fitness(x).ravel(), as_fitness(y).ravel()
    n1, n2 = x.size, y.size
    eff = a12(x, y)
    out: dict[str, Any] = {
        "U": math.nan,
        "p_value": math.nan,
        "method": "n<2",
        "a12": eff,
        "rank_biserial": 2 * eff - 1 if not math.isnan(eff) else math.nan,
    }
    if n1 < 2 or n2 < 2:
        return out
    pooled = np.concatenate([x, y])
    if np.all(pooled == pooled[0]):
        return {**out, "U": n1 * n2 / 2, "p_value": 1.0, "method": "all-equal"}
    ties = np.unique(pooled).size < pooled.size
    method: Any
    if not ties:
        method = "exact" if min(n1, n2) <= 8 or n1 + n2 <= 40 else "asymptotic"
    elif math.comb(n1 + n2, n1) <= EXACT_PERMUTATION_LIMIT and hasattr(sps, "PermutationMethod"):
        method = sps.PermutationMethod(n_resamples=np.inf)
    else:
        method = "asymptotic"
    try:
        res = sps.mannwhitneyu(x, y, alternative="two-sided", method=method)
    except (TypeError, ValueError):  # scipy < 1.13: no PermutationMethod for mannwhitneyu
        method = "asymptotic"
        res = sps.mannwhitneyu(x, y, alternative="two-sided", method=method)
    name = method if isinstance(method, str) else "permutation"
    return {**out, "U": float(res.statistic), "p_value": float(res.pvalue), "method": name}


def _holm(p: Sequence[float]) -> list[float]:
    """Holm-Bonferroni adjusted p-values; NaN entries stay NaN and do not count."""
    p_arr = np.asarray(p, dtype=float)
    idx = np.flatnonzero(~np.isnan(p_arr))
    out = np.full(p_arr.size, np.nan)
    m = idx.size
    running = 0.0
    for rank, i in enumerate(idx[np.argsort(p_arr[idx], kind="stable")]):
        running = max(running, min(1.0, (m - rank) * p_arr[i]))
        out[i] = running
    return out.tolist()


def ranksum_vs(
    runs: Iterable[Mapping[str, Any]],
    reference: str = "ibka",
    key: str = "best_fitness",
    alpha: float = 0.05,
) -> dict[str, dict[str, Any]]:
    """Two-sided Mann-Whitney U test of ``reference`` against every other algorithm.

    Per other algorithm (in order of appearance): ``n_ref``, ``n``, ``median_ref``, ``median``,
    the fields of :func:`ranksum_test` (``U``, ``p_value``, ``method``, ``a12``,
    ``rank_biserial``; A12 > 0.5 means the reference tends to be better), ``magnitude`` of A12
    (negligible / small / medium / large, Vargha & Delaney 2000), ``p_holm`` (Holm-adjusted over
    the comparisons in this call), ``better`` (the algorithm with the lower median, or ``"tie"``)
    and ``significant`` (``p_value < alpha``; False when p is NaN).

    ``p_value`` is NaN when a sample has fewer than 2 runs and 1.0 when all values are equal.
    """
    groups = group_by_algorithm(runs)
    if reference not in groups:
        raise ValueError(f"reference algorithm {reference!r} not in the runs ({sorted(groups)})")
    ref = _values(groups[reference], key)
    med_ref = float(quantile(ref, 0.5))
    out: dict[str, dict[str, Any]] = {}
    for alg, group in groups.items():
        if alg == reference:
            continue
        other = _values(group, key)
        med = float(quantile(other, 0.5))
        test = ranksum_test(ref, other)
        better = reference if med_ref < med else alg if med < med_ref else "tie"
        out[alg] = {
            "n_ref": int(ref.size),
            "n": int(other.size),
            "median_ref": med_ref,
            "median": med,
            **test,
            "magnitude": _magnitude(test["a12"]),
            "better": better,
            "significant": bool(test["p_value"] < alpha),
        }
    for alg, p in zip(out, _holm([v["p_value"] for v in out.values()]), strict=True):
        out[alg]["p_holm"] = p
    return out


# --------------------------------------------------------------------------------------------------
# Convergence curves
# --------------------------------------------------------------------------------------------------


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

    Each returned dict has ``algorithm``, ``run``, ``seed``, ``n_evals``, ``best_fitness`` (the
    best-so-far after at most n_evals evaluations; +inf if nothing was recorded by then),
    ``nfev`` (the evaluation count of the record used, 0 if none), ``reached`` (the run did at
    least n_evals evaluations) and ``history`` (the entries with ``nfev_so_far <= n_evals``), so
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
        i = int(np.searchsorted(xs, n_evals, side="right")) - 1
        reached = bool(xs[-1] >= n_evals)
        if not reached:
            short.append(f"{r.get('algorithm')}#{r.get('run')} ({int(xs[-1])} evaluations)")
        out.append(
            {
                "algorithm": r["algorithm"],
                "run": r.get("run"),
                "seed": r.get("seed"),
                "n_evals": int(n_evals),
                "best_fitness": float(ys[i]) if i >= 0 else math.inf,
                "nfev": int(xs[i]) if i >= 0 else 0,
                "reached": reached,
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
