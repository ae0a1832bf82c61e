"""``auv-mj bench``: closed-loop rollout throughput, in one process and one run.

On the ``heading`` (30 s) and ``depth`` (50 s) scenarios at 5 m/s it measures

* the **floor**: ``mujoco.mj_step`` on the plant's own model (one vehicle, same timestep and
  integrator) for the episode's simulated time, with no control callback installed: no
  hydrodynamics, no controller;
* one closed-loop **episode** (``run_episodes``, the protocol's baseline MPC) on the MuJoCo and on
  the linear plant, alone and amortised over a population of 20 distinct sampled controllers
  (diag Q, R log-uniform and Np uniform in the protocol's search space) evaluated as one batch;
* the **naive reference** (:mod:`auv_mj.bench_naive`): the same episode with a per-call Python force
  callback and an MPC that condenses and sets up its QP from scratch every step;
* one **MPC solve** for Np = 2, 10, 30: the baseline weights with that horizon, timed call by call
  while replaying the states of a real MuJoCo closed-loop episode of each scenario (the replay is
  checked to reproduce the episode's commands, so the solver sees exactly the closed loop's
  sequence of problems and warm starts);
* a **population** of 20 MuJoCo episodes (heading) on 1 and on 2 worker processes of one warmed
  ``ProcessPoolExecutor`` (spawn), each worker running its share as one batch.

Estimators: every time is the **minimum** over repetitions (median and maximum in ``detail``).
The work is deterministic (same episodes, same solver iterations), so run-to-run spread is
interference, which only ever adds time: on a shared machine the minimum is the best estimate of
the cost itself (the load average before and after is recorded). Each measurement is run once
untimed first (numba kernels loaded, OSQP and NumPy paths warm, the prediction-matrix and
linear-model caches filled, as in a long tuning run), and the garbage collector is paused inside
timed regions. MPC solve statistics are the median and 95th percentile over every solve of the
replays (the spread there is real: shortcut steps vs OSQP steps). A separate, untimed run of each
episode kind wraps the MPC solve, the plant advance and the health check in timers to say where
the time goes (``breakdown_ms``).

:func:`run_bench` returns the result as a dict; :func:`main` is the command line
(``auv-mj bench [--json] [--quick] [--profile WHAT]``).
"""

from __future__ import annotations

import argparse
import concurrent.futures
import contextlib
import cProfile
import dataclasses
import gc
import importlib
import io
import json
import math
import multiprocessing
import os
import platform
import pstats
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from typing import Any

import mujoco
import numpy as np

from auv_mj.bench_naive import naive_episode
from auv_mj.closedloop import (
    Controller,
    LoopGains,
    MPCOptions,
    PlantOptions,
    baseline_controller,
    run_episode,
    run_episodes,
)
from auv_mj.closedloop.episode import build_mpc, mpc_model
from auv_mj.experiment.config import DEFAULT_BOUNDS
from auv_mj.plant.mujoco_plant import MujocoPlant, trim_state
from auv_mj.scenarios import Scenario, preset, scenario_from_dict

__all__ = ["GOALS", "BenchConfig", "format_table", "main", "run_bench", "sample_population"]

SCENARIOS = ("heading", "depth")
HORIZONS = (2, 10, 30)
POPULATION = 20
MUJOCO = PlantOptions(kind="mujoco", rpm_limit=4500.0)
LINEAR = PlantOptions(kind="linear", rpm_limit=4500.0)
MPC_OPTIONS = MPCOptions()

#: The goals of the benchmark: (name, text).
GOALS = (
    ("batched_over_floor", "MuJoCo-plant episode amortised over a population of 20: <= 5x the floor"),
    ("batched_vs_naive", ("MuJoCo-plant episode amortised over a population of 20: >= 20x "
                          "faster than the naive reference")),
    ("linear_heading_ms", "linear-plant episode, heading scenario: <= 3 ms"),
    ("workers_2_speedup", "population of 20 on 2 workers: >= 1.8x the throughput of 1 worker"),
)


@dataclasses.dataclass(frozen=True)
class BenchConfig:
    """Durations (s) and repetitions: :meth:`full` is the benchmark, :meth:`quick_run` a smoke
    run."""

    durations: Mapping[str, float]
    repeats: int  # closed-loop episodes (single and batched)
    floor_repeats: int
    naive_repeats: int
    solve_replays: int  # replays of each recorded episode through a fresh MPC
    pool_repeats: int
    population: int = POPULATION
    workers: int = 2
    seed: int = 0
    quick: bool = False

    @staticmethod
    def full() -> BenchConfig:
        return BenchConfig({"heading": 30.0, "depth": 50.0}, repeats=7, floor_repeats=31,
                           naive_repeats=3, solve_replays=5, pool_repeats=5)

    @staticmethod
    def quick_run() -> BenchConfig:
        return BenchConfig({"heading": 2.0, "depth": 2.0}, repeats=1, floor_repeats=3,
                           naive_repeats=1, solve_replays=1, pool_repeats=1, quick=True)


