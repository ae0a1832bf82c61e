"""Where tasks execute: in-process, in a local process pool, or on a Dask cluster.

Tasks are picklable objects with a ``key``; ``execute(task, progress) -> result`` is a module-level
function given by the study (a tuning run, :func:`auv_mj.experiment.tasks.execute`; a chunk of a
robustness study, :func:`auv_mj.robustness.run.execute_chunk_task`). Every backend takes the
same list of tasks and calls
``on_done(task, record)`` in the main process as each run finishes (the runner writes the record to
disk there, so a cluster needs no shared file system), and ``on_progress(key, nfev)`` as runs
advance. A run is a pure function of its task, so the backend and the number of workers never
change any number.

* ``serial``: in this process, one run after the other (``--workers 1``).
* ``local`` (default): a ``ProcessPoolExecutor`` over the cores, worker processes started with
  ``spawn``. If a worker dies (killed, out of memory), the pool is rebuilt and the unfinished runs
  are resubmitted (up to ``max_restarts`` times); finished runs are already on disk.
* ``dask``: ``dask.distributed`` on the cluster at ``scheduler`` (an address), or on a local
  cluster of worker processes started here when no address is given. Dask reschedules the runs of a
  worker that dies.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing as mp
import os
import queue as queue_mod
import threading
import time
import uuid
from collections.abc import Callable, Sequence
from typing import Any

from auv_mj.errors import InputError
DoneFn = Callable[[Any, Any], None]
ProgressFn = Callable[[str, int], None]
ExecuteFn = Callable[[Any, ProgressFn | None], Any]
BACKENDS = ("local", "dask", "serial")
_THREAD_VARS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS")


def _single_threaded_children() -> None:
    """Runs are parallel already: one BLAS/OpenMP thread per worker process (inherited env)."""
    for var in _THREAD_VARS:
        os.environ.setdefault(var, "1")


class _QueueProgress:
    """Picklable progress reporter that puts (key, nfev) on a queue (a process or Dask queue)."""

    def __init__(self, q: Any):
        self.q = q

    def __call__(self, key: str, nfev: int) -> None:
        try:
            self.q.put((key, nfev))
        except Exception:  # progress is best effort; never fail a run for it
            pass


_WORKER_QUEUE: Any = None  # the progress queue of a local pool worker (set by its initializer)


def _init_local_worker(parent_pid: int, q: Any) -> None:
    """Pool worker start-up: keep the progress queue, and exit if the main process dies."""
    global _WORKER_QUEUE
    _WORKER_QUEUE = q
    threading.Thread(target=_exit_with_parent, args=(parent_pid,), daemon=True).start()


def _exit_with_parent(parent_pid: int, poll_s: float = 1.0) -> None:
    # a killed main process leaves its workers to init (their parent changes): do not linger
    while True:
        time.sleep(poll_s)
        if os.getppid() != parent_pid:
            os._exit(1)


def _execute_local(fn: ExecuteFn, task: Any) -> Any:
    return fn(task, _QueueProgress(_WORKER_QUEUE))


def _execute_dask(fn: ExecuteFn, task: Any, queue_name: str) -> Any:
    from distributed import Queue

    return fn(task, _QueueProgress(Queue(queue_name)))


def run_serial(tasks: Sequence[Any], on_done: DoneFn, on_progress: ProgressFn, *,
               execute: ExecuteFn, workers: int = 1, scheduler: str | None = None) -> None:
    """Run in this process, one task after the other."""
    for task in tasks:
        on_done(task, execute(task, on_progress))


def run_local(tasks: Sequence[Any], on_done: DoneFn, on_progress: ProgressFn, *,
              execute: ExecuteFn, workers: int, scheduler: str | None = None,
              max_restarts: int = 3, poll_s: float = 0.2) -> None:
    """Run on a local process pool; rebuild the pool if a worker dies."""
    _single_threaded_children()
    ctx = mp.get_context("spawn")
    pending = {t.key: t for t in tasks}
    restarts = 0
    progress_q = ctx.Queue()
    try:
        while pending:
            pool = cf.ProcessPoolExecutor(max_workers=max(1, min(workers, len(pending))),
                                          mp_context=ctx, initializer=_init_local_worker,
                                          initargs=(os.getpid(), progress_q))
            futures = {pool.submit(_execute_local, execute, t): t for t in pending.values()}
            broken = False
            try:
                not_done = set(futures)
                while not_done:
                    done, not_done = cf.wait(not_done, timeout=poll_s,
                                             return_when=cf.FIRST_COMPLETED)
                    _drain(progress_q, on_progress)
                    for fut in done:
                        task = futures[fut]
                        try:
                            record = fut.result()
                        except cf.process.BrokenProcessPool:
                            broken = True
                            continue
                        pending.pop(task.key, None)
                        on_done(task, record)
                    if broken:
                        break
            except BaseException:
                pool.shutdown(wait=False, cancel_futures=True)
                _terminate(pool)
                raise
            if broken:
                _terminate(pool)
            pool.shutdown(wait=not broken, cancel_futures=True)
            if broken:
                restarts += 1
                if restarts > max_restarts:
                    raise RuntimeError(f"worker processes died {restarts} times; "
                                       f"{len(pending)} run(s) left (finished runs are saved)")
        _drain(progress_q, on_progress)
    finally:
        progress_q.close()
        progress_q.join_thread()


def _terminate(pool: cf.ProcessPoolExecutor) -> None:
    for proc in list((getattr(pool, "_processes", None) or {}).values()):
        if proc.is_alive():
            proc.terminate()


def _drain(q: Any, on_progress: ProgressFn) -> None:
    while True:
        try:
            key, nfev = q.get_nowait()
        except (queue_mod.Empty, EOFError, OSError):
            return
        on_progress(key, nfev)


def run_dask(tasks: Sequence[Any], on_done: DoneFn, on_progress: ProgressFn, *,
             execute: ExecuteFn, workers: int, scheduler: str | None,
             poll_s: float = 0.2) -> None:
    """Run on a Dask cluster (``scheduler`` address) or on a local cluster started here."""
    try:
        from distributed import Client, LocalCluster, Queue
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
    name = f"auv-mj-progress-{uuid.uuid4().hex}"
    progress_q = Queue(name, client=client)
    try:
        futures = {client.submit(_execute_dask, execute, t, name,
                                 key=f"auv-mj-{uuid.uuid4().hex}-{t.key}", pure=False, retries=2): t
                   for t in tasks}
        not_done = list(futures)
        while not_done:
            done = [f for f in not_done if f.done()]
            if not done:
                time.sleep(poll_s)
            not_done = [f for f in not_done if not f.done() or f not in done]
            _drain_dask(progress_q, on_progress)
            for fut in done:
                on_done(futures[fut], fut.result())  # re-raises a run's exception
        _drain_dask(progress_q, on_progress)
    finally:
        client.close()
        if cluster is not None:
            cluster.close()


def _drain_dask(q: Any, on_progress: ProgressFn) -> None:
    try:
        items = q.get(batch=True, timeout=0)
    except Exception:
        return
    for key, nfev in items or []:
        on_progress(key, nfev)


_RUNNERS: dict[str, Callable[..., None]] = {"serial": run_serial, "local": run_local,
                                             "dask": run_dask}


def run_tasks(tasks: Sequence[Any], on_done: DoneFn, on_progress: ProgressFn, *,
              execute: ExecuteFn, backend: str = "local", workers: int | None = None,
              scheduler: str | None = None) -> None:
    """Dispatch to a backend. ``workers`` None: all cores (local, dask local cluster)."""
    n = check_backend(backend, workers, scheduler)
    if not tasks:
        return
    _RUNNERS[backend](tasks, on_done, on_progress, workers=n, scheduler=scheduler,
                      execute=execute)


def check_backend(backend: str, workers: int | None, scheduler: str | None) -> int:
    """Validate the backend options (before any work or file); return the number of workers."""
    if backend not in _RUNNERS:
        raise InputError(f"unknown backend {backend!r}; expected one of {list(BACKENDS)}")
    n = workers if workers is not None else (os.cpu_count() or 1)
    if n < 1:
        raise InputError(f"--workers must be >= 1, got {n}")
    if scheduler is not None and backend != "dask":
        raise InputError("--scheduler needs --backend dask")
    return n
