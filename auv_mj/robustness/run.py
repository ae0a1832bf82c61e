"""Running a robustness study: (study x condition x sample range) chunks on a backend, then the report.

Every chunk evaluates all controllers of one study on a contiguous range of the plant samples of one
condition, as one batch of closed-loop episodes (:func:`auv_mj.perturbations.evaluate_plant_set`).
The chunks are fixed by the config (``chunk_size``), a chunk carries the resolved config data and
rebuilds its samples from the seed, so the numbers are the same whatever the backend and the number
of workers.

Backends: ``serial`` (in this process; also ``local`` with one worker), ``local`` (a process pool
started with ``spawn``; a pool whose worker died is rebuilt and the unfinished chunks resubmitted)
and ``dask`` (``dask.distributed``: the cluster at ``scheduler``, or a local cluster).
"""

from __future__ import annotations

import concurrent.futures as cf
import dataclasses
import json
import math
import multiprocessing as mp
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

from auv_mj.errors import InputError
from auv_mj.perturbations import evaluate_plant_set, fin_saturation
from auv_mj.robustness.config import RobustnessConfig, load_study_config, rebuild

BACKENDS = ("local", "dask", "serial")
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


@dataclasses.dataclass(frozen=True)
class ChunkTask:
    """All controllers of ``study`` on samples ``start..stop-1`` of ``condition``."""

    data: Any  # resolved config data
    study: str
    condition: str
    start: int
    stop: int

    @property
    def key(self) -> str:
        return f"{self.study}/{self.condition}/{self.start}-{self.stop}"


def plan_chunks(cfg: RobustnessConfig) -> list[ChunkTask]:
    """The chunks of a study (fixed by the config, not by the number of workers)."""
    data = json.loads(json.dumps(cfg.data))  # plain, picklable
    out = []
    for study in cfg.studies:
        for cond in cfg.conditions:
            n = cfg.n_samples(cond)
            for start in range(0, n, cfg.chunk_size):
                out.append(ChunkTask(data, study.name, cond, start, min(n, start + cfg.chunk_size)))
    # the longest chunks first: better load balance on a pool
    return sorted(out, key=lambda t: -(t.stop - t.start) * _steps(cfg, t.study))


def _steps(cfg: RobustnessConfig, study: str) -> int:
    return cfg.study(study).scenario.n_steps


_CONFIGS: dict[str, RobustnessConfig] = {}


def _config(data: Mapping[str, Any]) -> RobustnessConfig:
    key = json.dumps(data, sort_keys=True)
    cfg = _CONFIGS.get(key)
    if cfg is None:
        cfg = _CONFIGS[key] = rebuild(data)
    return cfg


def execute_chunk(task: ChunkTask) -> list[dict[str, Any]]:
    """Run one chunk; one record per (controller, sample)."""
    cfg = _config(task.data)
    study = cfg.study(task.study)
    samples = cfg.plant_set(task.condition)[task.start:task.stop]
    t0 = time.perf_counter()
    table = evaluate_plant_set(study.scenario, [c.controller for c in study.controllers], samples,
                               mpc=cfg.mpc, weights=study.weights)
    wall = (time.perf_counter() - t0) / max(1, len(samples) * len(study.controllers))
    limit = cfg.mpc.fin_limit_rad
    out = []
    for named, row in zip(study.controllers, table, strict=True):
        for sample, ep in zip(samples, row, strict=True):
            out.append(run_record(study.name, named.name, sample, ep, limit, wall))
    return out


def _finite(v: float) -> float | None:
    return float(v) if math.isfinite(v) else None


def run_record(study: str, controller: str, sample, ep, limit_rad: float,
               wall: float = 0.0) -> dict[str, Any]:
    """The per-run numbers of one episode (JSON-ready)."""
    sat = fin_saturation(ep, limit_rad)
    metrics = {p: {k: (None if ep.diverged else _finite(v)) for k, v in m.items()}
               for p, m in ep.metrics.items()}
    return {
        "study": study, "controller": controller, "condition": sample.condition,
        "index": sample.index, "fitness": _finite(ep.fitness), "diverged": bool(ep.diverged),
        "reason": ep.reason, "diverged_at": ep.diverged_at, "metrics": metrics,
        "loop_fitness": {p: _finite(lp.fitness) for p, lp in ep.loops.items()},
        "saturation": sat, "saturated": bool(any(v > 0.5 for v in sat.values())),
        "mpc_fallbacks": int(ep.mpc_fallbacks), "wall_time_s": wall,
    }


# ---- backends ------------------------------------------------------------------------------------
DoneFn = Callable[[ChunkTask, list], None]


def _single_threaded_children() -> None:
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")


def run_serial(tasks: Sequence[ChunkTask], on_done: DoneFn, *, workers: int = 1,
               scheduler: str | None = None) -> None:
    for t in tasks:
        on_done(t, execute_chunk(t))