# ---- helpers ------------------------------------------------------------------------------------
def _timed(fn: Callable[[], Any], repeats: int, warmup: int = 1) -> list[float]:
    """Wall times (s) of ``repeats`` calls of ``fn`` after ``warmup`` untimed ones (GC paused)."""
    for _ in range(warmup):
        fn()
    out = []
    for _ in range(repeats):
        gc.collect()
        gc.disable()
        try:
            t0 = time.perf_counter()
            fn()
            out.append(time.perf_counter() - t0)
        finally:
            gc.enable()
    return out


def _stats(times: Sequence[float], scale: float = 1.0) -> dict[str, float]:
    arr = np.asarray(times, dtype=float) * scale
    return {"median": float(np.median(arr)), "min": float(arr.min()), "max": float(arr.max()),
            "n": int(arr.size)}


def _scenario(name: str, cfg: BenchConfig) -> Scenario:
    return dataclasses.replace(preset(name), duration=float(cfg.durations[name]))


def sample_population(scenario: Scenario, n: int = POPULATION, seed: int = 0) -> list[Controller]:
    """``n`` distinct controllers: diag(Q), R log-uniform and Np uniform in the protocol's search
    space (:data:`auv_mj.experiment.config.DEFAULT_BOUNDS`)."""
    rng = np.random.default_rng(seed)
    out = []
    for _ in range(n):
        gains = {}
        for plane in scenario.planes:
            b = DEFAULT_BOUNDS[plane]
            q = tuple(float(math.exp(rng.uniform(math.log(lo), math.log(hi)))) for lo, hi in b["q"])
            r = tuple(float(math.exp(rng.uniform(math.log(lo), math.log(hi)))) for lo, hi in b["r"])
            h = int(rng.integers(b["horizon"][0], b["horizon"][1] + 1))
            gains[plane] = LoopGains(q, r, h)
        out.append(Controller(gains))
    return out


def _progress(quiet: bool, text: str) -> None:
    if not quiet:
        print(f"bench: {text}", file=sys.stderr, flush=True)


# ---- measurements -------------------------------------------------------------------------------
def floor_seconds(scenario: Scenario, repeats: int, plant: PlantOptions = MUJOCO,
                  n_vehicles: int = 1) -> list[float]:
    """Bare ``mj_step`` of the plant's model (one vehicle, or a batch of ``n_vehicles``) for the
    scenario's simulated time, no control callback installed (s per run)."""
    params = plant.vehicle()
    vehicle = MujocoPlant(params, n_vehicles, timestep=plant.timestep,
                          current_ned=plant.current_ned)
    vehicle.close()
    nu, eta, acts = trim_state(params, scenario.speed, depth=scenario.depth0,
                               heading=scenario.heading0)
    m, d = vehicle.model, vehicle.data
    n_steps = round(scenario.duration / vehicle.timestep)
    previous = mujoco.get_mjcb_control()
    mujoco.set_mjcb_control(None)
    try:
        out = []
        for i in range(repeats + 1):
            vehicle.reset(nu, eta, acts)
            if mujoco.get_mjcb_control() is not None:
                raise RuntimeError("a control callback is installed during the floor")
            gc.collect()
            gc.disable()
            try:
                t0 = time.perf_counter()
                for _ in range(n_steps):
                    mujoco.mj_step(m, d)
                dt = time.perf_counter() - t0
            finally:
                gc.enable()
            if i:  # the first run is the warm-up
                out.append(dt)
    finally:
        mujoco.set_mjcb_control(previous)
    return out


@contextlib.contextmanager
def _method_timers(targets: Mapping[str, Sequence[tuple[type, str]]]):
    """Accumulate the wall time (s) spent in methods, by name, while the block runs.

    Each name's ``(cls, attribute)`` methods (those that exist) are wrapped for the duration of the
    block and restored after it; only the outermost call of a name counts (no double counting when
    one wrapped method calls another). The wrapper costs ~0.3 us a call, so breakdowns come from
    separate runs, never from the timed ones.
    """
    acc = dict.fromkeys(targets, 0.0)
    depth = dict.fromkeys(targets, 0)
    saved = []
    for name, methods in targets.items():
        for cls, attr in methods:
            original = cls.__dict__.get(attr)
            if original is None:
                continue

            def timed(*args, _f=original, _name=name, **kwargs):
                depth[_name] += 1
                t0 = time.perf_counter()
                try:
                    return _f(*args, **kwargs)
                finally:
                    depth[_name] -= 1
                    if not depth[_name]:
                        acc[_name] += time.perf_counter() - t0

            saved.append((cls, attr, original))
            setattr(cls, attr, timed)
    try:
        yield acc
    finally:
        for cls, attr, original in saved:
            setattr(cls, attr, original)


