"""Statistics of a robustness study's runs: the ``studies`` part of ``summary.json``.

Quantiles and the conventions for diverged runs: see :mod:`auv_mj.robustness.report`.
"""

from __future__ import annotations

import math
from collections import defaultdict
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from auv_mj.report.stats import quantile
from auv_mj.robustness.config import RobustnessConfig

METRICS = ("IAE", "ITAE", "IAVU", "OV")
UNPERTURBED = ("linear", "nominal")


def none_as_inf(v: Any) -> float:
    return math.inf if v is None else float(v)


def _quantiles(values: Sequence[Any]) -> dict[str, float]:
    x = [none_as_inf(v) for v in values]
    if not x:
        return {"median": math.nan, "p5": math.nan, "p95": math.nan, "mean": math.nan}
    p5, med, p95 = (float(v) for v in quantile(x, [0.05, 0.5, 0.95]))
    return {"median": med, "p5": p5, "p95": p95, "mean": float(np.mean(x))}


def pct_change(new: float, old: float) -> float | None:
    if not (math.isfinite(new) and math.isfinite(old)) or old == 0:
        return None if not math.isinf(new) else math.inf
    return (new / old - 1.0) * 100.0


def group_records(records: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, str], list[Mapping]]:
    by: dict[tuple[str, str, str], list[Mapping]] = defaultdict(list)
    for r in records:
        by[(r["study"], r["controller"], r["condition"])].append(r)
    return by


def _median_index(recs: Sequence[Mapping[str, Any]]) -> int:
    order = sorted(range(len(recs)), key=lambda i: (none_as_inf(recs[i]["fitness"]), i))
    return order[(len(order) - 1) // 2]


def _worst_index(recs: Sequence[Mapping[str, Any]]) -> int:
    return max(range(len(recs)), key=lambda i: (none_as_inf(recs[i]["fitness"]), -i))


def _tracking(r: Mapping[str, Any]) -> float:
    """Sum of the loops' IAE (+inf for a diverged run)."""
    if r["diverged"]:
        return math.inf
    return sum(none_as_inf(m["IAE"]) for m in r["metrics"].values())


def _worst_tracking_index(recs: Sequence[Mapping[str, Any]]) -> int:
    return max(range(len(recs)), key=lambda i: (_tracking(recs[i]), -i))


def aggregate(cfg: RobustnessConfig, records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Statistics per study, controller and condition; rankings; pooled median and worst runs."""
    by = group_records(records)
    out: dict[str, Any] = {}
    for study in cfg.studies:
        planes = study.scenario.planes
        stats: dict[str, dict[str, Any]] = {}
        pooled: dict[str, Any] = {}
        for c in study.controller_names:
            stats[c] = {}
            for cond in cfg.conditions:
                recs = by.get((study.name, c, cond), [])
                entry: dict[str, Any] = {
                    "n": len(recs),
                    "fitness": _quantiles([r["fitness"] for r in recs]),
                    "metrics": {p: {m: _quantiles([None if r["diverged"] else
                                                   r["metrics"][p][m] for r in recs])
                                    for m in METRICS} for p in planes},
                    "diverged": float(np.mean([r["diverged"] for r in recs])) if recs else None,
                    "saturated": float(np.mean([r["saturated"] for r in recs])) if recs else None,
                }
                if recs:
                    wi = _worst_index(recs)
                    entry["worst"] = {"index": recs[wi]["index"], "fitness": recs[wi]["fitness"],
                                      "reason": recs[wi]["reason"]}
                stats[c][cond] = entry
            if cfg.linear:
                lin = stats[c]["linear"]
                for entry in stats[c].values():
                    deg = {"fitness": pct_change(entry["fitness"]["median"], lin["fitness"]["median"])}
                    for p in planes:
                        pre = f"{p}." if len(planes) > 1 else ""
                        for m in ("IAE", "ITAE", "IAVU"):
                            deg[pre + m] = pct_change(entry["metrics"][p][m]["median"],
                                                lin["metrics"][p][m]["median"])
                        ov = entry["metrics"][p]["OV"]["median"] - lin["metrics"][p]["OV"]["median"]
                        deg[pre + "OV_points"] = ov
                    entry["degradation_pct"] = deg
            pert = [r for cond in cfg.conditions if cond not in UNPERTURBED
                    for r in by.get((study.name, c, cond), [])]
            if pert:
                pooled[c] = {
                    "n": len(pert),
                    "fitness": _quantiles([r["fitness"] for r in pert]),
                    "diverged": float(np.mean([r["diverged"] for r in pert])),
                    "saturated": float(np.mean([r["saturated"] for r in pert])),
                    "median_run": _run_ref(pert[_median_index(pert)]),
                    "worst_run": _run_ref(pert[_worst_index(pert)]),
                    "worst_iae_run": _run_ref(pert[_worst_tracking_index(pert)]),
                }
        ranking = {}
        for cond in cfg.conditions:
            order = sorted(study.controller_names, key=lambda c, k=cond: (
                stats[c][k]["fitness"]["median"], stats[c][k]["fitness"]["p95"],
                study.controller_names.index(c)))
            ranking[cond] = order
        out[study.name] = {
            "scenario": study.scenario.to_dict(),
            "weights": {p: list(w.as_tuple()) for p, w in study.weights.items()},
            "controllers": {c.name: {"gains": c.controller.to_dict(), "source": dict(c.source)}
                            for c in study.controllers},
            "stats": stats, "pooled_perturbed": pooled, "ranking": ranking,
            "first": {cond: order[0] for cond, order in ranking.items()},
        }
    return out


def _run_ref(r: Mapping[str, Any]) -> dict[str, Any]:
    return {"condition": r["condition"], "index": r["index"], "fitness": r["fitness"],
            "diverged": r["diverged"], "reason": r["reason"]}