def run_local(tasks: Sequence[ChunkTask], on_done: DoneFn, *, workers: int,
              scheduler: str | None = None, max_restarts: int = 3) -> None:
    """A spawn process pool; rebuilt (unfinished chunks resubmitted) if a worker dies."""
    _single_threaded_children()
    ctx = mp.get_context("spawn")
    pending = {t.key: t for t in tasks}
    restarts = 0
    while pending:
        pool = cf.ProcessPoolExecutor(max_workers=max(1, min(workers, len(pending))),
                                      mp_context=ctx)
        futures = {pool.submit(execute_chunk, t): t for t in pending.values()}
        broken = False
        try:
            for fut in cf.as_completed(futures):
                task = futures[fut]
                try:
                    records = fut.result()
                except cf.process.BrokenProcessPool:
                    broken = True
                    break
                pending.pop(task.key, None)
                on_done(task, records)
        except BaseException:
            pool.shutdown(wait=False, cancel_futures=True)
            raise
        pool.shutdown(wait=not broken, cancel_futures=True)
        if broken:
            restarts += 1
            if restarts > max_restarts:
                raise RuntimeError(f"worker processes died {restarts} times; {len(pending)} "
                                   f"chunk(s) left")


def run_dask(tasks: Sequence[ChunkTask], on_done: DoneFn, *, workers: int,
             scheduler: str | None) -> None:
    """A Dask cluster (``scheduler``) or a local cluster of ``workers`` processes."""
    try:
        from distributed import Client, LocalCluster, as_completed
    except ImportError:  # pragma: no cover - declared dependency
        raise InputError("the dask backend needs dask[distributed]") from None
    _single_threaded_children()
    cluster = None
    if scheduler is None:
        cluster = LocalCluster(n_workers=max(1, workers), threads_per_worker=1, processes=True,
                               dashboard_address=None)
        client = Client(cluster)
    else:
        try:
            client = Client(scheduler, timeout="20s")
        except OSError as exc:
            raise InputError(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    try:
        futures = {client.submit(execute_chunk, t, pure=False, retries=2): t for t in tasks}
        for fut in as_completed(list(futures)):
            on_done(futures[fut], fut.result())
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


_RUNNERS = {"serial": run_serial, "local": run_local, "dask": run_dask}


def run_chunks(tasks: Sequence[ChunkTask], on_done: DoneFn, *, backend: str = "local",
               workers: int | None = None, scheduler: str | None = None) -> None:
    runner = _RUNNERS.get(backend)
    if runner is None:
        raise InputError(f"unknown backend {backend!r}; expected one of {list(BACKENDS)}")
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"--workers must be >= 1, got {n}")
    if scheduler is not None and backend != "dask":
        raise InputError("--scheduler needs --backend dask")
    if backend == "local" and n == 1:
        runner = run_serial
    if tasks:
        runner(tasks, on_done, workers=n, scheduler=scheduler)


# ---- the study -----------------------------------------------------------------------------------
def _order(cfg: RobustnessConfig) -> Callable[[Mapping[str, Any]], tuple]:
    s_idx = {s.name: i for i, s in enumerate(cfg.studies)}
    c_idx = {(s.name, c): i for s in cfg.studies for i, c in enumerate(s.controller_names)}
    k_idx = {c: i for i, c in enumerate(cfg.conditions)}
    return lambda r: (s_idx[r["study"]], c_idx[(r["study"], r["controller"])],
                      k_idx[r["condition"]], r["index"])


def run_robustness(config: str | Path | RobustnessConfig, out: str | Path | None = None, *,
                   workers: int | None = None, backend: str = "local",
                   scheduler: str | None = None, progress: bool | None = None) -> Path:
    """Run a robustness study (a config file or a loaded config) and write its report to ``out``
    (default ``results/<config name>``); return the folder.

    This is the ``auv-mj robustness CONFIG.yaml [--out DIR] [--workers N] [--backend
    local|dask]`` command. Bad input raises :class:`~auv_mj.errors.InputError`.
    """
    from auv_mj.experiment.store import write_text_atomic
    from auv_mj.experiment.yamlio import dump_yaml
    from auv_mj.robustness.report import write_report

    cfg = config if isinstance(config, RobustnessConfig) else load_study_config(config)
    root = Path(out) if out is not None else Path("results") / Path(cfg.source).stem
    if root.exists() and not root.is_dir():
        raise InputError(f"--out {root}: is a file")
    tasks = plan_chunks(cfg)
    total = sum((t.stop - t.start) * len(cfg.study(t.study).controllers) for t in tasks)
    show = sys.stderr.isatty() if progress is None else progress
    from tqdm import tqdm

    bar = tqdm(total=total, unit="run", disable=not show, file=sys.stderr, dynamic_ncols=True,
               desc=cfg.name)
    records: list[dict[str, Any]] = []

    def on_done(task: ChunkTask, recs: list) -> None:
        records.extend(recs)
        bar.update(len(recs))

    t0 = time.perf_counter()
    try:
        run_chunks(tasks, on_done, backend=backend, workers=workers, scheduler=scheduler)
    finally:
        bar.close()
    elapsed = time.perf_counter() - t0
    records.sort(key=_order(cfg))
    root.mkdir(parents=True, exist_ok=True)
    write_text_atomic(root / "config.yaml", dump_yaml(dict(cfg.data)))
    meta = {"wall_time_s": elapsed, "backend": backend, "workers": workers, "chunks": len(tasks),
            "runs": len(records)}
    write_report(root, cfg, records, meta)
    return root