def episode_breakdown(scenario: Scenario, controllers: Sequence[Controller],
                      plant: PlantOptions) -> dict[str, float]:
    """Where one ``run_episodes`` call spends its time, ms per episode.

    ``mpc_solve`` + ``plant_advance`` + ``health_check`` + ``other`` = ``total``. ``plant_advance``
    (commands, physics, state read-out) contains ``plant_physics`` (``mj_step`` with the force
    kernel in its callback, or the linear update) and ``plant_readout`` (the MuJoCo plant's state
    conversion); ``other`` is set-up, measurement, bookkeeping and metrics.
    """
    from auv_mj.closedloop.adapters import LinearAdapter, MujocoAdapter
    from auv_mj.control.mpc import MPC
    from auv_mj.plant.linear_plant import LinearPlant

    mujoco_plant = plant.kind == "mujoco"
    adapter = MujocoAdapter if mujoco_plant else LinearAdapter
    targets = {"mpc_solve": [(MPC, "solve"), (MPC, "solve_preview")],
               "plant_advance": [(adapter, "apply_and_advance")],
               "health_check": [(adapter, "check")],
               "plant_physics": [(MujocoPlant, "step") if mujoco_plant else (LinearPlant, "step")],
               "plant_readout": [(MujocoPlant, "state")] if mujoco_plant else []}
    built: dict[int, Any] = {}
    reset = MPC.__dict__["reset"]

    def collecting_reset(self, *args, **kwargs):  # the runner resets every MPC it built
        built[id(self)] = self
        return reset(self, *args, **kwargs)

    MPC.reset = collecting_reset
    try:
        with _method_timers(targets) as acc:
            t0 = time.perf_counter()
            run_episodes(scenario, list(controllers), plant=plant, mpc=MPC_OPTIONS)
            total = time.perf_counter() - t0
    finally:
        MPC.reset = reset
    n = len(controllers)
    out: dict[str, Any] = {k: v / n * 1e3 for k, v in acc.items()}
    out["other"] = total / n * 1e3 - out["mpc_solve"] - out["plant_advance"] - out["health_check"]
    out["total"] = total / n * 1e3
    mpcs = list(built.values())
    counts = np.sum([_path_counts(m) for m in mpcs], axis=0) if mpcs else np.zeros(len(MPC_PATHS))
    solves = sum(getattr(m, "n_solves", 0) for m in mpcs)
    # a failed OSQP solve moves both "osqp" and "fallback": shares may sum to slightly over 1
    out["mpc_paths"] = {name: float(c) / max(1, solves) for (name, _), c in zip(MPC_PATHS, counts,
                                                                              strict=True)}
    out["mpc_solves"] = int(solves)
    return out


def naive_breakdown(scenario: Scenario) -> dict[str, float]:
    """Where the naive episode spends its time (ms): the per-step QP set-up and solve, the Python
    force callback (inside ``mj_step``), and the rest (MuJoCo itself, read-out, loop)."""
    from auv_mj.bench_naive import NaiveForces, NaiveMPC

    targets = {"mpc_solve": [(NaiveMPC, "solve")], "force_callback": [(NaiveForces, "__call__")]}
    with _method_timers(targets) as acc:
        t0 = time.perf_counter()
        naive_episode(scenario, baseline_controller(scenario), plant=MUJOCO)
        total = time.perf_counter() - t0
    out = {k: v * 1e3 for k, v in acc.items()}
    out["other"] = total * 1e3 - sum(out.values())
    out["total"] = total * 1e3
    return out


def episode_seconds(scenario: Scenario, controllers: Sequence[Controller], plant: PlantOptions,
                    repeats: int) -> tuple[list[float], dict[str, Any]]:
    """Wall time per episode (s) of ``run_episodes`` over ``controllers`` (one batch), and facts
    about the episodes (diverged runs, MPC solves and fallbacks) from the warm-up run."""
    facts: dict[str, Any] = {}

    def run() -> None:
        results = run_episodes(scenario, list(controllers), plant=plant, mpc=MPC_OPTIONS)
        if not facts:
            facts.update(diverged=sum(r.diverged for r in results),
                         mpc_solves=sum(r.mpc_solves for r in results),
                         mpc_fallbacks=sum(r.mpc_fallbacks for r in results))

    times = _timed(run, repeats)
    return [t / len(controllers) for t in times], facts


def naive_seconds(scenario: Scenario, repeats: int) -> list[float]:
    return _timed(lambda: naive_episode(scenario, baseline_controller(scenario), plant=MUJOCO),
                  repeats)


#: The MPC's solve paths and the counter each increments (those the installed MPC has).
MPC_PATHS = (("shortcut", "n_shortcut"), ("warm_active", "n_warm_active"),
             ("osqp", "n_osqp_calls"), ("fallback", "n_fallbacks"))


def _path_counts(mpc: Any) -> tuple[int, ...]:
    return tuple(getattr(mpc, attr, 0) for _, attr in MPC_PATHS)


def _path_of(before: tuple[int, ...], after: tuple[int, ...]) -> str:
    """The path a solve took: the first counter that moved (OSQP before fallback: a failed OSQP
    solve moves both)."""
    for (name, _), b, a in zip(MPC_PATHS, before, after, strict=True):
        if a > b:
            return name
    return "other"


