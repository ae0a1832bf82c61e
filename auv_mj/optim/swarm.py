"""Swarm baselines as their original papers define them: PSO, WOA, GWO.

All three evaluate ``pop`` candidates initially and ``pop`` per iteration, move the whole population
synchronously (every move of iteration t uses the positions of iteration t - 1), clip positions to
the box, and use no greedy selection (WOA, GWO) beyond what the paper defines (PSO's personal
bests). Iterations are t = 1..T; the linear schedules use ``(t - 1) / T`` as the authors' codes do
(their loop counter starts at 0), so a decreases from 2 to 2/T and never reaches 0.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar

import numpy as np

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register


@dataclass(frozen=True)
class PSOOptions:
    """PSO with linearly decreasing inertia (Shi & Eberhart 1998).

    w_start, w_end: inertia weight, linear from w_start (first iteration) to w_end (last).
    c1, c2: cognitive and social acceleration constants.
    vmax_fraction: velocity clamp per dimension, as a fraction of the box width (also the range of
        the uniform initial velocities). The papers tie Vmax to the dynamic range; 0.2 is our
        choice.
    absorb: on hitting a bound, set that velocity component to 0 (positions are always clipped).
    """

    w_start: float = 0.9
    w_end: float = 0.4
    c1: float = 2.0
    c2: float = 2.0
    vmax_fraction: float = 0.2
    absorb: bool = True

    def __post_init__(self) -> None:
        if self.vmax_fraction <= 0:
            raise ValueError("option 'vmax_fraction' must be > 0")


@register("pso")
class PSO(Algorithm):
    """Global-best PSO: v = w v + c1 r1 (pbest - x) + c2 r2 (gbest - x), r1, r2 per dimension;
    gbest is updated once per iteration (synchronous)."""

    Options: ClassVar[type] = PSOOptions

    def _run(self) -> Batch:
        o, rng, T = self.options, self.rng, self.max_iter
        X = self._initial_population()
        vmax = o.vmax_fraction * (self.upper - self.lower)
        V = rng.uniform(-vmax, vmax, size=X.shape)
        F = yield X
        self._fitness = F
        P, PF = X.copy(), F.copy()
        yield ITERATION_END
        for t in range(1, T + 1):
            w = o.w_start - (o.w_start - o.w_end) * (t - 1) / max(T - 1, 1)
            g = P[np.argmin(PF)]
            r1, r2 = rng.random(X.shape), rng.random(X.shape)
            V = np.clip(w * V + o.c1 * r1 * (P - X) + o.c2 * r2 * (g - X), -vmax, vmax)
            moved = X + V
            X = self._clip(moved)
            if o.absorb:
                V[X != moved] = 0.0
            F = yield X
            self._fitness = F
            better = F < PF
            P[better], PF[better] = X[better], F[better]
            yield ITERATION_END


@dataclass(frozen=True)
class WOAOptions:
    """Whale optimisation algorithm (Mirjalili & Lewis 2016).

    a_start: a decreases linearly from a_start; A = 2 a r1 - a, C = 2 r2.
    b: spiral shape constant. p_spiral: probability of the spiral move (paper 0.5).
    per_dimension: False (default): one scalar A and C per whale, the original form (the paper's
        pseudo-code tests one |A| < 1 per whale, and the authors' MATLAB code draws scalars). Every
        move then shifts all coordinates with the same sign, which stalls the search away from the
        origin (measured: worse than random search on shifted functions, docs/optim.md). True: A
        and C drawn per dimension and |A| < 1 tested per dimension, a reading of eqs. 2.3-2.4 with r
        a random vector; the named variant ``{name: woa, options: {per_dimension: true}}``.
    """

    a_start: float = 2.0
    b: float = 1.0
    p_spiral: float = 0.5
    per_dimension: bool = False


@register("woa")
class WOA(Algorithm):
    """WOA: with prob. 1 - p_spiral encircle (|A| < 1: the leader, else a random whale)
    x = X_ref - A |C X_ref - x|; otherwise spiral x = |L - x| e^(b l) cos(2 pi l) + L, l ~ U[-1, 1].
    The leader is the best solution found so far."""

    Options: ClassVar[type] = WOAOptions

    def _run(self) -> Batch:
        o, rng, pop, dim, T = self.options, self.rng, self.pop_size, self.dim, self.max_iter
        X = self._initial_population()
        F = yield X
        self._fitness = F
        i = int(np.argmin(F))
        L, LF = X[i].copy(), F[i]
        yield ITERATION_END
        shape = (pop, dim) if o.per_dimension else (pop, 1)
        for t in range(1, T + 1):
            a = o.a_start * (1.0 - (t - 1) / T)
            A = 2.0 * a * rng.random(shape) - a
            C = 2.0 * rng.random(shape)
            p = rng.random(pop)
            l_ = rng.uniform(-1.0, 1.0, size=(pop, 1))
            partner = X[rng.integers(0, pop, size=pop)]
            ref = np.where(np.abs(A) < 1.0, L, partner)
            encircle = ref - A * np.abs(C * ref - X)
            spiral = np.abs(L - X) * np.exp(o.b * l_) * np.cos(2.0 * np.pi * l_) + L
            X = self._clip(np.where((p < 1.0 - o.p_spiral)[:, None], encircle, spiral))
            F = yield X
            self._fitness = F
            i = int(np.argmin(F))
            if F[i] < LF:
                L, LF = X[i].copy(), F[i]
            yield ITERATION_END


@dataclass(frozen=True)
class GWOOptions:
    """Grey wolf optimiser (Mirjalili et al. 2014). a_start: a decreases linearly from a_start."""

    a_start: float = 2.0


@register("gwo")
class GWO(Algorithm):
    """GWO: alpha, beta, delta = the three best solutions found so far; each proposes
    X_k = Leader_k - A_k |C_k Leader_k - x| (A = 2 a r1 - a, C = 2 r2 per dimension); x = mean."""

    Options: ClassVar[type] = GWOOptions
    min_pop_size: ClassVar[int] = 3

    def _run(self) -> Batch:
        o, rng, pop, dim, T = self.options, self.rng, self.pop_size, self.dim, self.max_iter
        X = self._initial_population()
        F = yield X
        self._fitness = F
        order = np.argsort(F, kind="stable")[:3]
        LX, LF = X[order].copy(), F[order].copy()
        yield ITERATION_END
        for t in range(1, T + 1):
            a = o.a_start * (1.0 - (t - 1) / T)
            A = 2.0 * a * rng.random((3, pop, dim)) - a
            C = 2.0 * rng.random((3, pop, dim))
            leaders = LX[:, None, :]
            X = self._clip(np.mean(leaders - A * np.abs(C * leaders - X[None]), axis=0))
            F = yield X
            self._fitness = F
            allX, allF = np.concatenate([LX, X]), np.concatenate([LF, F])
            order = np.argsort(allF, kind="stable")[:3]
            LX, LF = allX[order], allF[order]
            yield ITERATION_END
