"""The one pipeline every study runs on: validated config -> pure seeded tasks -> backend -> store
-> report.

A study (an experiment, a robustness study, ...) is a small class implementing :class:`Study`:

* ``kind``: the folder kind it writes (``study.json``; a folder of another kind is refused);
* ``prepare(resume)``: check and initialise its results folder (refuse to mix configs);
* ``plan()``: its tasks, each a picklable frozen dataclass with a ``key``, and a pure function of
  its data and seed (so no number depends on the backend, the workers or the order);
* ``execute``: the module-level function ``execute(task, progress) -> record`` a worker runs;
* ``finished(tasks)``: the keys of the tasks already on disk (for ``--resume``);
* ``save(task, record)``: write one finished task's record, atomically, in the main process;
* ``weight(task)``: its cost in progress units (evaluations, episodes);
* ``finish(run)``: everything after the tasks (baseline, tables, report).

:func:`run_study` claims the folder (kind check and lock, :mod:`auv_mj.study.folder`), then runs
prepare, plan, the backend (:mod:`auv_mj.study.backends`) and finish, with one progress bar.
"""

from __future__ import annotations

import dataclasses
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any, ClassVar, Protocol

from auv_mj.study.backends import ExecuteFn, check_backend, run_tasks
from auv_mj.study.folder import claim_folder


class Task(Protocol):
    """A unit of work: picklable, pure, identified by ``key`` (unique within the study)."""

    @property
    def key(self) -> str: ...


@dataclasses.dataclass(frozen=True)
class StudyRun:
    """What one session of a study did: tasks planned, found on disk, run; its wall time (s)."""

    planned: int
    resumed: int
    ran: int
    wall_time_s: float
    backend: str
    workers: int | None


class Study(Protocol):
    """The parts a study provides to :func:`run_study` (see the module docstring)."""

    kind: ClassVar[str]
    root: Path
    execute: ExecuteFn

    def prepare(self, resume: bool) -> None: ...

    def plan(self) -> Sequence[Any]: ...

    def finished(self, tasks: Sequence[Any]) -> set[str]: ...

    def save(self, task: Any, record: Any) -> None: ...

    def weight(self, task: Any) -> int: ...

    def finish(self, run: StudyRun) -> None: ...


class ProgressBar:
    """A tqdm bar over the work units of the tasks, with tasks done (quiet when not enabled)."""

    def __init__(self, weights: Mapping[str, int], *, done_units: int, done_tasks: int,
                 total_tasks: int, unit: str, label: str, enabled: bool):
        from tqdm import tqdm

        self.weights = dict(weights)
        self.total_tasks, self.tasks_done, self.label = total_tasks, done_tasks, label
        self.seen: dict[str, int] = {}
        self.bar = tqdm(total=sum(self.weights.values()) + done_units, initial=done_units,
                        unit=unit, disable=not enabled, desc=self._desc(), dynamic_ncols=True,
                        file=sys.stderr)

    def _desc(self) -> str:
        return f"{self.label} {self.tasks_done}/{self.total_tasks}"

    def progress(self, key: str, units: int) -> None:
        """Task ``key`` has done ``units`` of its work (reported by the worker, monotone)."""
        units = min(units, self.weights.get(key, units))
        delta = units - self.seen.get(key, 0)
        if delta > 0:
            self.seen[key] = units
            self.bar.update(delta)

    def finished(self, key: str) -> None:
        self.progress(key, self.weights.get(key, 0))
        self.tasks_done += 1
        self.bar.set_description(self._desc())

    def close(self) -> None:
        self.bar.close()


def run_study(study: Study, *, backend: str = "local", workers: int | None = None,
              scheduler: str | None = None, resume: bool = False, progress: bool | None = None,
              label: str = "tasks", unit: str = "task") -> StudyRun:
    """Run (or, with ``resume``, finish) ``study`` in its folder; see the module docstring."""
    check_backend(backend, workers, scheduler)
    with claim_folder(study.root, study.kind):
        study.prepare(resume)
        tasks = list(study.plan())
        done = study.finished(tasks)
        todo = [t for t in tasks if t.key not in done]
        show = sys.stderr.isatty() if progress is None else progress
        bar = ProgressBar({t.key: study.weight(t) for t in todo},
                          done_units=sum(study.weight(t) for t in tasks if t.key in done),
                          done_tasks=len(tasks) - len(todo), total_tasks=len(tasks), unit=unit,
                          label=label, enabled=show)

        def on_done(task: Any, record: Any) -> None:
            study.save(task, record)
            bar.finished(task.key)

        t0 = time.perf_counter()
        try:
            run_tasks(todo, on_done, bar.progress, execute=study.execute, backend=backend,
                      workers=workers, scheduler=scheduler)
        finally:
            bar.close()
        run = StudyRun(planned=len(tasks), resumed=len(tasks) - len(todo), ran=len(todo),
                       wall_time_s=time.perf_counter() - t0, backend=backend, workers=workers)
        study.finish(run)
        return run