def mpc_solve_samples(scenario: Scenario, horizon: int, replays: int) -> dict[str, Any]:
    """Times (s) of every MPC solve while replaying a real MuJoCo closed-loop episode, by path.

    The controller has the baseline weights of the scenario's loop and horizon ``horizon``. The
    episode's measured states are fed to a fresh MPC built exactly as the runner builds it; the
    first (untimed) replay must reproduce the episode's commands (``replay_max_abs_diff``).
    """
    base = baseline_controller(scenario)
    gains = {p: dataclasses.replace(g, horizon=horizon) for p, g in base.gains.items()}
    ep = run_episode(scenario, Controller(gains), plant=MUJOCO, mpc=MPC_OPTIONS)
    model_speed = float(scenario.speed if MPC_OPTIONS.model_speed is None
                        else MPC_OPTIONS.model_speed)
    t_ref = np.arange(len(ep.t) + horizon + 1) * scenario.ts
    times: list[float] = []
    paths: list[str] = []
    mismatch = 0.0
    for p in scenario.planes:
        model = mpc_model(p, model_speed, MPC_OPTIONS.model_method, scenario.ts)
        mpc = build_mpc(model, gains[p], MPC_OPTIONS, p)
        ref = scenario.loop(p).reference_states(t_ref)
        states, cmd = ep.loops[p].states, ep.loops[p].command
        previews = [ref[k + 1:k + 1 + horizon] for k in range(len(states))]
        xs = [np.ascontiguousarray(x) for x in states]
        for rep in range(replays + 1):
            mpc.reset(u_prev=np.zeros(1))
            gc.collect()
            gc.disable()
            try:
                for k in range(len(xs)):
                    before = _path_counts(mpc)
                    t0 = time.perf_counter_ns()
                    u = mpc.solve(xs[k], previews[k])
                    dt = (time.perf_counter_ns() - t0) * 1e-9
                    if rep == 0:  # warm-up replay: check it is the closed loop's sequence
                        mismatch = max(mismatch, abs(float(u[0]) - float(cmd[k])))
                        continue
                    times.append(dt)
                    paths.append(_path_of(before, _path_counts(mpc)))
            finally:
                gc.enable()
    return {"times": times, "paths": paths, "replay_max_abs_diff": mismatch,
            "diverged": ep.diverged}


def _solve_stats(times: Sequence[float], paths: Sequence[str]) -> dict[str, Any]:
    """Median and p95 (us) of all solves, and the share and median of each path."""
    t_us = np.asarray(times, dtype=float) * 1e6
    by_path = {}
    for name in sorted(set(paths)):
        sel = t_us[np.asarray(paths) == name]
        by_path[name] = {"fraction": sel.size / t_us.size, "median": float(np.median(sel))}
    osqp = by_path.get("osqp")
    return {"median": float(np.median(t_us)), "p95": float(np.percentile(t_us, 95)),
            "n": int(t_us.size), "osqp_fraction": osqp["fraction"] if osqp else 0.0,
            "osqp_median": osqp["median"] if osqp else None, "paths": by_path}


_BARRIER: Any = None  # in a worker: the barrier shared by the pool (see population_seconds)


def _pool_init(barrier: Any) -> None:
    global _BARRIER
    _BARRIER = barrier


def _pool_warm(_: int) -> int:
    """Worker warm-up: imports, numba kernels and OSQP loaded by a short MuJoCo episode. The
    barrier makes every worker take one warm-up task."""
    _BARRIER.wait(timeout=300)
    sc = dataclasses.replace(preset("heading"), duration=1.0)
    run_episodes(sc, [baseline_controller(sc)] * 2, plant=MUJOCO, mpc=MPC_OPTIONS)
    return os.getpid()


def _pool_task(spec: Mapping[str, Any]) -> dict[str, Any]:
    """Worker task: run each batch of controllers (index lists) as one ``run_episodes`` call.
    ``sync``: wait first until every worker holds a task (so the shares run on distinct workers)."""
    if spec.get("sync"):
        _BARRIER.wait(timeout=300)
    t0 = time.perf_counter()
    sc = scenario_from_dict(spec["scenario"])
    controllers = [Controller.from_dict(c) for c in spec["controllers"]]
    fitness = []
    for batch in spec["batches"]:
        results = run_episodes(sc, [controllers[i] for i in batch], plant=MUJOCO, mpc=MPC_OPTIONS)
        fitness += [r.fitness for r in results]
    return {"pid": os.getpid(), "seconds": time.perf_counter() - t0, "fitness": fitness}


