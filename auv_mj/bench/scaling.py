"""Scaling measurements of ``auv-mj bench``: per-vehicle cost and memory of one MuJoCo model
stepping batches of 1 .. 1000 vehicles, and a 2-worker Dask cluster against the local pool.

Each batch size runs in its own fresh (spawned) process, so that its peak resident memory
(``ru_maxrss``) belongs to that batch alone: memory per vehicle is the slope of the peak RSS over
the batch size (least squares over the sizes measured), time per vehicle is the batch's episode
wall time (minimum over repetitions, after a warm-up episode of one vehicle) divided by its size,
with and without the model's construction (``MujocoPlant``, built by every ``run_episodes`` call).
"""

from __future__ import annotations

import concurrent.futures
import dataclasses
import importlib
import multiprocessing
import resource
import time
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from auv_mj.bench.common import MPC_OPTIONS, MUJOCO, time_calls, sample_population
from auv_mj.bench.measure import method_timers
from auv_mj.closedloop import Controller, PlantOptions, run_episodes
from auv_mj.plant.mujoco_plant import MujocoPlant
from auv_mj.scenarios import Scenario, scenario_from_dict

#: Batch sizes of the scaling table.
BATCH_SIZES = (1, 10, 100, 1000)
#: Simulated time (s) of the scaling episodes.
SCALING_DURATION = 2.0


def _scaling_task(spec: Mapping[str, Any]) -> dict[str, Any]:
    """In a fresh process: after a warm-up episode of one vehicle (numba kernels loaded, caches
    filled), time ``repeats`` episodes of the batch; report the peak RSS (bytes)."""
    sc = scenario_from_dict(spec["scenario"])
    ctrls = sample_population(sc, spec["size"], spec["seed"])
    warm = dataclasses.replace(sc, duration=1.0)
    plant = spec["plant"]
    run_episodes(warm, ctrls[:1], plant=plant, mpc=MPC_OPTIONS)
    with method_timers({"build": [(MujocoPlant, "__init__")]}) as acc:
        times = time_calls(lambda: run_episodes(sc, ctrls, plant=plant, mpc=MPC_OPTIONS),
                       spec["repeats"], warmup=0)
    return {"size": spec["size"], "seconds": times, "build_s": acc["build"] / len(times),
            "max_rss_bytes": resource.getrusage(resource.RUSAGE_SELF).ru_maxrss * 1024}


def scaling_table(scenario: Scenario, sizes: Sequence[int] = BATCH_SIZES, seed: int = 0,
                  repeats: int = 3, *, plant: PlantOptions = MUJOCO) -> dict[str, Any]:
    """Per-vehicle episode time (ms) and peak memory for each batch size (one process each);
    ``scenario`` is shortened to :data:`SCALING_DURATION` (the cost per vehicle-sample is what is
    compared)."""
    scenario = dataclasses.replace(scenario, duration=min(scenario.duration, SCALING_DURATION))
    this = importlib.import_module("auv_mj.bench.scaling")
    ctx = multiprocessing.get_context("spawn")
    rows = []
    for size in sizes:
        reps = max(1, repeats if size < 1000 else 1)
        with concurrent.futures.ProcessPoolExecutor(max_workers=1, mp_context=ctx) as pool:
            r = pool.submit(this._scaling_task, {"scenario": scenario.to_dict(), "size": size,
                                                 "seed": seed, "repeats": reps,
                                                 "plant": plant}).result()
        best = min(r["seconds"])
        rows.append({"batch": size, "per_vehicle_ms": best / size * 1e3,
                     "per_vehicle_without_build_ms": (best - r["build_s"]) / size * 1e3,
                     "build_s": r["build_s"], "repeats": reps,
                     "max_rss_mib": r["max_rss_bytes"] / 2**20})
    sz = np.array([r["batch"] for r in rows], dtype=float)
    rss = np.array([r["max_rss_mib"] for r in rows])
    slope = float(np.polyfit(sz, rss, 1)[0]) if len(rows) > 1 else float("nan")
    return {"scenario": scenario.name, "duration_s": scenario.duration, "rows": rows,
            "memory_per_vehicle_kib": slope * 1024}


def _dask_task(spec: Mapping[str, Any]) -> dict[str, Any]:
    """A Dask task: one batch of controllers as one ``run_episodes`` call (as the pool's task)."""
    t0 = time.perf_counter()
    sc = scenario_from_dict(spec["scenario"])
    ctrls = [Controller.from_dict(c) for c in spec["controllers"]]
    results = run_episodes(sc, ctrls, plant=spec["plant"], mpc=MPC_OPTIONS)
    return {"seconds": time.perf_counter() - t0, "fitness": [r.fitness for r in results]}


def dask_seconds(scenario: Scenario, controllers: Sequence[Controller], workers: int,
                 repeats: int, *, plant: PlantOptions = MUJOCO) -> dict[str, Any] | None:
    """Wall time (s) of the population dealt into ``workers`` shares on a local Dask cluster
    (``workers`` processes, one thread each), after a warm-up round; None if ``distributed`` is
    not installed."""
    try:
        from distributed import Client, LocalCluster
    except ImportError:
        return None
    this = importlib.import_module("auv_mj.bench.scaling")
    n = len(controllers)
    shares = [list(range(i, n, workers)) for i in range(workers)]
    base = {"scenario": scenario.to_dict(), "plant": plant}
    specs = [{**base, "controllers": [controllers[i].to_dict() for i in s]} for s in shares]
    t0 = time.perf_counter()
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                      dashboard_address=None) as cluster, Client(cluster) as client:
        startup = time.perf_counter() - t0
        warm = dataclasses.replace(scenario, duration=1.0).to_dict()
        client.gather(client.map(this._dask_task, [{**s, "scenario": warm} for s in specs],
                                 pure=False))
        times = []
        for _ in range(repeats):
            t1 = time.perf_counter()
            client.gather(client.map(this._dask_task, specs, pure=False))
            times.append(time.perf_counter() - t1)
    return {"seconds": times, "startup_s": startup}
