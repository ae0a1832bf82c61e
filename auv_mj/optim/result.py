"""Result of :func:`auv_mj.optim.minimize` and its JSON form."""

from __future__ import annotations

from dataclasses import asdict, dataclass, field
from typing import Any

import numpy as np

from auv_mj.outputs import plain_json


@dataclass
class OptimizeResult:
    """Result of :func:`minimize` (also passed, in progress, to the callback).

    ``x`` is in user coordinates (integer dims exact), ``fun = inf`` if no evaluation was finite.
    ``history[i]`` has ``nit``, ``nfev_so_far``, ``best_so_far``, ``population_fitness`` and
    ``complete`` (False only for a final iteration cut short by ``max_evals``).
    ``timing`` holds wall-clock seconds: ``optimizer_s`` spent in the algorithm's ask/tell (its
    own overhead, e.g. fitting a Gaussian process; excludes evaluations) and ``evaluation_s``
    spent evaluating ``func``. It is the only field that differs between runs with the same seed.
    ``improvements`` lists ``[n, f]`` for every evaluation n (1-based count) whose value f beat
    every earlier one: the exact best-so-far after any number of evaluations, also inside an
    iteration (the history only records iteration ends).
    """

    x: np.ndarray
    fun: float
    nfev: int
    nit: int
    history: list[dict[str, Any]]
    message: str
    success: bool
    method: str
    options: dict[str, Any]
    pop_size: int = 0
    max_iter: int = 0
    max_evals: int | None = None
    seed: int | None = None
    space: dict[str, Any] = field(default_factory=dict)
    diagnostics: dict[str, Any] = field(default_factory=dict)  # algorithm-specific counters
    timing: dict[str, float] = field(default_factory=dict)  # wall-clock seconds, see above
    # [evaluation count, best so far] at every evaluation that improved on the best so far
    improvements: list[list[float]] = field(default_factory=list)

    def to_dict(self) -> dict[str, Any]:
        """JSON-serialisable dict; non-finite floats (inf) become None."""
        return plain_json(asdict(self))
