"""The basics of :mod:`auv_mj.report.stats`: fitness arrays (+inf for every non-finite value),
+inf-aware quantiles, t-bands over the finite values, and run dicts grouped by algorithm.

The run dicts and the conventions are described in :mod:`auv_mj.report.stats`.
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from typing import Any

import numpy as np
from scipy import stats as sps

__all__ = ["as_fitness", "group_by_algorithm", "mean_band", "quantile", "run_record"]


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


def fitness_values(group: Sequence[Mapping[str, Any]], key: str) -> np.ndarray:
    try:
        return as_fitness([r[key] for r in group])
    except KeyError:
        raise ValueError(f"every run needs the key {key!r}") from None
