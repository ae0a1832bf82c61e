"""A policy for the heading loop as the Gymnasium environments and the ``policy`` family see it.

The observation (``auv_mj/Heading-v0``, default preview 10): ``[v, r, psi, e_1 .. e_10]`` with
``e_j = psi_ref(t_{k+j}) - psi`` (SI: m/s, rad/s, rad); the action: the rudder command in [-1, 1]
of the fin limit (20 deg). Any callable obs -> action works the same way, e.g. a trained network.

    python examples/heading_policy.py      # one episode in the env; the same through run_episodes
    auv-mj evaluate --scenario heading --controller policy --policy examples.heading_policy:heading_pd
"""

import math

import numpy as np

KP, KD = 2.0, 4.0  # rad of rudder per rad of heading error, per rad/s of yaw rate
LIMIT = math.radians(20.0)  # the fin limit the action is scaled to


def heading_pd(obs):
    """A PD on the first previewed heading error, derivative on the measured yaw rate."""
    r, error = obs[1], obs[3]
    return [float(np.clip(-(KP * error - KD * r) / LIMIT, -1.0, 1.0))]  # a positive rudder turns to port


if __name__ == "__main__":
    import gymnasium

    import auv_mj.gym  # noqa: F401  (registers auv_mj/Heading-v0, auv_mj/Depth-v0)
    from auv_mj.closedloop import Controller, run_episodes
    from auv_mj.closedloop.families import get_family

    env = gymnasium.make("auv_mj/Heading-v0", plant="mujoco")
    obs, _ = env.reset(seed=0)
    ret, done = 0.0, False
    while not done:
        obs, reward, terminated, truncated, _ = env.step(np.array(heading_pd(obs), dtype=np.float32))
        ret += reward
        done = terminated or truncated
    env.close()
    setup = auv_mj.gym.make_setup("heading", plant="mujoco")
    ctrl = Controller({"steering": get_family("policy").make(
        "steering", {"policy": "examples.heading_policy:heading_pd"})}, "policy")
    (ep,) = run_episodes(setup[0], [ctrl], plant=setup[1])
    print(f"env return {ret:.6f}; run_episodes fitness {ep.fitness:.6f}")
