"""Black-winged kite algorithm (BKA, Wang et al. 2024) and the paper's IBKA (BKA + lens opposition).

One BKA iteration t = 1..T (T = the run's iteration count) is two batches of ``pop`` candidates:

1. attack (eq. 7-8), n = n0 exp(-2 (t/T)^2), p = 0.9::

       y' = y + n (1 + sin r) y     if p < r
       y' = y + n (2 rand - 1) y    otherwise

   so the first branch is taken with probability 1 - p = 0.1. With the reference code's
   ``r_per_run=True`` r is one number drawn once per run: the branch is the same for every kite,
   dimension and iteration (10 % of runs always expand y by the deterministic factor
   1 + n (1 + sin r), 90 % always use the uniform multiplicative jitter). With ``r_per_run=False``
   (the equations, element-wise) every (kite, dimension) draws its own branch test r, and the
   ``sin(rand)`` and ``2 rand - 1`` factors are independent draws.
2. migration (eq. 9-10), m = 2 sin(r + pi/2), C standard Cauchy, L the leader::

       y' = y + C (y - L)           if F_i < F_s   (s a random partner)
       y' = y + C (L - m y)         otherwise

Each move is clipped to the box, evaluated and kept only if strictly better (greedy, per kite).
IBKA adds a third batch of one candidate after migration (eq. 22-23): the lens-opposite of the
current best kite ``X_L``: ``(ub + lb)/2 + (ub + lb)/(2k) - X_L/k``, k = (1 + (t/T)^0.5)^10,
clipped; it
replaces that kite if strictly better. ub, lb are the *internal* bounds (see SearchSpace coords).

The moves are batched (all attacks, then all migrations) so a population can be evaluated in
parallel; the reference code interleaves them kite by kite, so there the fitness of a partner not
yet processed is one move older. Schedules use t = 1..T as the reference's ``for t = 1:T``.

Evaluations: ``pop`` for the initial population, then ``2 pop`` (BKA) or ``2 pop + 1`` (IBKA) per
iteration. Both moves are multiplicative in y, so the search is drawn towards y = 0 of the internal
coordinates (see docs/optim.md).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register

REFERENCE = {
    "r_per_run": True,
    "cauchy_per_dimension": False,
    "partner_range_30": True,
    "frozen_leader": True,
}
PAPER = {
    "r_per_run": False,
    "cauchy_per_dimension": True,
    "partner_range_30": False,
    "frozen_leader": False,
}


@dataclass(frozen=True)
class BKAOptions:
    """Options of BKA/IBKA. Defaults = the widely copied MATLAB reference code ("reference" preset).

    preset: "reference" or "paper" (the equations: all four switches flipped); explicit options
        override the preset's values.
    p: attack branch threshold (first branch if p < r).
    n0: attack step scale, n = n0 exp(-2 (t/T)^2).
    r_per_run: r of the attack test, sin(r) and m = 2 sin(r + pi/2) drawn once per run (reference)
        instead of independently per kite and dimension (equations).
    cauchy_per_dimension: Cauchy factor C drawn per dimension (equations) instead of one scalar per
        kite (reference: ``cauchy_value(:, dim)`` picks one entry of the drawn vector).
    partner_range_30: migration partner index drawn from 30 values whatever pop is (reference
        ``randi([1, 30])``) instead of uniformly from the population. With pop >= 30 only the
        first 30 kites can be partners, as in the reference. With pop < 30 the reference indexes
        past the end of its fitness array (a MATLAB error); we map the draw s in 0..29 to
        ``s mod pop``, which keeps the reference's single draw and is exactly uniform when pop
        divides 30 (the paper's pop = 10).
    frozen_leader: leader taken once per iteration, before the attack (reference), instead of being
        refreshed from the improved population after the attack batch (the batched reading of the
        equations' "leader of the current iteration").
    """

    preset: str = "reference"
    p: float = 0.9
    n0: float = 0.05
    r_per_run: bool = True
    cauchy_per_dimension: bool = False
    partner_range_30: bool = True
    frozen_leader: bool = True

    def __post_init__(self) -> None:
        if not 0.0 <= self.p <= 1.0:
            raise ValueError(f"option 'p' must be in [0, 1], got {self.p}")
        if self.n0 < 0:
            raise ValueError(f"option 'n0' must be >= 0, got {self.n0}")


@dataclass(frozen=True)
class IBKAOptions(BKAOptions):
    """BKA options plus ``lens_power``: lens factor k = (1 + (t/T)^0.5)^lens_power (paper: 10)."""

    lens_power: float = 10.0


@register("bka")
class BKA(Algorithm):
    """Black-winged kite algorithm; see the module docstring for the exact moves and options."""

    Options: ClassVar[type] = BKAOptions
    PRESETS: ClassVar[dict[str, dict[str, Any]]] = {"reference": REFERENCE, "paper": PAPER}
    lens: ClassVar[bool] = False

    @classmethod
    def evals_per_iteration(cls, pop_size: int) -> int:
        """Attack batch + migration batch (+ 1 lens candidate for IBKA)."""
        return 2 * pop_size + int(cls.lens)

    def _run(self) -> Batch:
        o, rng, T = self.options, self.rng, max(self.max_iter, 1)
        r_run = rng.random() if o.r_per_run else 0.0  # the reference draws r before initialisation
        X = self._initial_population()
        if self.lens:
            self._diagnostics = {"lens_evaluations": 0, "lens_accepted": 0}
        F = yield X
        self._fitness = F
        yield ITERATION_END
        for t in range(1, self.max_iter + 1):
            leader = X[np.argmin(F)].copy()
            Y = self._attack(X, t / T, r_run)
            FY = yield Y
            self._greedy(X, F, Y, FY)
            if not o.frozen_leader:
                leader = X[np.argmin(F)].copy()
            Y = self._migrate(X, F, leader, r_run)
            FY = yield Y
            self._greedy(X, F, Y, FY)
            if self.lens:
                b = int(np.argmin(F))
                k = (1.0 + (t / T) ** 0.5) ** o.lens_power
                mid = self.upper + self.lower
                z = self._clip(mid / 2 + mid / (2 * k) - X[b] / k)
                fz = yield z[None, :]
                self._diagnostics["lens_evaluations"] += 1
                if fz[0] < F[b]:
                    X[b], F[b] = z, fz[0]
                    self._diagnostics["lens_accepted"] += 1
            yield ITERATION_END

    @staticmethod
    def _greedy(X: np.ndarray, F: np.ndarray, Y: np.ndarray, FY: np.ndarray) -> None:
        better = FY < F
        X[better] = Y[better]
        F[better] = FY[better]

    def _attack(self, X: np.ndarray, frac: float, r_run: float) -> np.ndarray:
        o, rng, shape = self.options, self.rng, X.shape
        n = o.n0 * np.exp(-2.0 * frac**2)
        if o.r_per_run:
            if o.p < r_run:
                factor: Any = 1.0 + np.sin(r_run)
            else:
                factor = 2.0 * rng.random(shape) - 1.0
        else:
            test, s, u = rng.random(shape), rng.random(shape), rng.random(shape)
            factor = np.where(o.p < test, 1.0 + np.sin(s), 2.0 * u - 1.0)
        return self._clip(X + n * factor * X)

    def _migrate(
        self, X: np.ndarray, F: np.ndarray, leader: np.ndarray, r_run: float
    ) -> np.ndarray:
        o, rng, (pop, dim) = self.options, self.rng, X.shape
        if o.partner_range_30:
            s = rng.integers(0, 30, size=pop) % pop
        else:
            s = rng.integers(0, pop, size=pop)
        r = r_run if o.r_per_run else rng.random((pop, dim))
        m = 2.0 * np.sin(r + np.pi / 2.0)
        C = rng.standard_cauchy((pop, dim) if o.cauchy_per_dimension else (pop, 1))
        ahead = (F < F[s])[:, None]
        return self._clip(np.where(ahead, X + C * (X - leader), X + C * (leader - m * X)))


@register("ibka")
class IBKA(BKA):
    """BKA plus lens opposition-based learning on the leader after migration (paper eqs. 22-23)."""

    Options: ClassVar[type] = IBKAOptions
    lens: ClassVar[bool] = True