def population_seconds(scenario: Scenario, controllers: Sequence[Controller], workers: int,
                       repeats: int) -> dict[str, Any]:
    """Wall time (s) of the population on 1 and on ``workers`` processes of one warmed pool.

    ``workers_1``: one task runs all controllers as one batch. ``workers_N``: the controllers are
    dealt round-robin into N shares, submitted together, one batch per worker.
    ``workers_1_split``: one task runs the N shares one after the other (the same batches as the
    N-worker run, serially), which separates the batch-size effect from the parallel speed-up.
    Pool start-up is excluded: every worker has run an episode before timing starts. A barrier
    shared by the workers makes each share start on its own worker (and every worker warm up).
    """
    this = importlib.import_module("auv_mj.bench")  # tasks pickle as auv_mj.bench.*, not __main__

    ctx = multiprocessing.get_context("spawn")
    n = len(controllers)
    shares = [list(range(i, n, workers)) for i in range(workers)]
    base = {"scenario": scenario.to_dict(), "controllers": [c.to_dict() for c in controllers]}
    t_start = time.perf_counter()
    barrier = ctx.Barrier(workers)
    with concurrent.futures.ProcessPoolExecutor(max_workers=workers, mp_context=ctx,
                                                initializer=this._pool_init,
                                                initargs=(barrier,)) as pool:
        pids = set(pool.map(this._pool_warm, range(workers)))
        startup = time.perf_counter() - t_start
        w1, wn, w1s, inner1, innern = [], [], [], [], []
        for rep in range(repeats + 1):  # the first round is a warm-up
            t0 = time.perf_counter()
            r1 = pool.submit(this._pool_task, {**base, "batches": [list(range(n))]}).result()
            t1 = time.perf_counter()
            futs = [pool.submit(this._pool_task, {**base, "batches": [s], "sync": True})
                    for s in shares]
            rn = [f.result() for f in futs]
            t2 = time.perf_counter()
            pool.submit(this._pool_task, {**base, "batches": shares}).result()
            t3 = time.perf_counter()
            if rep:
                w1.append(t1 - t0)
                wn.append(t2 - t1)
                w1s.append(t3 - t2)
                inner1.append(r1["seconds"])
                innern.append(max(r["seconds"] for r in rn))
        used = {r["pid"] for r in rn} & pids
    return {"workers_1": w1, f"workers_{workers}": wn, "workers_1_split": w1s,
            "inner_1": inner1, f"inner_{workers}": innern, "pool_startup_s": startup,
            "distinct_workers": len(used)}


# ---- the benchmark ------------------------------------------------------------------------------
def machine_info() -> dict[str, Any]:
    """CPU model, core counts, platform; the load average (contention from other processes)."""
    model, cores = platform.processor() or platform.machine(), set()
    try:
        with open("/proc/cpuinfo", encoding="utf-8") as fh:
            phys = None
            for line in fh:
                key, _, value = line.partition(":")
                key, value = key.strip(), value.strip()
                if key == "model name":
                    model = value
                elif key == "physical id":
                    phys = value
                elif key == "core id":
                    cores.add((phys, value))
    except OSError:
        pass
    try:
        usable = len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        usable = os.cpu_count() or 1
    return {"cpu_model": model, "cores": len(cores) or os.cpu_count(),
            "logical_cpus": os.cpu_count(), "usable_cpus": usable,
            "platform": platform.platform(), "python": platform.python_version()}


def versions() -> dict[str, str]:
    import numba
    import osqp
    import scipy

    return {"mujoco": mujoco.__version__, "osqp": osqp.__version__, "numpy": np.__version__,
            "numba": numba.__version__, "scipy": scipy.__version__,
            "python": platform.python_version()}


#: Which repetition statistic is the headline time (see the module docstring).
HEADLINE = "min"

_EPISODE_KEYS = ("mujoco_episode_ms", "mujoco_episode_batched_ms", "linear_episode_ms",
                 "linear_episode_batched_ms", "naive_episode_ms")


def _loadavg() -> list[float] | None:
    try:
        return [round(x, 2) for x in os.getloadavg()]
    except OSError:
        return None


