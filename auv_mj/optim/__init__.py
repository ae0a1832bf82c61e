"""Metaheuristic optimisers with one ask/tell core and a scipy-like ``minimize`` driver.

Methods (``METHODS``): ibka, bka, woa, pso, ga, gwo, cmaes, de, tpe, gp, random. See docs/optim.md.

Modules: ``space`` (SearchSpace), ``algorithm`` (ask/tell base class, registry), ``evaluate``
(batch evaluation / workers), ``result`` (OptimizeResult), ``core`` (the ``minimize`` driver),
one module per algorithm family, ``testfunctions`` and ``quality`` (benchmarks).
"""

from auv_mj.optim.algorithm import ITERATION_END, METHODS, Algorithm
from auv_mj.optim.bka import BKA, IBKA, BKAOptions, IBKAOptions
from auv_mj.optim.core import minimize, schedule_length, whole_iterations
from auv_mj.optim.ga import GA, GAOptions
from auv_mj.optim.gp import GP, GPOptions
from auv_mj.optim.random_search import RandomSearch
from auv_mj.optim.reference import CMAES, DE, CMAESOptions, DEOptions
from auv_mj.optim.result import OptimizeResult
from auv_mj.optim.space import COORDS, SearchSpace
from auv_mj.optim.swarm import GWO, PSO, WOA, GWOOptions, PSOOptions, WOAOptions
from auv_mj.optim.tpe import TPE, TPEOptions

__all__ = [
    "BKA",
    "CMAES",
    "COORDS",
    "DE",
    "GA",
    "GP",
    "GWO",
    "IBKA",
    "ITERATION_END",
    "METHODS",
    "PSO",
    "TPE",
    "WOA",
    "Algorithm",
    "BKAOptions",
    "CMAESOptions",
    "DEOptions",
    "GAOptions",
    "GPOptions",
    "GWOOptions",
    "IBKAOptions",
    "OptimizeResult",
    "PSOOptions",
    "RandomSearch",
    "TPEOptions",
    "SearchSpace",
    "WOAOptions",
    "minimize",
    "schedule_length",
    "whole_iterations",
]
