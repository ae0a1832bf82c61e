"""Condensed prediction matrices of a discrete linear plant, cached per (A, B).

For ``x_{k+1} = A x_k + B u_k`` (nx states, nu inputs) the predicted states over a horizon Np are

    X = F x_k + G U,   X = [x_{k+1}; ...; x_{k+Np}]  (Np*nx,),   U = [u_k; ...; u_{k+Np-1}]  (Np*nu,)

with ``F = [A; A^2; ...; A^Np]`` (Np*nx, nx) and the block lower-triangular Toeplitz matrix
``G[j, i] = A^(j-i) B`` for ``i <= j`` (blocks of nx x nu, j, i = 0..Np-1).

An optimiser builds hundreds of controllers that differ only in (Q, R, Np) on one plant, so the powers
``A^i`` and Markov parameters ``A^i B`` are computed once per (A, B) up to the largest horizon asked
for, and each (F, G) pair once per horizon. Matrices are returned read-only: callers must not mutate
them (they are shared).
"""

from __future__ import annotations

import threading
from dataclasses import dataclass, field

import numpy as np

__all__ = ["Prediction", "clear_prediction_cache", "get_prediction"]

_MAX_CACHED_PLANTS = 64


@dataclass
class Prediction:
    """Powers of A and Markov parameters of one plant, extended on demand.

    Attributes
    ----------
    A, B:
        The discrete-time plant (read-only copies), shapes (nx, nx) and (nx, nu).
    """

    A: np.ndarray
    B: np.ndarray
    _powers: np.ndarray = field(init=False, repr=False)  # (n+1, nx, nx): A^0..A^n
    _markov: np.ndarray = field(init=False, repr=False)  # (n, nx, nu): A^0 B..A^(n-1) B
    _fg: dict[int, tuple[np.ndarray, np.ndarray]] = field(init=False, repr=False)
    _lock: threading.Lock = field(init=False, repr=False)

    def __post_init__(self) -> None:
        nx = self.A.shape[0]
        self._powers = np.eye(nx)[None, :, :].copy()
        self._markov = np.empty((0, nx, self.B.shape[1]))
        self._fg = {}
        self._lock = threading.Lock()

    @property
    def nx(self) -> int:
        """Number of states."""
        return int(self.A.shape[0])

    @property
    def nu(self) -> int:
        """Number of inputs."""
        return int(self.B.shape[1])

    def _extend(self, horizon: int) -> None:
        """Make A^0..A^horizon and A^0 B..A^(horizon-1) B available (caller holds the lock)."""
        have = self._powers.shape[0] - 1
        if horizon <= have:
            return
        new = max(horizon, 2 * have)  # amortise repeated growth
        powers = np.empty((new + 1, self.nx, self.nx))
        powers[: have + 1] = self._powers
        for i in range(have + 1, new + 1):
            powers[i] = self.A @ powers[i - 1]
        markov = powers[:new] @ self.B
        powers.setflags(write=False)
        markov.setflags(write=False)
        self._powers, self._markov = powers, markov

    def matrices(self, horizon: int) -> tuple[np.ndarray, np.ndarray]:
        """Return read-only ``(F, G)`` for ``horizon`` steps: shapes (Np*nx, nx), (Np*nx, Np*nu)."""
        with self._lock:
            cached = self._fg.get(horizon)
            if cached is not None:
                return cached
            self._extend(horizon)
            nx, nu, n = self.nx, self.nu, horizon
            F = self._powers[1 : n + 1].reshape(n * nx, nx).copy()
            lag = np.arange(n)[:, None] - np.arange(n)[None, :]  # j - i
            blocks = self._markov[np.clip(lag, 0, None)]  # (n, n, nx, nu)
            blocks = blocks * (lag >= 0)[:, :, None, None]
            G = blocks.transpose(0, 2, 1, 3).reshape(n * nx, n * nu)
            F.setflags(write=False)
            G.setflags(write=False)
            self._fg[horizon] = (F, G)
            return F, G


_cache: dict[tuple[bytes, bytes, tuple[int, int]], Prediction] = {}
_cache_lock = threading.Lock()


def get_prediction(A: np.ndarray, B: np.ndarray) -> Prediction:
    """Return the shared :class:`Prediction` for the plant (A, B), creating it on first use.

    The key is the exact bytes of A and B (float64), so two numerically identical plants share an
    entry. At most a few dozen plants are kept (oldest dropped first).
    """
    A = np.ascontiguousarray(A, dtype=float)
    B = np.ascontiguousarray(B, dtype=float)
    key = (A.tobytes(), B.tobytes(), B.shape)
    with _cache_lock:
        pred = _cache.get(key)
        if pred is None:
            a, b = A.copy(), B.copy()
            a.setflags(write=False)
            b.setflags(write=False)
            pred = Prediction(a, b)
            if len(_cache) >= _MAX_CACHED_PLANTS:
                _cache.pop(next(iter(_cache)))
            _cache[key] = pred
        return pred


def clear_prediction_cache() -> None:
    """Drop every cached plant (for tests and memory hygiene)."""
    with _cache_lock:
        _cache.clear()