def run_bench(cfg: BenchConfig | None = None, *, quick: bool = False,
              quiet: bool = True) -> dict[str, Any]:
    """Run the whole benchmark and return its result (the ``--json`` document).

    ``cfg`` defaults to :meth:`BenchConfig.full` (or :meth:`BenchConfig.quick_run` with ``quick``);
    ``quiet=False`` prints progress to stderr.
    """
    cfg = cfg or (BenchConfig.quick_run() if quick else BenchConfig.full())
    t_begin = time.perf_counter()
    out: dict[str, Any] = {
        "machine": {**machine_info(), "loadavg_start": _loadavg()},
        "versions": versions(),
        "settings": {
            "quick": cfg.quick, "durations_s": dict(cfg.durations), "speed_m_s": 5.0,
            "timestep_s": MUJOCO.timestep, "integrator": "RK4", "population": cfg.population,
            "repeats": {"episodes": cfg.repeats, "floor": cfg.floor_repeats,
                        "naive": cfg.naive_repeats, "mpc_replays": cfg.solve_replays,
                        "population": cfg.pool_repeats},
            "estimator": f"{HEADLINE} over repetitions after one untimed warm-up run "
                         "(median and max in detail); MPC solves: median and p95 over all "
                         "solves of the replays",
        },
    }
    for name in SCENARIOS:
        sc = _scenario(name, cfg)
        pop = sample_population(sc, cfg.population, cfg.seed)
        base = [baseline_controller(sc)]
        _progress(quiet, f"{name}: floor")
        floor = floor_seconds(sc, cfg.floor_repeats)
        _progress(quiet, f"{name}: MuJoCo episodes")
        mj1, mj1_facts = episode_seconds(sc, base, MUJOCO, cfg.repeats)
        mjn, mjn_facts = episode_seconds(sc, pop, MUJOCO, cfg.repeats)
        mjsame, _ = episode_seconds(sc, base * cfg.population, MUJOCO, cfg.repeats)
        _progress(quiet, f"{name}: linear episodes")
        li1, _ = episode_seconds(sc, base, LINEAR, cfg.repeats)
        lin, lin_facts = episode_seconds(sc, pop, LINEAR, cfg.repeats)
        _progress(quiet, f"{name}: naive reference")
        naive = naive_seconds(sc, cfg.naive_repeats)
        raw = {"floor_ms": floor, "mujoco_episode_ms": mj1, "mujoco_episode_batched_ms": mjn,
               "mujoco_episode_batched_same_ms": mjsame, "linear_episode_ms": li1,
               "linear_episode_batched_ms": lin, "naive_episode_ms": naive}
        stats = {k: _stats(v, 1e3) for k, v in raw.items()}
        res: dict[str, Any] = {k: s[HEADLINE] for k, s in stats.items()}
        res["duration_s"] = sc.duration
        res["samples"] = sc.n_steps
        res["physics_steps"] = round(sc.duration / MUJOCO.timestep)
        fl, nv = res["floor_ms"], res["naive_episode_ms"]
        res["ratios"] = {k[:-3]: {"over_floor": res[k] / fl, "speedup_vs_naive": nv / res[k]}
                         for k in (*_EPISODE_KEYS, "mujoco_episode_batched_same_ms")}
        res["population"] = {"mujoco": mjn_facts, "linear": lin_facts,
                             "baseline_mujoco": mj1_facts,
                             "horizons": [c.gains[sc.planes[0]].horizon for c in pop]}
        _progress(quiet, f"{name}: batch floor and time breakdowns")
        batch_floor = floor_seconds(sc, max(1, cfg.floor_repeats // 6), n_vehicles=cfg.population)
        stats["floor_batch_per_vehicle_ms"] = _stats(batch_floor, 1e3 / cfg.population)
        res["floor_batch_per_vehicle_ms"] = stats["floor_batch_per_vehicle_ms"][HEADLINE]
        res["breakdown_ms"] = {
            "mujoco_episode": episode_breakdown(sc, base, MUJOCO),
            "mujoco_episode_batched": episode_breakdown(sc, pop, MUJOCO),
            "linear_episode": episode_breakdown(sc, base, LINEAR),
            "naive_episode": naive_breakdown(sc)}
        res["detail"] = stats
        out[name] = res

    _progress(quiet, "MPC solves")
    solves: dict[str, Any] = {}
    for h in HORIZONS:
        times, paths, per_sc, mismatch = [], [], {}, 0.0
        for name in SCENARIOS:
            s = mpc_solve_samples(_scenario(name, cfg), h, cfg.solve_replays)
            times += s["times"]
            paths += s["paths"]
            mismatch = max(mismatch, s["replay_max_abs_diff"])
            per_sc[name] = _solve_stats(s["times"], s["paths"])
        solves[str(h)] = {**_solve_stats(times, paths), "replay_max_abs_diff": mismatch,
                          "by_scenario": per_sc}
    out["mpc_solve_us"] = solves

    _progress(quiet, f"population of {cfg.population} on 1 and {cfg.workers} workers")
    sc = _scenario("heading", cfg)
    pool = population_seconds(sc, sample_population(sc, cfg.population, cfg.seed), cfg.workers,
                              cfg.pool_repeats)
    key_n = f"workers_{cfg.workers}"
    med = {k: _stats(pool[k])[HEADLINE] for k in ("workers_1", key_n, "workers_1_split")}
    out[f"population_{cfg.population}"] = {
        "scenario": "heading", "workers_1_s": med["workers_1"], f"{key_n}_s": med[key_n],
        "workers_1_split_s": med["workers_1_split"],
        "speedup": med["workers_1"] / med[key_n],
        "parallel_speedup_same_batches": med["workers_1_split"] / med[key_n],
        "worker_seconds_1": _stats(pool["inner_1"])[HEADLINE],
        f"worker_seconds_{cfg.workers}": _stats(pool[f"inner_{cfg.workers}"])[HEADLINE],
        "pool_startup_s": pool["pool_startup_s"], "distinct_workers": pool["distinct_workers"],
        "detail": {k: _stats(pool[k]) for k in ("workers_1", key_n, "workers_1_split")},
    }
    out["goals"] = _goals(out, cfg)
    out["machine"]["loadavg_end"] = _loadavg()
    out["bench_seconds"] = time.perf_counter() - t_begin
    return out


def _goals(out: Mapping[str, Any], cfg: BenchConfig) -> list[dict[str, Any]]:
    """Each goal with its measured value, the target, met or not and the margin (measured/target)."""
    pop = out[f"population_{cfg.population}"]
    rows = []
    texts = dict(GOALS)
    for name in SCENARIOS:
        r = out[name]["ratios"]["mujoco_episode_batched"]
        rows.append({"goal": "batched_over_floor", "scenario": name, "measured": r["over_floor"],
                     "target": 5.0, "kind": "max", "met": r["over_floor"] <= 5.0})
        rows.append({"goal": "batched_vs_naive", "scenario": name,
                     "measured": r["speedup_vs_naive"], "target": 20.0, "kind": "min",
                     "met": r["speedup_vs_naive"] >= 20.0})
    lin = out["heading"]["linear_episode_ms"]
    rows.append({"goal": "linear_heading_ms", "scenario": "heading", "measured": lin, "target": 3.0,
                 "kind": "max", "met": lin <= 3.0})
    rows.append({"goal": "workers_2_speedup", "scenario": "heading", "measured": pop["speedup"],
                 "target": 1.8, "kind": "min", "met": pop["speedup"] >= 1.8})
    for row in rows:
        row["text"] = texts[row["goal"]]
        row["margin"] = row["measured"] / row["target"]
    if cfg.quick:
        for row in rows:
            row["note"] = "quick run: shortened durations, not the benchmark"
    return rows


# ---- output -------------------------------------------------------------------------------------
def format_table(out: Mapping[str, Any]) -> str:
    """The result as a readable plain-text report."""
    m, v = out["machine"], out["versions"]
    title = (f"auv-mj bench{' (quick)' if out['settings']['quick'] else ''}: "
             f"{m['cpu_model']}, {m['cores']} cores ({m['usable_cpus']} usable), "
             f"load {m['loadavg_start']} -> {m['loadavg_end']}")
    lines = [title,
             "versions: " + ", ".join(f"{k} {val}" for k, val in v.items()),
             f"times: {HEADLINE} over repetitions (after a warm-up run); per episode", ""]
    head = f"{'':28}" + "".join(f"{name + ' (' + str(int(out[name]['duration_s'])) + ' s)':>36}"
                                for name in SCENARIOS)
    lines += [head, f"{'':28}" + f"{'ms':>10}{'/ floor':>12}{'naive /':>14}" * len(SCENARIOS)]
    labels = {"floor_ms": "floor (bare mj_step)", "mujoco_episode_ms": "MuJoCo episode",
              "mujoco_episode_batched_ms": "MuJoCo, batch of 20",
              "mujoco_episode_batched_same_ms": "MuJoCo, 20 x baseline",
              "linear_episode_ms": "linear episode", "linear_episode_batched_ms": "linear, batch of 20",
              "naive_episode_ms": "naive reference"}
    for key, label in labels.items():
        row = f"{label:28}"
        for name in SCENARIOS:
            r = out[name]
            t = r[key]
            row += f"{t:10.2f}{t / r['floor_ms']:11.2f}x{r['naive_episode_ms'] / t:13.1f}x"
        lines.append(row)
    lines += ["", ("where the time goes, ms per episode (separate run with timers; plant = "
              "physics + read-out + commands):"),
              (f"{'':30}{'MPC':>8}{'plant':>8}{'physics':>9}{'readout':>9}{'checks':>8}"
              f"{'rest':>8}{'total':>8}")]
    for name in SCENARIOS:
        for kind, label in (("mujoco_episode", "MuJoCo episode"),
                            ("mujoco_episode_batched", "MuJoCo, batch of 20"),
                            ("linear_episode", "linear episode")):
            b = out[name]["breakdown_ms"][kind]
            lines.append(f"{name + ': ' + label:30}{b['mpc_solve']:8.2f}{b['plant_advance']:8.2f}"
                         f"{b['plant_physics']:9.2f}{b['plant_readout']:9.2f}"
                         f"{b['health_check']:8.2f}{b['other']:8.2f}{b['total']:8.2f}")
        b = out[name]["breakdown_ms"]["naive_episode"]
        lines.append(f"{name + ': naive reference':30}{b['mpc_solve']:8.2f}{'':>8}"
                     f"{b['force_callback']:9.2f}{'':>17}{b['other']:8.2f}{b['total']:8.2f}"
                     "  (physics: the Python force callback alone)")
    for name in SCENARIOS:
        paths = out[name]["breakdown_ms"]["mujoco_episode_batched"]["mpc_paths"]
        lines.append(f"{name}: MPC paths in the batch of 20: "
                     + ", ".join(f"{k} {v:.0%}" for k, v in paths.items()))
    lines.append("bare mj_step of a 20-vehicle batch, per vehicle: "
                 + ", ".join(f"{name} {out[name]['floor_batch_per_vehicle_ms']:.2f} ms "
                             f"({out[name]['floor_batch_per_vehicle_ms'] / out[name]['floor_ms']:.2f}"
                             "x the one-vehicle floor)" for name in SCENARIOS))
    lines += ["", "MPC solve (us), replayed MuJoCo closed loops; share of steps @ median per path:",
              f"{'Np':>4}  {'scenario':9}{'median':>8}{'p95':>8}   "
              + "".join(f"{name:>18}" for name, _ in MPC_PATHS[:3])]

    def path_cells(stats: Mapping[str, Any]) -> str:
        cells = ""
        for name, _ in MPC_PATHS[:3]:
            p = stats["paths"].get(name)
            cells += f"{'-':>18}" if p is None else f"{p['fraction']:>9.0%} @{p['median']:6.1f} us"
        return cells

    for h, s in out["mpc_solve_us"].items():
        lines.append(f"{h:>4}  {'both':9}{s['median']:8.1f}{s['p95']:8.1f}   {path_cells(s)}")
        for name, ss in s["by_scenario"].items():
            lines.append(f"{'':4}  {name:9}{ss['median']:8.1f}{ss['p95']:8.1f}   {path_cells(ss)}")
    pop_key = next(k for k in out if k.startswith("population_"))
    p = out[pop_key]
    nkey = next(k for k in p if k.startswith("workers_") and k.endswith("_s")
                and k not in ("workers_1_s", "workers_1_split_s"))
    size, nw = pop_key.split("_")[1], nkey[8:-2]
    lines += ["", f"population of {size} MuJoCo episodes ({p['scenario']}), warmed spawn pool:",
              f"  1 worker, one batch         {p['workers_1_s']:8.3f} s",
              f"  {nw} workers, one batch each  {p[nkey]:8.3f} s   speed-up {p['speedup']:.2f}x",
              f"  1 worker, the {nw} shares     {p['workers_1_split_s']:8.3f} s   "
              + f"parallel speed-up {p['parallel_speedup_same_batches']:.2f}x",
              "", "goals:"]
    for g in out["goals"]:
        cmp_ = "<=" if g["kind"] == "max" else ">="
        lines.append(f"  [{'met' if g['met'] else 'MISSED':6}] {g['goal']:20} {g['scenario']:8} "
                     f"{g['measured']:8.2f} {cmp_} {g['target']:g}")
    lines.append(f"\n(bench took {out['bench_seconds']:.1f} s)")
    return "\n".join(lines)


PROFILE_TARGETS = ("mujoco", "mujoco-batched", "linear", "naive", "floor")


def profile(target: str, scenario_name: str = "heading", top: int = 25,
            repeats: int = 3) -> str:
    """cProfile of one measurement (after a warm-up run), the ``top`` functions by own time."""
    cfg = BenchConfig.full()
    sc = _scenario(scenario_name, cfg)
    pop = sample_population(sc, POPULATION, 0)
    base = [baseline_controller(sc)]
    fns: dict[str, Callable[[], Any]] = {
        "mujoco": lambda: run_episodes(sc, base, plant=MUJOCO, mpc=MPC_OPTIONS),
        "mujoco-batched": lambda: run_episodes(sc, pop, plant=MUJOCO, mpc=MPC_OPTIONS),
        "linear": lambda: run_episodes(sc, base, plant=LINEAR, mpc=MPC_OPTIONS),
        "naive": lambda: naive_episode(sc, base[0], plant=MUJOCO),
        "floor": lambda: floor_seconds(sc, 1),
    }
    fn = fns[target]
    fn()
    prof = cProfile.Profile()
    prof.enable()
    for _ in range(repeats):
        fn()
    prof.disable()
    buf = io.StringIO()
    buf.write(f"cProfile of {repeats} x '{target}' on {scenario_name} ({sc.duration:g} s)\n")
    pstats.Stats(prof, stream=buf).sort_stats("tottime").print_stats(top)
    return buf.getvalue()


def main(argv: Sequence[str] | None = None) -> int:
    """``auv-mj bench [--json] [--quick] [--profile WHAT]``; returns the exit code."""
    parser = argparse.ArgumentParser(
        prog="auv-mj bench",
        description="Closed-loop rollout throughput: floor, episodes on both plants (alone and "
                    "batched), the naive reference, MPC solves, 1 vs 2 worker processes.")
    parser.add_argument("--json", action="store_true", help="print the result as JSON")
    parser.add_argument("--quick", action="store_true",
                        help="shortened durations and repetitions (a smoke test, not a benchmark)")
    parser.add_argument("--quiet", action="store_true", help="no progress lines on stderr")
    parser.add_argument("--profile", choices=PROFILE_TARGETS, default=None,
                        help="print a cProfile of one measurement (heading) instead")
    parser.add_argument("--scenario", choices=SCENARIOS, default="heading",
                        help="scenario of --profile (default heading)")
    args = parser.parse_args(argv)
    if args.profile:
        print(profile(args.profile, args.scenario))
        return 0
    out = run_bench(quick=args.quick, quiet=args.quiet)
    if args.json:
        print(json.dumps(out, indent=2))
    else:
        print(format_table(out))
    return 0


if __name__ == "__main__":
    sys.exit(main())
