"""``auv-mj run``: plan the runs of an experiment, execute them on a backend, write the results.

Every (algorithm, run index) is one task. Finished runs are written at once (atomically) by the main
process; with ``resume`` the runs already on disk (for the same config hash) are skipped, so an
interrupted experiment continues where it stopped and ends with exactly the files an uninterrupted
one would have. After the runs: the non-optimised baseline on the same scenario and plant. The
report (tables, figures, Rerun recording, claims) is built on top by :mod:`auv_mj.report.experiment`
(``auv-mj run`` does both).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Sequence
from pathlib import Path

from auv_mj.closedloop import baseline_controller, run_episode
from auv_mj.experiment.backends import run_tasks
from auv_mj.experiment.config import ExperimentConfig, resolved_dict
from auv_mj.experiment.store import ResultStore, config_hash
from auv_mj.experiment.tasks import RunTask, run_seed
from auv_mj.optim import METHODS


def run_budget(cfg: ExperimentConfig, label: str) -> int:
    """Evaluations one run of ``label`` costs."""
    if cfg.budget.evaluations is not None:
        return cfg.budget.evaluations
    cls = METHODS[cfg.algorithm(label).method]
    pop = cfg.budget.pop_size
    return cls.initial_evals(pop) + cfg.budget.iterations * cls.evals_per_iteration(pop)


def plan_tasks(cfg: ExperimentConfig, chash: str, runs: int) -> list[RunTask]:
    variant = cfg.name.split("/", 1)[1] if "/" in cfg.name else None
    return [RunTask(data=cfg.data, source=cfg.source, variant=variant, label=a.label, run=i,
                    seed=run_seed(cfg.seed, i), config_hash=chash)
            for a in cfg.algorithms for i in range(runs)]


class _Progress:
    """A tqdm bar over evaluations, with runs done and time left (quiet when not a terminal)."""

    def __init__(self, cfg: ExperimentConfig, tasks: Sequence[RunTask], done: int, enabled: bool):
        from tqdm import tqdm

        self.budget = {t.key: run_budget(cfg, t.label) for t in tasks}
        self.total_runs = len(tasks) + done
        self.runs_done = done
        self.seen: dict[str, int] = {}
        self.bar = tqdm(total=sum(self.budget.values()), unit="eval", disable=not enabled,
                        desc=self._desc(), dynamic_ncols=True, file=sys.stderr)

    def _desc(self) -> str:
        return f"runs {self.runs_done}/{self.total_runs}"

    def progress(self, key: str, nfev: int) -> None:
        nfev = min(nfev, self.budget.get(key, nfev))
        delta = nfev - self.seen.get(key, 0)
        if delta > 0:
            self.seen[key] = nfev
            self.bar.update(delta)

    def finished(self, key: str) -> None:
        self.progress(key, self.budget.get(key, 0))
        self.runs_done += 1
        self.bar.set_description(self._desc())

    def close(self) -> None:
        self.bar.close()


def run_experiment(cfg: ExperimentConfig, out: str | Path, *, workers: int | None = None,
                   backend: str = "local", scheduler: str | None = None, resume: bool = False,
                   runs: int | None = None, progress: bool | None = None) -> Path:
    """Run (or finish, with ``resume``) one experiment into the folder ``out``; return it."""
    n_runs = cfg.runs if runs is None else int(runs)
    if n_runs < 1:
        from auv_mj.errors import InputError

        raise InputError(f"--runs must be >= 1, got {n_runs}")
    cfg = dataclasses.replace(cfg, runs=n_runs)
    resolved = resolved_dict(cfg)
    chash = config_hash(resolved)
    store = ResultStore(out)
    store.prepare(resolved, chash, resume=resume)
    tasks = plan_tasks(cfg, chash, n_runs)
    todo = [t for t in tasks if not store.has_run(t.label, t.run, chash)]
    show = sys.stderr.isatty() if progress is None else progress
    bar = _Progress(cfg, todo, len(tasks) - len(todo), show)
    t0 = time.perf_counter()

    def on_done(task: RunTask, record: dict) -> None:
        store.save_run(record)
        bar.finished(task.key)

    try:
        run_tasks(todo, on_done, bar.progress, backend=backend, workers=workers,
                  scheduler=scheduler)
    finally:
        bar.close()
    elapsed = time.perf_counter() - t0
    _write_baseline(cfg, store)
    meta = store.read_json("timing.json") or {"sessions": []}
    meta["sessions"].append({"runs": len(todo), "wall_time_s": elapsed, "backend": backend,
                             "workers": workers})
    store.write_json("timing.json", meta)
    return store.root


def _write_baseline(cfg: ExperimentConfig, store: ResultStore) -> None:
    """The protocol's non-optimised MPC on the experiment's scenario and plant."""
    controller = baseline_controller(cfg.scenario)
    ep = run_episode(cfg.scenario, controller, plant=cfg.plant, mpc=cfg.mpc, weights=cfg.weights)
    store.write_json("baseline.json", {"controller": controller.to_dict(), "fitness": ep.fitness,
                                       "metrics": ep.metrics, "diverged": ep.diverged,
                                       "reason": ep.reason})
