"""Gymnasium environments of the closed loop (``import auv_mj.gym`` registers them).

========================  =======================================================================
id                        scenario
========================  =======================================================================
``auv_mj/Heading-v0``     the heading step (``heading``; 10 deg at 5 m/s, 30 s)
``auv_mj/Depth-v0``       the feasible depth sine (``depth_feasible``; 10 m, 0.025 Hz, 5 m/s, 80 s)
========================  =======================================================================

``gymnasium.make("auv_mj/Heading-v0", plant="mujoco", speed=1.8288, current=(0, 0.3, 0),
noise=None, vehicle=None, preview=10)``; ``gymnasium.make_vec(ID, num_envs=N,
vectorization_mode="vector_entry_point")`` gives :class:`AuvLoopVectorEnv` (the population in one
plant). Any other scenario: ``AuvLoopEnv(scenario=NAME_OR_SCENARIO, ...)``. Spaces, reward,
termination and seeding: :mod:`auv_mj.gym.env` and :mod:`auv_mj.gym.core`.
"""

from __future__ import annotations

import gymnasium

from auv_mj.gym.env import AuvLoopEnv, AuvLoopVectorEnv, make_setup

__all__ = ["ENV_IDS", "AuvLoopEnv", "AuvLoopVectorEnv", "make_setup"]

#: The registered ids and their scenarios.
ENV_IDS = {"auv_mj/Heading-v0": "heading", "auv_mj/Depth-v0": "depth_feasible"}

for _id, _scenario in ENV_IDS.items():
    if _id not in gymnasium.registry:
        gymnasium.register(id=_id, entry_point="auv_mj.gym.env:AuvLoopEnv",
                           vector_entry_point="auv_mj.gym.env:AuvLoopVectorEnv",
                           kwargs={"scenario": _scenario}, disable_env_checker=False)
