"""Closed-loop episodes: scenarios x controllers x plants -> traces, metrics, fitness."""

from auv_mj.closedloop.episode import EpisodeResult, LoopTrace, run_episode, run_episodes
from auv_mj.closedloop.options import (
    BASELINE_GAINS, Controller, LoopGains, MPCOptions, PlantOptions, baseline_controller, make_gains,
)

__all__ = [
    "BASELINE_GAINS", "Controller", "EpisodeResult", "LoopGains", "LoopTrace", "MPCOptions",
    "PlantOptions", "baseline_controller", "make_gains", "run_episode", "run_episodes",
]
