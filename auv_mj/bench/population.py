"""The population measurement of ``auv-mj bench``: MuJoCo episodes on 1 and on N worker processes of
one warmed ``ProcessPoolExecutor`` (spawn)."""

from __future__ import annotations

import concurrent.futures
import dataclasses
import importlib
import multiprocessing
import os
import time
from collections.abc import Mapping, Sequence
from typing import Any

from auv_mj.bench.common import MPC_OPTIONS, MUJOCO
from auv_mj.closedloop import Controller, PlantOptions, baseline_controller, run_episodes
from auv_mj.scenarios import Scenario, preset, scenario_from_dict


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
        results = run_episodes(sc, [controllers[i] for i in batch], plant=spec.get("plant", MUJOCO),
                               mpc=MPC_OPTIONS)
        fitness += [r.fitness for r in results]
    return {"pid": os.getpid(), "seconds": time.perf_counter() - t0, "fitness": fitness}


def population_seconds(scenario: Scenario, controllers: Sequence[Controller], workers: int,
                       repeats: int, plant: PlantOptions = MUJOCO) -> dict[str, Any]:
    """Wall time (s) of the population on 1 and on ``workers`` processes of one warmed pool.

    ``workers_1``: one task runs all controllers as one batch. ``workers_N``: the controllers are
    dealt round-robin into N shares, submitted together, one batch per worker.
    ``workers_1_split``: one task runs the N shares one after the other (the same batches as the
    N-worker run, serially), which separates the batch-size effect from the parallel speed-up.
    Pool start-up is excluded: every worker has run an episode before timing starts. A barrier
    shared by the workers makes each share start on its own worker (and every worker warm up).
    """
    # tasks pickle as auv_mj.bench.population.*, never as __main__
    this = importlib.import_module("auv_mj.bench.population")

    ctx = multiprocessing.get_context("spawn")
    n = len(controllers)
    shares = [list(range(i, n, workers)) for i in range(workers)]
    base = {"scenario": scenario.to_dict(), "controllers": [c.to_dict() for c in controllers],
            "plant": plant}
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
