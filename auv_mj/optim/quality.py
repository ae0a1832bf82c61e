"""Quality table: median best fitness per algorithm x benchmark at equal evaluations.

``python -m auv_mj.optim.quality [--seeds 10] [--dim 5] [--evals 2000] [--workers 1]`` prints a
Markdown table; :func:`quality_table` returns it as a string. Every run uses the method's default
population size and ``max_evals = evals``; seeds are 0..seeds-1. The rows include BKA/IBKA with the
"paper" preset next to the default "reference" preset, WOA with the authors' code's scalar A, C
next to the paper's per-dimension ones, and uniform random search; the columns put
the shifted functions (optimum away from 0 and from the box centre) next to the unshifted ones
(optimum at the origin; Rosenbrock at 1), which shows BKA's pull towards the origin.
"""

from __future__ import annotations

import argparse
from collections.abc import Callable, Mapping, Sequence
from concurrent.futures import ProcessPoolExecutor
from typing import Any

import numpy as np

from auv_mj.optim.core import minimize
from auv_mj.optim.testfunctions import SHIFTED, UNSHIFTED, TestFunction

# (row label, method, options)
ROWS: tuple[tuple[str, str, Mapping[str, Any]], ...] = (
    ("ibka", "ibka", {}),
    ("bka", "bka", {}),
    ("ibka (paper preset)", "ibka", {"preset": "paper"}),
    ("bka (paper preset)", "bka", {"preset": "paper"}),
    ("woa (scalar A, C per whale)", "woa", {}),
    ("woa (A, C per dimension)", "woa", {"per_dimension": True}),
    ("pso", "pso", {}),
    ("ga", "ga", {}),
    ("gwo", "gwo", {}),
    ("cmaes", "cmaes", {}),
    ("de", "de", {}),
    ("random", "random", {}),
)
FUNCTIONS: tuple[Callable[[int], TestFunction], ...] = SHIFTED + UNSHIFTED


def _one(task: tuple[str, Mapping[str, Any], TestFunction, int, int]) -> float:
    method, options, f, seed, evals = task
    return minimize(
        f, f.bounds, method=method, options=dict(options), rng=seed, max_evals=evals
    ).fun


def quality_medians(
    seeds: int = 10,
    dim: int = 5,
    evals: int = 2000,
    rows: Sequence[tuple[str, str, Mapping[str, Any]]] = ROWS,
    functions: Sequence[Callable[[int], TestFunction]] = FUNCTIONS,
    workers: int = 1,
) -> dict[str, dict[str, float]]:
    """Median (over seeds 0..seeds-1) best fitness, ``{row label: {function name: median}}``."""
    fs = [make(dim) for make in functions]
    tasks = [(m, o, f, s, evals) for _, m, o in rows for f in fs for s in range(seeds)]
    if workers > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            best = list(pool.map(_one, tasks, chunksize=max(1, seeds)))
    else:
        best = [_one(t) for t in tasks]
    vals = np.array(best).reshape(len(rows), len(fs), seeds)
    med = np.median(vals, axis=2)
    return {
        label: {f.name: float(med[i, j]) for j, f in enumerate(fs)}
        for i, (label, _, _) in enumerate(rows)
    }


def format_table(medians: Mapping[str, Mapping[str, float]], baseline: str = "random") -> str:
    """Markdown table; the last column counts the shifted functions where a row beats
    ``baseline``."""
    names = list(next(iter(medians.values())))
    shifted = [n for n in names if n.startswith("shifted_")]
    head = "| algorithm | " + " | ".join(names) + f" | beats {baseline} (shifted) |"
    lines = [head, "|" + "---|" * (len(names) + 2)]
    base = medians.get(baseline)
    for label, row in medians.items():
        wins = (
            "-"
            if base is None or label == baseline
            else f"{sum(row[n] < base[n] for n in shifted)}/{len(shifted)}"
        )
        lines.append(f"| {label} | " + " | ".join(f"{row[n]:.3g}" for n in names) + f" | {wins} |")
    return "\n".join(lines)


def quality_table(seeds: int = 10, dim: int = 5, evals: int = 2000, workers: int = 1) -> str:
    """Run the benchmark and return the Markdown table (with a one-line header)."""
    med = quality_medians(seeds=seeds, dim=dim, evals=evals, workers=workers)
    intro = (
        f"Median best fitness over {seeds} seeds, dim {dim}, box [-5, 10]^{dim}, "
        f"{evals} evaluations per run (optimum f = 0)."
    )
    return intro + "\n\n" + format_table(med)


def main(argv: Sequence[str] | None = None) -> str:
    """Command-line entry point; prints and returns the table."""
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=10)
    ap.add_argument("--dim", type=int, default=5)
    ap.add_argument("--evals", type=int, default=2000)
    ap.add_argument("--workers", type=int, default=1, help="processes over runs")
    a = ap.parse_args(argv)
    table = quality_table(seeds=a.seeds, dim=a.dim, evals=a.evals, workers=a.workers)
    print(table)
    return table


if __name__ == "__main__":
    main()
