"""Gymnasium environments and the policy family: the env checker; a fixed action sequence gives the
trajectory of ``run_episodes`` with a controller that replays it; the vector env equals N single
envs; the return is minus the episode's fitness; the policy family through the CLI."""

from __future__ import annotations

import dataclasses
import json
import math

import numpy as np
import pytest

gymnasium = pytest.importorskip("gymnasium")

from auv_mj.closedloop import Controller, PlantOptions, run_episodes  # noqa: E402
from auv_mj.closedloop.families import get_family  # noqa: E402
from auv_mj.errors import InputError  # noqa: E402
from auv_mj.gym import AuvLoopEnv, AuvLoopVectorEnv, make_setup  # noqa: E402
from auv_mj.scenarios import PLANES, preset  # noqa: E402


class Replay:
    """A policy replaying a fixed action sequence and keeping the observations it was given."""

    def __init__(self, actions):
        self.actions, self.k, self.seen = actions, 0, []

    def reset(self):
        self.k, self.seen = 0, []

    def __call__(self, obs):
        self.seen.append(np.array(obs))
        a = self.actions[self.k]
        self.k += 1
        return a


def _short(name: str, duration: float) -> object:
    return dataclasses.replace(preset(name), duration=duration)


def _actions(n_steps: int, seed: int, amplitude: float = 0.3) -> np.ndarray:
    """A smooth random action sequence (float32, as the action space)."""
    rng = np.random.default_rng(seed)
    return (amplitude * np.sin(np.cumsum(rng.normal(0.0, 0.2, n_steps)))).astype(np.float32)


def _rollout(env, actions):
    obs, _ = env.reset(seed=7)
    observations, rewards, states = [obs], [], [env.states()]
    for a in actions:
        obs, r, term, trunc, _ = env.step(np.array([a], dtype=np.float32))
        observations.append(obs)
        rewards.append(r)
        states.append(env.states())
        if term or trunc:
            break
    return np.array(observations), np.array(rewards), states, term, trunc


@pytest.mark.parametrize("env_id", ["auv_mj/Heading-v0", "auv_mj/Depth-v0"])
def test_env_checker_passes(env_id):
    from gymnasium.utils.env_checker import check_env

    env = gymnasium.make(env_id)
    check_env(env.unwrapped, skip_render_check=True)
    env.close()


def test_env_checker_passes_on_the_mujoco_plant_with_noise():
    from gymnasium.utils.env_checker import check_env

    env = AuvLoopEnv(_short("heading", 3.0), plant="mujoco",
                     noise={"steering": [0.01, 0.001, 0.002]})
    check_env(env, skip_render_check=True)
    env.close()


@pytest.mark.parametrize("scenario,kind,options", [
    ("heading", "linear", {}),
    ("depth_feasible", "linear", {"noise": {"diving": [0.01, 0.001, 0.002, 0.05]},
                                  "input_delay": 2}),
    ("heading", "mujoco", {"current": (0.0, 0.3, 0.0), "noise": {"steering": [0.01, 0.001, 0.002]},
                           "input_delay": 1}),
])
def test_fixed_actions_replay_the_closed_loop(scenario, kind, options):
    sc = _short(scenario, 8.0)
    plane = sc.planes[0]
    actions = _actions(sc.n_steps, 3)
    env = AuvLoopEnv(sc, plant=kind, **options)
    obs, rewards, states, term, trunc = _rollout(env, actions)
    env.close()
    assert trunc and not term and len(rewards) == sc.n_steps

    _, plant = make_setup(sc, plant=kind, **options)
    replay = Replay(actions)
    ctrl = Controller({plane: get_family("policy").make(plane, {"policy": replay})}, "policy")
    (ep,) = run_episodes(sc, [ctrl], plant=dataclasses.replace(plant, noise_seed=7))
    assert not ep.diverged
    lp = ep.loops[plane]
    # the same true states, commands and observations, sample by sample
    env_states = np.array([s[plane] for s in states[:sc.n_steps]])
    np.testing.assert_allclose(env_states, lp.states, rtol=0, atol=1e-12)
    np.testing.assert_array_equal(lp.command, np.clip(actions.astype(float), -1, 1) * math.radians(20))
    np.testing.assert_allclose(np.array(replay.seen), obs[:sc.n_steps], rtol=0, atol=1e-12)
    # the return is minus the episode's fitness
    assert -rewards.sum() == pytest.approx(ep.fitness, rel=1e-9)


