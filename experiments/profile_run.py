"""Where one tuning run of an experiment spends its time: cProfile of one run of one algorithm.

    python experiments/profile_run.py experiments/heading_w1.yaml ibka --variant mujoco_5 [--top 25]

Runs the task once untimed (numba caches, imports), then once under cProfile, and prints the wall
time per episode and the functions by internal time (the same code path as a worker of
`auv-mj run`: :func:`auv_mj.experiment.tasks.execute`). cProfile slows Python-heavy code more than
compiled code: read the shares, not the absolute times.
"""

from __future__ import annotations

import argparse
import cProfile
import pstats
import time

from auv_mj.errors import InputError
from auv_mj.experiment.config import load_config
from auv_mj.experiment.runner import plan_tasks
from auv_mj.experiment.tasks import execute


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("config")
    parser.add_argument("algorithm", help="an algorithm label of the config")
    parser.add_argument("--variant", help="the variant of a config with variants")
    parser.add_argument("--top", type=int, default=25)
    args = parser.parse_args()
    try:
        configs = load_config(args.config, [args.variant] if args.variant else None)
    except InputError as exc:
        parser.error(str(exc))
    if len(configs) != 1:
        names = ", ".join(c.name.split("/", 1)[1] for c in configs)
        parser.error(f"{args.config} has variants ({names}): name one with --variant")
    (cfg,) = configs
    tasks = [t for t in plan_tasks(cfg, "profile", 1) if t.label == args.algorithm]
    if not tasks:
        labels = ", ".join(a.label for a in cfg.algorithms)
        parser.error(f"no algorithm {args.algorithm!r} in {args.config} (has: {labels})")
    execute(tasks[0])
    profiler = cProfile.Profile()
    t0 = time.perf_counter()
    profiler.enable()
    record = execute(tasks[0])
    profiler.disable()
    wall = time.perf_counter() - t0
    print(f"{cfg.name} {args.algorithm}: {wall:.2f} s, {record['episodes']} "
          f"episodes, {wall / record['episodes'] * 1e3:.2f} ms per episode (under cProfile)")
    pstats.Stats(profiler).sort_stats("tottime").print_stats(args.top)


if __name__ == "__main__":
    main()
