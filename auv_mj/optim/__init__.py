"""Metaheuristic optimisers with one ask/tell core and a scipy-like ``minimize`` driver.

Methods (``METHODS``): ibka, bka, woa, pso, ga, gwo, cmaes, de, random. See docs/optim.md.
"""

from auv_mj.optim.bka import BKA, IBKA, BKAOptions, IBKAOptions
from auv_mj.optim.core import (
    COORDS,
    ITERATION_END,
    METHODS,
    Algorithm,
    OptimizeResult,
    SearchSpace,
    minimize,
    schedule_length,
)
from auv_mj.optim.ga import GA, GAOptions
from auv_mj.optim.random_search import RandomSearch
from auv_mj.optim.reference import CMAES, DE, CMAESOptions, DEOptions
from auv_mj.optim.swarm import GWO, PSO, WOA, GWOOptions, PSOOptions, WOAOptions

__all__ = [
    "BKA",
    "CMAES",
    "COORDS",
    "DE",
    "GA",
    "GWO",
    "IBKA",
    "ITERATION_END",
    "METHODS",
    "PSO",
    "WOA",
    "Algorithm",
    "BKAOptions",
    "CMAESOptions",
    "DEOptions",
    "GAOptions",
    "GWOOptions",
    "IBKAOptions",
    "OptimizeResult",
    "PSOOptions",
    "RandomSearch",
    "SearchSpace",
    "WOAOptions",
    "minimize",
    "schedule_length",
]