def test_divergence_terminates_with_the_penalty_return():
    sc = _short("heading", 20.0)
    env = AuvLoopEnv(sc, plant="linear", plant_options=dataclasses.replace(
        PlantOptions(kind="linear"), divergence_penalty=1e6))
    env._stepper.adapter.bound = 0.5  # a run beyond 0.5 (rad, rad/s, m/s) counts as diverged
    _, rewards, _, term, trunc = _rollout(env, np.ones(sc.n_steps, dtype=np.float32))
    assert term and not trunc and len(rewards) < sc.n_steps
    k = len(rewards)
    assert -rewards.sum() == pytest.approx(1e6 * (2 - k / sc.n_steps), rel=1e-12)


@pytest.mark.parametrize("kind,tol", [("linear", 1e-12), ("mujoco", 1e-9)])
def test_vector_env_equals_single_envs(kind, tol):
    """(1e-9 on MuJoCo: the tolerance of the closed loop's population-vs-single test.)"""
    sc = _short("heading", 5.0)
    n = 3
    actions = np.stack([_actions(sc.n_steps, s) for s in range(n)], axis=1)
    vec = AuvLoopVectorEnv(n, sc, plant=kind, noise={"steering": [0.01, 0.001, 0.002]})
    obs_v, _ = vec.reset(seed=7)
    hist_v, rew_v = [obs_v], []
    for a in actions:
        o, r, term, trunc, _ = vec.step(a[:, None])
        hist_v.append(o)
        rew_v.append(r)
    vec.close()
    assert trunc.all() and not term.any()
    for i in range(n):
        env = AuvLoopEnv(sc, plant=kind, noise={"steering": [0.01, 0.001, 0.002]})
        obs, rewards, _, _, _ = _rollout(env, actions[:, i])
        env.close()
        np.testing.assert_allclose(np.array(hist_v)[:, i], obs, rtol=0, atol=tol)
        np.testing.assert_allclose(np.array(rew_v)[:, i], rewards, rtol=tol, atol=tol)


def test_registered_ids_make_and_make_vec():
    env = gymnasium.make("auv_mj/Depth-v0", speed=1.8288, preview=5)
    assert env.observation_space.shape == (len(PLANES["diving"].states) + 5,)
    assert env.action_space.shape == (1,)
    env.close()
    vec = gymnasium.make_vec("auv_mj/Heading-v0", num_envs=4, vectorization_mode="vector_entry_point")
    obs, _ = vec.reset(seed=0)
    assert obs.shape == (4, 3 + 10)
    vec.close()


def test_bad_options_are_clear_errors():
    with pytest.raises(InputError, match="current needs the MuJoCo plant"):
        AuvLoopEnv("heading", current=(0.0, 0.3, 0.0))
    with pytest.raises(InputError, match="unknown scenario"):
        AuvLoopEnv("nope")
    with pytest.raises(InputError, match="needs a policy"):
        get_family("policy").make("steering", {"policy": ""})
    with pytest.raises(InputError, match="cannot import"):
        get_family("policy").make("steering", {"policy": "no_such_module:f"})
    with pytest.raises(InputError, match="preview must be"):
        get_family("policy").make("steering", {"policy": "examples.heading_policy:heading_pd",
                                               "preview": 0})


def test_policy_family_through_the_cli(cli):
    out = cli("evaluate", "--scenario", "heading_design", "--controller", "policy", "--policy",
              "examples.heading_policy:heading_pd", "--json")
    assert out.returncode == 0, out.stderr
    res = json.loads(out.stdout)
    assert res["controller"]["family"] == "policy" and not res["diverged"]
    assert res["controller"]["steering"]["policy"] == "examples.heading_policy:heading_pd"
    for argv, msg in ((["--controller", "policy"], "needs a policy"),
                      (["--controller", "lqr", "--policy", "examples.heading_policy:heading_pd"],
                       "takes no policy"),
                      (["--controller", "policy", "--policy", "nope:f"], "cannot import")):
        res = cli("evaluate", "--scenario", "heading_design", *argv)
        assert res.returncode == 2, (argv, res.stderr)
        assert msg in res.stderr and res.stderr.count("\n") == 1
