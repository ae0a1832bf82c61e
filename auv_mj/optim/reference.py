"""Reference optimisers: CMA-ES (pycma, ask/tell) and differential evolution (scipy's defaults).

CMA-ES: ``pop`` (pycma's popsize; default pycma's 4 + floor(3 ln dim)) candidates per generation;
the first generation is iteration 0, so evaluations are ``pop`` initially and ``pop`` per iteration.
The search runs in the internal box with pycma's BoundTransform boundary handler; sigma0 is a
fraction of the box width per dimension (pycma ``CMA_stds``). x0 (default: uniform in the box, drawn
from the run's Generator). pycma's own ``seed`` option seeds NumPy's *global* legacy RNG; instead we
hand pycma a ``randn`` drawing from the run's Generator (``seed`` = nan so pycma touches no global
state), which makes runs reproducible and independent of other code. When pycma's termination
criteria fire (tolfun, tolx, ...), the default restarts it from a new uniform x0 with the same
popsize so the budget is always spent and counts stay exact; ``restart=False`` stops the run
instead.

DE: DE/best/1/bin or DE/rand/1/bin exactly as ``scipy.optimize.differential_evolution`` does it with
``updating='deferred'`` (its mode for parallel workers): Latin-hypercube initialisation, the
mutation factor dithered uniformly in [0.5, 1) once per generation, recombination 0.7 with one
forced mutant gene, out-of-box trial components re-drawn uniformly in the box, a trial replaces its
target if not worse (<=). Differences from scipy: no final L-BFGS-B polish and no ``tol``
convergence stop (the budget decides), and it works in the internal box rather than scipy's [0, 1]
scaling (equivalent: the operators are affine-equivariant). Default pop = 15 dim (scipy's
``popsize=15`` multiplier). Evaluations: ``pop`` initially, ``pop`` per generation.
"""

from __future__ import annotations

import math
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any, ClassVar

import cma
import numpy as np

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register


@dataclass(frozen=True)
class CMAESOptions:
    """sigma0: initial step size as a fraction of the box width per dimension.
    restart: restart pycma when its termination criteria fire (else stop the run)."""

    sigma0: float = 0.3
    restart: bool = True

    def __post_init__(self) -> None:
        if self.sigma0 <= 0:
            raise ValueError("option 'sigma0' must be > 0")


@register("cmaes")
class CMAES(Algorithm):
    """CMA-ES via pycma's ask/tell interface; see the module docstring."""

    budget_independent: ClassVar[bool] = True

    Options: ClassVar[type] = CMAESOptions

    @classmethod
    def default_pop_size(cls, dim: int) -> int:
        """pycma's default population size, 4 + floor(3 ln dim)."""
        return 4 + int(3 * math.log(dim))

    def _new_es(self, x0: np.ndarray) -> Any:
        opts = {
            "bounds": [self.lower.tolist(), self.upper.tolist()],
            "popsize": self.pop_size,
            "CMA_stds": (self.upper - self.lower).tolist(),
            "seed": np.nan,
            "randn": lambda *shape: self.rng.standard_normal(shape),
            "verbose": -9,
            "verb_log": 0,
            "verb_disp": 0,
            "maxiter": np.inf,
            "maxfevals": np.inf,
        }
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            return cma.CMAEvolutionStrategy(x0.tolist(), self.options.sigma0, opts)

    def _run(self) -> Batch:
        self.restarts = 0
        x0 = self._uniform(1)[0] if self.x0 is None else self.x0
        es = self._new_es(x0)
        for _ in range(self.max_iter + 1):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                sols = es.ask()
            X = self._clip(np.array(sols, dtype=float))
            F = yield X
            self._fitness = F
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                es.tell(sols, F.tolist())
                stop = es.stop()
            if stop:
                if not self.options.restart:
                    self._stop_reason = f"pycma termination {dict(stop)}"
                else:
                    self.restarts += 1
                    es = self._new_es(self._uniform(1)[0])
            yield ITERATION_END


