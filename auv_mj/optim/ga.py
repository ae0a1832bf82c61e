"""Real-coded genetic algorithm (Deb's operators): binary tournament, SBX, polynomial mutation,
elitist (mu + lambda) survival.

Per generation: ``pop`` parents are picked by tournaments (``tournament_size`` random individuals,
the fittest wins, ties to the first drawn), paired (1st with 2nd, ...), each pair crossed with
probability ``crossover_prob`` by simulated binary crossover (Deb & Agrawal 1995; bounded form and
per-variable probability 0.5 as in Deb's NSGA-II code), every offspring variable mutated with
probability ``mutation_prob`` (default 1/dim) by bounded polynomial mutation (Deb & Goyal 1996,
as in the NSGA-II code). The ``pop`` offspring are evaluated and the best ``pop`` of parents +
offspring survive (stable sort: parents win ties). Evaluations: ``pop`` initially, ``pop`` per
generation.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register

_EPS = 1e-14


@dataclass(frozen=True)
class GAOptions:
    """crossover_prob (0.9), eta_c (SBX index, 15), mutation_prob (None -> 1/dim), eta_m (20),
    tournament_size (2 = binary tournament)."""

    crossover_prob: float = 0.9
    eta_c: float = 15.0
    mutation_prob: float | None = None
    eta_m: float = 20.0
    tournament_size: int = 2

    def __post_init__(self) -> None:
        if not 0.0 <= self.crossover_prob <= 1.0:
            raise ValueError("option 'crossover_prob' must be in [0, 1]")
        if self.mutation_prob is not None and not (
            isinstance(self.mutation_prob, (int, float)) and 0.0 <= self.mutation_prob <= 1.0
        ):
            raise ValueError("option 'mutation_prob' must be None or a number in [0, 1]")
        if self.eta_c < 0 or self.eta_m < 0:
            raise ValueError("options 'eta_c' and 'eta_m' must be >= 0")
        if self.tournament_size < 1:
            raise ValueError("option 'tournament_size' must be >= 1")


def _sbx_betaq(beta: np.ndarray, u: np.ndarray, eta: float) -> np.ndarray:
    alpha = 2.0 - beta ** -(eta + 1.0)
    e = 1.0 / (eta + 1.0)
    return np.where(u <= 1.0 / alpha, (u * alpha) ** e, (1.0 / (2.0 - u * alpha)) ** e)


def sbx(
    P1: np.ndarray,
    P2: np.ndarray,
    lo: np.ndarray,
    hi: np.ndarray,
    prob: float,
    eta: float,
    rng: np.random.Generator,
) -> tuple[np.ndarray, np.ndarray]:
    """Bounded simulated binary crossover of parent rows P1[i], P2[i]; returns two offspring."""
    n, dim = P1.shape
    do_pair = rng.random(n) < prob
    do_var = rng.random((n, dim)) < 0.5
    u = rng.random((n, dim))
    swap = rng.random((n, dim)) < 0.5
    y1, y2 = np.minimum(P1, P2), np.maximum(P1, P2)
    cross = do_pair[:, None] & do_var & (y2 - y1 > _EPS)
    d = np.where(cross, y2 - y1, 1.0)
    bq1 = _sbx_betaq(1.0 + 2.0 * (y1 - lo) / d, u, eta)
    bq2 = _sbx_betaq(1.0 + 2.0 * (hi - y2) / d, u, eta)
    c1 = np.clip(0.5 * (y1 + y2 - bq1 * d), lo, hi)
    c2 = np.clip(0.5 * (y1 + y2 + bq2 * d), lo, hi)
    o1 = np.where(cross, np.where(swap, c2, c1), P1)
    o2 = np.where(cross, np.where(swap, c1, c2), P2)
    return o1, o2


def polynomial_mutation(
    X: np.ndarray, lo: np.ndarray, hi: np.ndarray, prob: float, eta: float, rng: np.random.Generator
) -> np.ndarray:
    """Bounded polynomial mutation of each entry with probability ``prob``."""
    mutate = rng.random(X.shape) < prob
    u = rng.random(X.shape)
    width = hi - lo
    d1, d2 = (X - lo) / width, (hi - X) / width
    e = 1.0 / (eta + 1.0)
    low = u < 0.5
    val_lo = 2.0 * u + (1.0 - 2.0 * u) * (1.0 - d1) ** (eta + 1.0)
    val_hi = 2.0 * (1.0 - u) + 2.0 * (u - 0.5) * (1.0 - d2) ** (eta + 1.0)
    dq = np.where(low, np.abs(val_lo) ** e - 1.0, 1.0 - np.abs(val_hi) ** e)
    return np.where(mutate, np.clip(X + dq * width, lo, hi), X)


@register("ga")
class GA(Algorithm):
    """Real-coded GA; see the module docstring."""

    budget_independent: ClassVar[bool] = True

    Options: ClassVar[type] = GAOptions

    def _run(self) -> Batch:
        o, rng, pop, dim = self.options, self.rng, self.pop_size, self.dim
        pm = 1.0 / dim if o.mutation_prob is None else float(o.mutation_prob)
        pairs = -(-pop // 2)
        X = self._initial_population()
        F = yield X
        self._fitness = F
        yield ITERATION_END
        for _ in range(self.max_iter):
            cand = rng.integers(0, pop, size=(2 * pairs, o.tournament_size))
            winners = cand[np.arange(2 * pairs), np.argmin(F[cand], axis=1)]
            o1, o2 = sbx(
                X[winners[0::2]],
                X[winners[1::2]],
                self.lower,
                self.upper,
                o.crossover_prob,
                o.eta_c,
                rng,
            )
            kids = np.empty((2 * pairs, dim))
            kids[0::2], kids[1::2] = o1, o2
            kids = polynomial_mutation(kids[:pop], self.lower, self.upper, pm, o.eta_m, rng)
            FK = yield kids
            allX, allF = np.concatenate([X, kids]), np.concatenate([F, FK])
            keep = np.argsort(allF, kind="stable")[:pop]
            X, F = allX[keep], allF[keep]
            self._fitness = F
            yield ITERATION_END
