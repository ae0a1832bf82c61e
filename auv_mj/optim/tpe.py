"""Tree-structured Parzen estimator (``tpe``): Optuna's TPESampler through Optuna's ask/tell interface.

Iteration 0 asks ``pop`` trials, which Optuna's TPE draws at random (``n_startup_trials = pop``);
every later iteration asks a batch of ``pop`` trials before telling any of them. Within a batch
Optuna's *constant liar* (``constant_liar=True``) treats the trials still running as if they had
the worst value seen so far, so the ``pop`` candidates of one batch spread out instead of
repeating. Evaluations: ``pop`` initially and ``pop`` per iteration.

Distributions: a continuous dimension is a ``FloatDistribution`` over its internal interval (so a
"log" dimension is sampled log-uniformly in the user's coordinates); an integer dimension (the MPC
horizon Np) is an ``IntDistribution`` over its integer bounds, with ``log=True`` when its
coordinates are "log". Non-finite fitness is told as +inf (the worst value). The sampler's seed is
drawn from the run's Generator; Optuna's log messages are silenced below WARNING.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register


@dataclass(frozen=True)
class TPEOptions:
    """multivariate: one joint Parzen estimator over all dimensions (Falkner et al. 2018) instead
    of one per dimension. constant_liar: batch asking as described in the module docstring.
    n_ei_candidates: candidates drawn from the "good" estimator per trial (Optuna's 24)."""

    multivariate: bool = True
    constant_liar: bool = True
    n_ei_candidates: int = 24

    def __post_init__(self) -> None:
        if self.n_ei_candidates < 1:
            raise ValueError("option 'n_ei_candidates' must be >= 1")


@register("tpe")
class TPE(Algorithm):
    """Optuna's TPESampler, ``pop`` trials per batch; see the module docstring."""

    budget_independent: ClassVar[bool] = True

    Options: ClassVar[type] = TPEOptions

    def _distributions(self) -> dict[str, Any]:
        from optuna.distributions import FloatDistribution, IntDistribution

        sp = self.space
        out: dict[str, Any] = {}
        for i in range(self.dim):
            if sp.integrality[i]:
                out[f"x{i}"] = IntDistribution(
                    int(sp.user_lower[i]), int(sp.user_upper[i]), log=sp.coords[i] == "log"
                )
            else:
                out[f"x{i}"] = FloatDistribution(float(self.lower[i]), float(self.upper[i]))
        return out

    def _to_internal(self, params: dict[str, Any]) -> np.ndarray:
        """A trial's parameters (internal floats, user integers) as one internal point."""
        v = np.array([float(params[f"x{i}"]) for i in range(self.dim)])
        ints = self.space.integrality
        if not ints.any():
            return np.clip(v, self.lower, self.upper)
        user = self.space.to_user(np.where(ints, self.lower, v))
        user[ints] = v[ints]
        z = self.space.to_internal(user)
        z[~ints] = np.clip(v[~ints], self.lower[~ints], self.upper[~ints])
        return z

    def _run(self) -> Batch:
        import optuna

        optuna.logging.set_verbosity(optuna.logging.WARNING)
        o = self.options
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ExperimentalWarning of multivariate / constant_liar
            sampler = optuna.samplers.TPESampler(
                seed=int(self.rng.integers(2**32)),
                n_startup_trials=self.pop_size,
                multivariate=o.multivariate,
                constant_liar=o.constant_liar,
                n_ei_candidates=o.n_ei_candidates,
            )
        study = optuna.create_study(direction="minimize", sampler=sampler)
        dists = self._distributions()
        if self.x0 is not None:
            user = self.space.to_user(self.x0)
            study.enqueue_trial(
                {
                    name: int(user[i]) if self.space.integrality[i] else float(self.x0[i])
                    for i, name in enumerate(dists)
                }
            )
        for _ in range(self.max_iter + 1):
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                trials = [study.ask(dists) for _ in range(self.pop_size)]
            Z = np.array([self._to_internal(t.params) for t in trials])
            F = yield Z
            for trial, f in zip(trials, F):
                study.tell(trial, float(f))  # +inf for non-finite (the base class's rule)
            self._fitness = F
            yield ITERATION_END
