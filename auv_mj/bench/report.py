"""The plain-text report of a benchmark result (``auv-mj bench`` without ``--json``)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

from auv_mj.bench.common import HEADLINE, SCENARIOS
from auv_mj.bench.measure import MPC_PATHS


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
              "naive_episode_ms": "naive reference",
              "mujoco_episode_batched_old_ms": "batch of 20, old path",
              "linear_episode_old_ms": "linear episode, old path"}
    for key, label in labels.items():
        row = f"{label:28}"
        for name in SCENARIOS:
            r = out[name]
            t = r[key]
            row += f"{t:10.2f}{t / r['floor_ms']:11.2f}x{r['naive_episode_ms'] / t:13.1f}x"
        lines.append(row)
    lines.append("(old path: MPCOptions().per_controller(), the per-controller MPC.solve of "
                 "before issue 14, same run)")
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
                         f"{b['health_check']:8.2f}{b['other']:8.2f}{b['total']:8.2f}"
                         + (f"  (compiled linear rollout, controller + plant: "
                            f"{b['compiled_rollout']:.2f})" if b.get("compiled_rollout") else ""))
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

    for key, title in (("mpc_solve_us", "old path, MPC.solve"),
                       ("mpc_solve_us_compiled", "compiled route, one MPCBatch.step; "
                                                 "warm_active = the compiled active-set solver")):
        lines.append(f"  ({title})")
        for h, s in out[key].items():
            lines.append(f"{h:>4}  {'both':9}{s['median']:8.1f}{s['p95']:8.1f}   {path_cells(s)}")
            for name, ss in s["by_scenario"].items():
                lines.append(f"{'':4}  {name:9}{ss['median']:8.1f}{ss['p95']:8.1f}   "
                             f"{path_cells(ss)}")
    pop_key = next(k for k in out if k.startswith("population_"))
    p = out[pop_key]
    nkey = next(k for k in p if k.startswith("workers_") and k.endswith("_s")
                and k not in ("workers_1_s", "workers_1_split_s"))
    size, nw = pop_key.split("_")[1], nkey[8:-2]
    lines += ["", f"population of {size} MuJoCo episodes ({p['scenario']}), warmed spawn pool:",
              f"  1 worker, one batch         {p['workers_1_s']:8.3f} s",
              f"  {nw} workers, one batch each  {p[nkey]:8.3f} s   speed-up {p['speedup']:.2f}x",
              f"  1 worker, the {nw} shares     {p['workers_1_split_s']:8.3f} s   "
              + f"parallel speed-up {p['parallel_speedup_same_batches']:.2f}x"]
    if "dask" in p:
        d = p["dask"]
        lines.append(f"  {nw}-worker Dask LocalCluster  {d[nkey]:8.3f} s   local pool / Dask "
                     f"{d['local_pool_over_dask']:.2f}x (cluster start-up {d['startup_s']:.1f} s, "
                     "excluded)")
    sc = out["scaling"]
    lines += ["", f"scaling, one MuJoCo model ({sc['scenario']}, {sc['duration_s']:g} s episodes), "
                  "a fresh process per batch:",
              f"{'batch':>8}{'ms / vehicle':>14}{'without build':>15}{'build s':>10}"
              f"{'peak RSS MiB':>14}"]
    lines += [f"{r['batch']:>8}{r['per_vehicle_ms']:14.2f}{r['per_vehicle_without_build_ms']:15.2f}"
              f"{r['build_s']:10.2f}{r['max_rss_mib']:14.1f}" for r in sc["rows"]]
    lines.append(f"  memory per vehicle (slope of the peak RSS): "
                 f"{sc['memory_per_vehicle_kib']:.0f} KiB")
    d = out.get("do_mpc")
    if d:
        lines += ["", f"linear heading episode in do-mpc {d['do_mpc']} (IPOPT via CasADi "
                      f"{d['casadi']}, set-up included): {d['seconds'] * 1e3:.0f} ms, "
                      f"{d['over_auv_mj']:.0f}x auv_mj's ({d['over_auv_mj_old_path']:.0f}x the old "
                      f"path); commands agree to {d['max_abs_command_diff_rad']:.1e} rad"]
    lines += ["", "goals:"]
    for g in out["goals"]:
        cmp_ = "<=" if g["kind"] == "max" else ">="
        lines.append(f"  [{'met' if g['met'] else 'MISSED':6}] {g['goal']:20} {g['scenario']:8} "
                     f"{g['measured']:8.2f} {cmp_} {g['target']:g}")
    lines.append(f"\n(bench took {out['bench_seconds']:.1f} s)")
    return "\n".join(lines)
