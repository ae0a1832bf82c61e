"""Quality: every algorithm beats uniform random search at equal evaluations (median, 10 seeds)."""

from __future__ import annotations

import numpy as np
import pytest

from auv_mj.optim import METHODS, minimize
from auv_mj.optim.quality import format_table, quality_medians, quality_table
from auv_mj.optim.testfunctions import BOX, SHIFTED, default_shift

DIM, EVALS, SEEDS = 5, 2000, 10
# Bayesian optimisers are built for small budgets (their overhead grows with the data): 100
# evaluations, 5 seeds
MODEL_BASED, BO_EVALS, BO_SEEDS = ("gp", "tpe"), 100, 5


def _median(method: str, make, evals: int = EVALS, seeds: int = SEEDS,
            options: dict | None = None) -> float:
    f = make(DIM)
    return float(
        np.median(
            [minimize(f, f.bounds, method=method, rng=s, max_evals=evals, options=options).fun
             for s in range(seeds)]
        )
    )


@pytest.fixture(scope="module")
def random_medians() -> dict[str, float]:
    return {make.__name__: _median("random", make) for make in SHIFTED}


@pytest.fixture(scope="module")
def random_medians_small_budget() -> dict[str, float]:
    return {make.__name__: _median("random", make, BO_EVALS, BO_SEEDS) for make in SHIFTED}


def test_shift_away_from_origin_and_centre() -> None:
    o = default_shift(DIM)
    centre = np.full(DIM, sum(BOX) / 2)
    assert np.all((o > BOX[0]) & (o < BOX[1]))
    assert np.linalg.norm(o) > 5 and np.linalg.norm(o - centre) > 5


@pytest.mark.slow
@pytest.mark.parametrize("make", SHIFTED, ids=lambda m: m.__name__)
@pytest.mark.parametrize("method", sorted(set(METHODS) - {"random", "woa", *MODEL_BASED}) + [
    "woa_per_dimension"])
def test_beats_random_search(method: str, make, random_medians: dict[str, float]) -> None:
    """Every method but the original per-whale WOA, which measurably does not (docs/optim.md);
    its per-dimension variant is tested instead."""
    options = {"per_dimension": True} if method == "woa_per_dimension" else None
    med = _median(method.removesuffix("_per_dimension"), make, options=options)
    assert med < random_medians[make.__name__], (method, make.__name__, med)


@pytest.mark.slow
@pytest.mark.parametrize("make", SHIFTED, ids=lambda m: m.__name__)
@pytest.mark.parametrize("method", MODEL_BASED)
def test_bayesian_beats_random_search_at_100_evaluations(
    method: str, make, random_medians_small_budget: dict[str, float]
) -> None:
    med = _median(method, make, BO_EVALS, BO_SEEDS)
    assert med < random_medians_small_budget[make.__name__], (method, make.__name__, med)


def test_quality_table_smoke() -> None:
    table = quality_table(seeds=2, dim=3, evals=120)
    lines = table.splitlines()
    assert "| algorithm |" in table and "shifted_rastrigin" in table
    assert sum(line.startswith("| bka") for line in lines) == 2
    rows = (("bka", "bka", {}), ("random", "random", {}))
    med = quality_medians(seeds=2, dim=3, evals=100, rows=rows, functions=SHIFTED[:1])
    # the medians are those of independent minimize calls with seeds 0 and 1
    f = SHIFTED[0](3)
    for label in ("bka", "random"):
        direct = [minimize(f, f.bounds, method=label, rng=s, max_evals=100).fun for s in (0, 1)]
        assert med[label] == {f.name: float(np.median(direct))}


def test_format_table_counts_wins_on_shifted_functions_only() -> None:
    """Known answers: a row wins where its median is strictly below the baseline's."""
    med = {"a": {"shifted_x": 1.0, "shifted_y": 5.0, "plain": 0.0},
           "b": {"shifted_x": 3.0, "shifted_y": 3.0, "plain": 9.0},
           "random": {"shifted_x": 2.0, "shifted_y": 3.0, "plain": 1.0}}
    rows = {line.split("|")[1].strip(): line.split("|")[-2].strip()
            for line in format_table(med).splitlines()[2:]}
    assert rows == {"a": "1/2", "b": "0/2", "random": "-"}  # ties (b on y) are not wins