@dataclass(frozen=True)
class DEOptions:
    """strategy: "best1bin" (scipy's default) or "rand1bin". mutation: F, a number or a (lo, hi)
    dithering range (default (0.5, 1.0)). recombination: CR (0.7).
    init: "latinhypercube" or "random"."""

    strategy: str = "best1bin"
    mutation: Any = (0.5, 1.0)
    recombination: float = 0.7
    init: str = "latinhypercube"

    def __post_init__(self) -> None:
        if self.strategy not in _STRATEGIES:
            raise ValueError(f"option 'strategy' must be one of {sorted(_STRATEGIES)}")
        if self.init not in _INITS:
            raise ValueError(f"option 'init' must be one of {sorted(_INITS)}")
        m = self.mutation
        ok = isinstance(m, (int, float)) and not isinstance(m, bool) and 0 <= m <= 2
        if isinstance(m, (tuple, list)) and len(m) == 2:
            ok = all(isinstance(v, (int, float)) and 0 <= v <= 2 for v in m) and m[0] <= m[1]
            object.__setattr__(self, "mutation", (float(m[0]), float(m[1])))
        if not ok:
            raise ValueError(
                "option 'mutation' must be a number in [0, 2] or a (lo, hi) pair in [0, 2]"
            )
        if not 0.0 <= self.recombination <= 1.0:
            raise ValueError("option 'recombination' must be in [0, 1]")


def _best1(X: np.ndarray, best: int, idx: np.ndarray, scale: float) -> np.ndarray:
    return X[best] + scale * (X[idx[:, 0]] - X[idx[:, 1]])


def _rand1(X: np.ndarray, best: int, idx: np.ndarray, scale: float) -> np.ndarray:
    return X[idx[:, 0]] + scale * (X[idx[:, 1]] - X[idx[:, 2]])


_STRATEGIES: dict[str, tuple[Callable[..., np.ndarray], int]] = {
    "best1bin": (_best1, 2),
    "rand1bin": (_rand1, 3),
}


def _lhs(rng: np.random.Generator, n: int, dim: int) -> np.ndarray:
    """scipy's Latin hypercube in [0, 1): one point per stratum and dimension, strata permuted."""
    samples = rng.uniform(size=(n, dim)) / n + np.linspace(0.0, 1.0, n, endpoint=False)[:, None]
    out = np.empty_like(samples)
    for j in range(dim):
        out[:, j] = samples[rng.permutation(n), j]
    return out


_INITS: dict[str, Callable[[np.random.Generator, int, int], np.ndarray]] = {
    "latinhypercube": _lhs,
    "random": lambda rng, n, dim: rng.random((n, dim)),
}


@register("de")
class DE(Algorithm):
    """Differential evolution with scipy's defaults (deferred updating); see the module doc."""

    budget_independent: ClassVar[bool] = True

    Options: ClassVar[type] = DEOptions
    min_pop_size: ClassVar[int] = 4

    @classmethod
    def default_pop_size(cls, dim: int) -> int:
        """scipy's default: popsize multiplier 15 -> 15 * dim individuals."""
        return 15 * dim

    def _run(self) -> Batch:
        o, rng, pop, dim = self.options, self.rng, self.pop_size, self.dim
        lo, width = self.lower, self.upper - self.lower
        mutate, n_samples = _STRATEGIES[o.strategy]
        X = lo + _INITS[o.init](rng, pop, dim) * width
        if self.x0 is not None:
            X[0] = self.x0
        F = yield X
        self._fitness = F
        yield ITERATION_END
        rows = np.arange(pop)
        for _ in range(self.max_iter):
            m = o.mutation
            scale = rng.uniform(m[0], m[1]) if isinstance(m, tuple) else m
            # distinct partners, none equal to the target: a random order of the other pop - 1
            idx = np.argsort(rng.random((pop, pop - 1)), axis=1)[:, :n_samples]
            idx += idx >= rows[:, None]
            bprime = mutate(X, int(np.argmin(F)), idx, scale)
            fill = rng.integers(0, dim, size=pop)
            cross = rng.random((pop, dim)) < o.recombination
            cross[rows, fill] = True
            trial = np.where(cross, bprime, X)
            out = (trial < self.lower) | (trial > self.upper)
            trial[out] = (lo + rng.random((pop, dim)) * width)[out]
            FT = yield trial
            accept = FT <= F
            X[accept], F[accept] = trial[accept], FT[accept]
            yield ITERATION_END
