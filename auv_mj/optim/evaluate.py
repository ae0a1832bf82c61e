"""Evaluation of candidate batches for :func:`auv_mj.optim.minimize`: serial, process pool, or a
user map (``workers``). One map call per batch; non-finite fitness values become +inf."""

from __future__ import annotations

import os
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import ProcessPoolExecutor
from contextlib import contextmanager
from typing import Any

import numpy as np


def collect(values: Iterable[Any], k: int) -> np.ndarray:
    """Exactly ``k`` fitness values from a map's output as an array; non-finite -> +inf."""
    out = np.full(k, np.inf)
    n = 0
    for n, v in enumerate(values, start=1):
        if n > k:
            break
        out[n - 1] = float(v)
    if n != k:
        raise ValueError(f"workers map returned {n} values for {k} points")
    return np.where(np.isfinite(out), out, np.inf)


@contextmanager
def evaluator(
    func: Callable[[np.ndarray], float], workers: Any
) -> Iterator[Callable[[list], np.ndarray]]:
    """Yield ``evaluate(list_of_x) -> fitness array`` (non-finite -> +inf), one map per batch."""
    if callable(workers):
        yield lambda xs: collect(workers(func, xs), len(xs))
        return
    if (
        isinstance(workers, (bool, np.bool_))
        or not isinstance(workers, (int, np.integer))
        or (workers < 1 and workers != -1)
    ):
        raise ValueError(
            f"workers must be an int >= 1, -1 (all cores) or a map-like callable, got {workers!r}"
        )
    n = (os.cpu_count() or 1) if workers == -1 else int(workers)
    if n == 1:
        yield lambda xs: collect(map(func, xs), len(xs))
        return
    with ProcessPoolExecutor(max_workers=n) as pool:
        yield lambda xs: collect(pool.map(func, xs), len(xs))
