"""The discrete linear plant: ``x_{k+1} = Ad x_k + Bd u_k`` for N independent copies.

This is the paper's setting: the MPC's own prediction model used as the plant, with no servo lag,
no coupling between planes and no nonlinearity. Several planes (a combined scenario) are simply
stacked, each with its own model.
"""

from __future__ import annotations

import numpy as np


class LinearPlant:
    """N copies of one discrete linear model (``ad`` (nx, nx), ``bd`` (nx, nu)), stepped together."""

    def __init__(self, ad: np.ndarray, bd: np.ndarray, n: int = 1):
        self.ad = np.asarray(ad, dtype=float)
        self.bd = np.asarray(bd, dtype=float).reshape(self.ad.shape[0], -1)
        self.n = int(n)
        self.x = np.zeros((self.n, self.ad.shape[0]))

    def reset(self, x0: np.ndarray) -> None:
        """Set every copy's state; ``x0`` (nx,) or (N, nx)."""
        self.x[:] = np.broadcast_to(np.asarray(x0, dtype=float), self.x.shape)

    def step(self, u: np.ndarray) -> None:
        """Advance one sample with inputs ``u`` (N, nu) or (N,)."""
        u = np.asarray(u, dtype=float).reshape(self.n, -1)
        self.x = self.x @ self.ad.T + u @ self.bd.T
