"""Reference preview for the MPC: the rows x_ref(t_{k+1}) .. x_ref(t_{k+Np}).

Scenario logic (what the reference is) lives elsewhere; this only samples one.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np

__all__ = ["reference_preview"]

ReferenceFn = Callable[[float], "np.ndarray | float | list[float]"]


def reference_preview(
    reference: ReferenceFn | np.ndarray,
    k: int,
    horizon: int,
    *,
    ts: float | None = None,
) -> np.ndarray:
    """Return the previewed reference (horizon, nx) for step ``k``: rows for t_{k+1}..t_{k+Np}.

    ``reference`` is either

    - a callable ``t -> x_ref(t)`` (t in seconds, returning (nx,) or a scalar for nx = 1), sampled
      at ``t_{k+j} = (k + j) * ts``, j = 1..horizon (``ts`` in seconds is then required), or
    - an array (N, nx) (or (N,) for nx = 1) of samples at ``t_i = i * ts``; rows past the end hold
      the last sample (the reference is assumed constant after the record).
    """
    if horizon < 1 or k < 0:
        raise ValueError(f"need horizon >= 1 and k >= 0, got horizon={horizon}, k={k}")
    if callable(reference):
        if ts is None or not ts > 0:
            raise ValueError(f"a callable reference needs a sample time ts > 0, got {ts}")
        first = np.atleast_1d(np.asarray(reference((k + 1) * ts), dtype=float))
        out = np.empty((horizon, first.size))
        out[0] = first
        for j in range(1, horizon):
            out[j] = np.asarray(reference((k + 1 + j) * ts), dtype=float).reshape(first.size)
        return out
    samples = np.asarray(reference, dtype=float)
    if samples.ndim == 1:
        samples = samples[:, None]
    if samples.ndim != 2 or samples.shape[0] == 0:
        raise ValueError(f"reference samples must have shape (N, nx), got {samples.shape}")
    idx = np.minimum(np.arange(k + 1, k + 1 + horizon), samples.shape[0] - 1)
    return samples[idx].copy()
