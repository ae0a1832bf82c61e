"""Uniform random search: the baseline every algorithm must beat at equal evaluations.

Each iteration (and iteration 0) draws ``pop`` points uniformly in the internal box (so with "log"
coordinates the sampling is log-uniform). Evaluations: ``pop`` initially and ``pop`` per iteration.
"""

from __future__ import annotations

from typing import ClassVar

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register


@register("random")
class RandomSearch(Algorithm):
    """Uniform random sampling of the internal box, ``pop`` points per iteration."""

    budget_independent: ClassVar[bool] = True

    def _run(self) -> Batch:
        F = yield self._initial_population()
        self._fitness = F
        yield ITERATION_END
        for _ in range(self.max_iter):
            self._fitness = yield self._uniform(self.pop_size)
            yield ITERATION_END
