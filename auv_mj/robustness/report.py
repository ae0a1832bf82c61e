"""The report of a robustness study (``DIR/``).

* ``runs.json``: every run's numbers (study, controller, condition, sample index, fitness, metrics
  per loop, divergence, fin-limit fractions) and every plant sample's drawn values;
* ``summary.json``: per study, controller and condition the median and 5th/95th percentiles of
  fitness, IAE, ITAE, IAVU and OV, the degradation against the same controller on the linear
  plant, the fractions of runs that diverged or sat at the fin limit (> 50 % of the samples), the
  ranking by median fitness; the timing;
* ``tables/summary.md|csv``, ``tables/ranking.md|csv``, ``tables/degradation.md|csv``;
* ``figures/<study>_boxes.png`` (fitness, IAE, IAVU per condition and controller) and
  ``figures/<study>_worst.png`` (each controller's linear, nominal, median and worst responses,
  worst by fitness and by tracking error IAE);
* ``recording.rrd``: each controller's median, worst-fitness and worst-IAE perturbed runs, re-run
  (the runs are deterministic, so a re-run reproduces the recorded numbers; the summary says if
  one did not);
* ``findings.md``: the results in plain words, with numbers.

Quantiles are linear interpolations over the runs of a condition with a diverged run's metrics
counted as +inf (so a 95th percentile is inf when more than about 5 % of the runs diverged); its
fitness is the closed loop's finite divergence penalty.
"""

from __future__ import annotations

import csv
import math
import re
from collections import defaultdict
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from auv_mj.closedloop import EpisodeResult
from auv_mj.experiment.store import write_json_atomic, write_text_atomic
from auv_mj.perturbations import describe_sample, evaluate_pairs, plant_set_summary
from auv_mj.report.stats import quantile
from auv_mj.robustness.config import RobustnessConfig, Study

METRICS = ("IAE", "ITAE", "IAVU", "OV")
UNPERTURBED = ("linear", "nominal")
PALETTE = ("#D55E00", "#0072B2", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#8C564B",
           "#7F7F7F", "#BCBD22", "#17BECF", "#393B79")


def _inf(v: Any) -> float:
    return math.inf if v is None else float(v)


def _quantiles(values: Sequence[Any]) -> dict[str, float]:
    x = [_inf(v) for v in values]
    if not x:
        return {"median": math.nan, "p5": math.nan, "p95": math.nan, "mean": math.nan}
    p5, med, p95 = (float(v) for v in quantile(x, [0.05, 0.5, 0.95]))
    return {"median": med, "p5": p5, "p95": p95, "mean": float(np.mean(x))}


def _pct(new: float, old: float) -> float | None:
    if not (math.isfinite(new) and math.isfinite(old)) or old == 0:
        return None if not math.isinf(new) else math.inf
    return (new / old - 1.0) * 100.0


def _group(records: Sequence[Mapping[str, Any]]) -> dict[tuple[str, str, str], list[Mapping]]:
    by: dict[tuple[str, str, str], list[Mapping]] = defaultdict(list)
    for r in records:
        by[(r["study"], r["controller"], r["condition"])].append(r)
    return by


def _median_index(recs: Sequence[Mapping[str, Any]]) -> int:
    order = sorted(range(len(recs)), key=lambda i: (_inf(recs[i]["fitness"]), i))
    return order[(len(order) - 1) // 2]


def _worst_index(recs: Sequence[Mapping[str, Any]]) -> int:
    return max(range(len(recs)), key=lambda i: (_inf(recs[i]["fitness"]), -i))


def _tracking(r: Mapping[str, Any]) -> float:
    """Sum of the loops' IAE (+inf for a diverged run)."""
    if r["diverged"]:
        return math.inf
    return sum(_inf(m["IAE"]) for m in r["metrics"].values())


def _worst_tracking_index(recs: Sequence[Mapping[str, Any]]) -> int:
    return max(range(len(recs)), key=lambda i: (_tracking(recs[i]), -i))


def aggregate(cfg: RobustnessConfig, records: Sequence[Mapping[str, Any]]) -> dict[str, Any]:
    """Statistics per study, controller and condition; rankings; pooled median and worst runs."""
    by = _group(records)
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
                    deg = {"fitness": _pct(entry["fitness"]["median"], lin["fitness"]["median"])}
                    for p in planes:
                        pre = f"{p}." if len(planes) > 1 else ""
                        for m in ("IAE", "ITAE", "IAVU"):
                            deg[pre + m] = _pct(entry["metrics"][p][m]["median"],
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


# ---- tables ----------------------------------------------------------------------------------------
def _fmt(v: Any, digits: int = 4) -> str:
    if v is None:
        return "-"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, (int, np.integer)):
        return str(int(v))
    if isinstance(v, (float, np.floating)):
        if math.isnan(v):
            return "-"
        if math.isinf(v):
            return "inf" if v > 0 else "-inf"
        return f"{v:.{digits}g}"
    return str(v)


def _band(q: Mapping[str, float]) -> str:
    if q["p5"] == q["median"] == q["p95"]:  # one run (or all equal)
        return _fmt(q["median"])
    return f"{_fmt(q['median'])} [{_fmt(q['p5'], 3)}, {_fmt(q['p95'], 3)}]"


def _signed_pct(v: float | None) -> str:
    if v is None:
        return "-"
    if math.isinf(v):
        return "+inf %"
    return f"{v:+.1f} %"


def _write_table(root: Path, name: str, sections: Sequence[tuple[str, list[str], list[list[Any]]]],
                 csv_header: list[str], csv_rows: list[list[Any]], title: str,
                 note: str = "") -> None:
    md = [f"# {title}", ""]
    if note:
        md += [note, ""]
    for heading, header, rows in sections:
        md += [f"## {heading}", "", "| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
        md += ["| " + " | ".join(v if isinstance(v, str) else _fmt(v) for v in row) + " |"
               for row in rows]
        md.append("")
    write_text_atomic(root / "tables" / f"{name}.md", "\n".join(md))
    path = root / "tables" / f"{name}.csv"
    with path.open("w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(csv_header)
        for row in csv_rows:
            w.writerow(["" if v is None else (repr(float(v)) if isinstance(v, float) else v)
                        for v in row])


def _metric_keys(study: Study) -> list[tuple[str, str, str]]:
    planes = study.scenario.planes
    return [(p, m, f"{p} {m}" if len(planes) > 1 else m) for p in planes for m in METRICS]


def write_tables(root: Path, cfg: RobustnessConfig, summary: Mapping[str, Any]) -> list[str]:
    paths = []
    # summary
    sections, csv_rows = [], []
    csv_header = ["study", "condition", "controller", "runs", "fitness_median", "fitness_p5",
                  "fitness_p95", "fitness_change_vs_linear_pct"]
    mkeys_all: list[str] = []
    for study in cfg.studies:
        for _, _, label in _metric_keys(study):
            for q in ("median", "p5", "p95"):
                key = f"{label.replace(' ', '_')}_{q}"
                if key not in mkeys_all:
                    mkeys_all.append(key)
    csv_header += mkeys_all + ["diverged_frac", "at_fin_limit_frac", "rank"]
    for study in cfg.studies:
        s = summary[study.name]
        mk = _metric_keys(study)
        header = (["condition", "controller", "runs", "fitness median [p5, p95]", "vs linear"]
                  + [f"{label} median [p5, p95]" for _, _, label in mk]
                  + ["diverged", "at fin limit", "rank"])
        rows = []
        for cond in cfg.conditions:
            for c in study.controller_names:
                e = s["stats"][c][cond]
                rank = s["ranking"][cond].index(c) + 1
                deg = (e.get("degradation_pct") or {}).get("fitness")
                rows.append([cond, c, e["n"], _band(e["fitness"]), _signed_pct(deg)]
                            + [_band(e["metrics"][p][m]) for p, m, _ in mk]
                            + [f"{100 * e['diverged']:.0f} %", f"{100 * e['saturated']:.0f} %",
                               rank])
                flat = {f"{label.replace(' ', '_')}_{q}": e["metrics"][p][m][q]
                        for p, m, label in mk for q in ("median", "p5", "p95")}
                csv_rows.append([study.name, cond, c, e["n"], e["fitness"]["median"],
                                 e["fitness"]["p5"], e["fitness"]["p95"], deg]
                                + [flat.get(k) for k in mkeys_all]
                                + [e["diverged"], e["saturated"], rank])
        sections.append((f"{study.name}: {_scenario_text(study)}", header, rows))
    _write_table(root, "summary", sections, csv_header, csv_rows,
                 f"{cfg.name}: per controller and condition",
                 "median [5th, 95th percentile] over the plant samples of each condition; "
                 "'vs linear': change of the median fitness against the same controller on the "
                 "linear plant; 'at fin limit': runs with more than 50 % of the samples at the "
                 "fin limit; rank by median fitness within the condition.")
    paths.append(str(root / "tables" / "summary.md"))
    # ranking
    sections, csv_rows = [], []
    for study in cfg.studies:
        s = summary[study.name]
        rows = []
        for cond in cfg.conditions:
            order = s["ranking"][cond]
            first = order[0]
            rows.append([cond, first, s["stats"][first][cond]["fitness"]["median"],
                         ", ".join(f"{c} ({_fmt(s['stats'][c][cond]['fitness']['median'])})"
                                   for c in order)])
            csv_rows.append([study.name, cond, first, s["stats"][first][cond]["fitness"]["median"],
                             " > ".join(order)])
        sections.append((study.name, ["condition", "first", "its median fitness",
                                      "order (median fitness)"], rows))
    _write_table(root, "ranking", sections, ["study", "condition", "first", "median_fitness",
                                             "order"], csv_rows,
                 f"{cfg.name}: which controller ranks first under each condition")
    paths.append(str(root / "tables" / "ranking.md"))
    # degradation matrix
    if cfg.linear:
        sections, csv_rows = [], []
        for study in cfg.studies:
            s = summary[study.name]
            rows = []
            for c in study.controller_names:
                degs = [s["stats"][c][cond]["degradation_pct"]["fitness"]
                        for cond in cfg.conditions]
                rows.append([c, _fmt(s["stats"][c]["linear"]["fitness"]["median"])]
                            + [_signed_pct(d) for d in degs])
                csv_rows += [[study.name, c, cond, d] for cond, d in zip(cfg.conditions, degs,
                                                                          strict=True)]
            sections.append((study.name, ["controller", "linear fitness"] + cfg.conditions, rows))
        _write_table(root, "degradation", sections,
                     ["study", "controller", "condition", "fitness_change_vs_linear_pct"],
                     csv_rows, f"{cfg.name}: median fitness against the linear plant",
                     "change of each controller's median fitness against its own fitness on the "
                     "linear plant (the paper's setting).")
        paths.append(str(root / "tables" / "degradation.md"))
    return paths


def _scenario_text(study: Study) -> str:
    sc = study.scenario
    return f"scenario {sc.name}, {sc.speed:g} m/s, {sc.duration:g} s"


# ---- re-running representative runs -------------------------------------------------------------------
def rerun_selected(cfg: RobustnessConfig, summary: Mapping[str, Any]
                   ) -> dict[str, dict[str, dict[str, tuple[EpisodeResult, Mapping]]]]:
    """Per study and controller: the linear, nominal, median and worst perturbed episodes
    (``{study: {controller: {role: (episode, run_ref)}}}``), re-run as one batch per study."""
    out: dict[str, Any] = {}
    samples_cache: dict[str, list] = {}

    def sample(cond: str, index: int):
        if cond not in samples_cache:
            samples_cache[cond] = cfg.plant_set(cond)
        return samples_cache[cond][index]

    for study in cfg.studies:
        s = summary[study.name]
        wanted = []
        for nc in study.controllers:
            roles = {}
            for cond in UNPERTURBED:
                if cond in cfg.conditions:
                    st = s["stats"][nc.name][cond]
                    roles[cond] = {"condition": cond, "index": 0, "fitness": st["fitness"]["median"]}
            pooled = s["pooled_perturbed"].get(nc.name)
            if pooled:
                roles["median"] = pooled["median_run"]
                roles["worst"] = pooled["worst_run"]
                roles["worst_iae"] = pooled["worst_iae_run"]
            for role, ref in roles.items():
                wanted.append((nc, role, ref))
        pairs = [(nc.controller, sample(ref["condition"], ref["index"])) for nc, _, ref in wanted]
        eps = evaluate_pairs(study.scenario, pairs, mpc=cfg.mpc, weights=study.weights)
        res: dict[str, dict[str, Any]] = defaultdict(dict)
        for (nc, role, ref), ep in zip(wanted, eps, strict=True):
            res[nc.name][role] = (ep, ref)
        out[study.name] = dict(res)
    return out


def _rerun_mismatches(reruns: Mapping[str, Any]) -> list[str]:
    bad = []
    for study, per in reruns.items():
        for ctrl, roles in per.items():
            for role, (ep, ref) in roles.items():
                f = _inf(ref.get("fitness"))
                if not math.isclose(ep.fitness, f, rel_tol=1e-9, abs_tol=1e-9):
                    bad.append(f"{study}/{ctrl}/{role}: recorded {f}, re-run {ep.fitness}")
    return bad


# ---- figures --------------------------------------------------------------------------------------
def _file_name(text: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.\-]+", "_", text).strip("_") or "study"


def _color(i: int) -> str:
    return PALETTE[i % len(PALETTE)]


def plot_boxes(cfg: RobustnessConfig, study: Study, records: Sequence[Mapping[str, Any]],
               path: Path) -> Path:
    """Box plots per condition (x) and controller (colour): fitness, then IAE and IAVU per loop."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure
    from matplotlib.patches import Patch

    by = _group(records)
    planes = study.scenario.planes
    panels = [("fitness", None, None)] + [(f"{p} {m}" if len(planes) > 1 else m, p, m)
                                          for p in planes for m in ("IAE", "IAVU")]
    conds = cfg.conditions
    names = study.controller_names
    nc = len(names)
    fig = Figure(figsize=(min(24.0, max(8.0, 0.35 * len(conds) * (nc + 1) + 2.0)),
                          2.8 * len(panels)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(len(panels), 1, squeeze=False, sharex=True)[:, 0]
    width = 0.8 / max(1, nc)
    for ax, (label, plane, metric) in zip(axes, panels, strict=True):
        positive = True
        for j, c in enumerate(names):
            data, pos = [], []
            for k, cond in enumerate(conds):
                recs = by.get((study.name, c, cond), [])
                if plane is None:
                    vals = [_inf(r["fitness"]) for r in recs]
                else:
                    vals = [_inf(None if r["diverged"] else r["metrics"][plane][metric])
                            for r in recs]
                vals = [v for v in vals if math.isfinite(v)]
                if not vals:
                    continue
                positive &= min(vals) > 0
                data.append(vals)
                pos.append(k - 0.4 + width * (j + 0.5))
            if not data:
                continue
            bp = ax.boxplot(data, positions=pos, widths=width * 0.85, whis=(5, 95),
                            patch_artist=True, manage_ticks=False, showfliers=True,
                            flierprops={"markersize": 2.5, "markeredgecolor": _color(j)})
            for box in bp["boxes"]:
                box.set_facecolor(_color(j))
                box.set_alpha(0.55)
                box.set_edgecolor(_color(j))
            for part in ("medians", "whiskers", "caps"):
                for line in bp[part]:
                    line.set_color("black" if part == "medians" else _color(j))
        if positive:
            ax.set_yscale("log")
        ax.set_ylabel(label)
        ax.grid(True, axis="y", alpha=0.3)
        for k in range(1, len(conds)):
            ax.axvline(k - 0.5, color="0.85", lw=0.8)
    axes[-1].set_xticks(range(len(conds)))
    axes[-1].set_xticklabels(conds, rotation=30, ha="right")
    axes[0].legend(handles=[Patch(facecolor=_color(j), alpha=0.55, label=c)
                            for j, c in enumerate(names)], fontsize=8, loc="upper left",
                   ncol=min(4, nc))
    axes[0].set_title(f"{cfg.name} / {study.name}: {_scenario_text(study)} (whiskers 5-95 %)")
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


ROLE_STYLE = {"linear": ("0.5", ":"), "nominal": ("#0072B2", "-"), "median": ("#009E73", "-"),
              "worst_iae": ("#CC79A7", "-"), "worst": ("#D55E00", "-")}
ROLE_LABEL = {"worst": "worst fitness", "worst_iae": "worst IAE"}


def plot_worst(cfg: RobustnessConfig, study: Study, reruns: Mapping[str, Any], path: Path) -> Path:
    """Per controller (column): output vs reference and fin command of its linear, nominal,
    median, worst-fitness and worst-IAE perturbed runs."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    planes = study.scenario.planes
    names = study.controller_names
    fig = Figure(figsize=(4.2 * len(names), 2.8 * 2 * len(planes)))
    FigureCanvasAgg(fig)
    axes = fig.subplots(2 * len(planes), len(names), squeeze=False, sharex="col")
    for j, c in enumerate(names):
        roles = reruns.get(c, {})
        for i, plane in enumerate(planes):
            ax_y, ax_u = axes[2 * i, j], axes[2 * i + 1, j]
            ref_drawn = False
            order = sorted(roles, key=lambda r: list(ROLE_STYLE).index(r) if r in ROLE_STYLE
                           else -1, reverse=True)  # the worst first, underneath
            for role in order:
                ep, ref = roles[role]
                lp = ep.loops[plane]
                color, style = ROLE_STYLE.get(role, ("k", "-"))
                if not ref_drawn:
                    ax_y.plot(ep.t, lp.reference, "k--", lw=1.0, label="reference")
                    ref_drawn = True
                label = (role if role in UNPERTURBED else
                         f"{ROLE_LABEL.get(role, role)}: {ref['condition']} #{ref['index']}")
                if ep.diverged:
                    label += " (diverged)"
                lw = 0.9 if role.startswith("worst") else 1.3
                ax_y.plot(ep.t, lp.output, style, color=color, lw=lw, label=label)
                ax_u.plot(ep.t, np.degrees(lp.command), style, color=color, lw=lw * 0.8)
            unit = "deg" if plane == "steering" else "m"
            ax_y.set_ylabel(f"{'heading' if plane == 'steering' else 'depth'} ({unit})")
            ax_u.set_ylabel("rudder (deg)" if plane == "steering" else "stern planes (deg)")
            if plane == "diving":
                ax_y.invert_yaxis()
            lim = math.degrees(cfg.mpc.fin_limit_rad)
            for v in (-lim, lim):
                ax_u.axhline(v, color="0.7", lw=0.8, ls="--")
            for ax in (ax_y, ax_u):
                ax.grid(True, alpha=0.3)
            if i == 0:
                ax_y.set_title(c, fontsize=10)
                ax_y.legend(fontsize=7, loc="best")
        axes[-1, j].set_xlabel("time (s)")
    fig.suptitle(f"{cfg.name} / {study.name}: linear, nominal, median and worst perturbed runs "
                 f"(worst by fitness and by IAE)", fontsize=11)
    fig.tight_layout()
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    return path


def write_recording(root: Path, cfg: RobustnessConfig, reruns: Mapping[str, Any]) -> str | None:
    from auv_mj.record import record

    eps, names = [], []
    for study in cfg.studies:
        for c in study.controller_names:
            seen = set()
            for role in ("median", "worst", "worst_iae"):
                got = reruns.get(study.name, {}).get(c, {}).get(role)
                if got is None:
                    continue
                ep, ref = got
                if (ref["condition"], ref["index"]) in seen:
                    continue  # the worst IAE run is also the worst-fitness run
                seen.add((ref["condition"], ref["index"]))
                eps.append(ep)
                names.append(f"{study.name}_{c}_{role}_{ref['condition']}_{ref['index']}")
    if not eps:  # no perturbed condition: record the nominal runs
        for study in cfg.studies:
            for c in study.controller_names:
                got = reruns.get(study.name, {}).get(c, {}).get("nominal")
                if got is not None:
                    eps.append(got[0])
                    names.append(f"{study.name}_{c}_nominal")
    if not eps:
        return None
    path = record(root / "recording.rrd", episodes=eps, names=names,
                  recording_id=f"auv_mj:robustness:{cfg.name}")
    return str(path)


# ---- findings -------------------------------------------------------------------------------------
def _source_text(src: Mapping[str, Any]) -> str:
    kind = src.get("source")
    if kind == "baseline":
        return "the non-optimised MPC"
    if kind == "paper":
        return f"the paper's published {src.get('controller', '').upper()} gains (table {src.get('table')})"
    if kind == "results":
        t = src.get("tuned_on") or {}
        where = (f"tuned on the {t.get('plant')} plant" + (f" at {t['speed']:g} m/s" if
                 isinstance(t.get("speed"), (int, float)) else "")
                 + (" with a robust fitness" if t.get("robust") else "")) if t else "tuned"
        return f"best {src.get('algorithm', '').upper()} run of {src.get('dir')} ({where})"
    return src.get("note") or "explicit gains"


def _family_text(spec) -> str:
    if spec.family == "combined":
        return "combined: " + ", ".join(_family_text(m) for m in spec.members)
    extra = ""
    if spec.family == "coefficients":
        extra = f" {spec.options['group']}"
    return f"{spec.family}{extra}, spread {spec.spread:g}"


def findings(cfg: RobustnessConfig, summary: Mapping[str, Any], meta: Mapping[str, Any]) -> str:
    """Plain-words findings with numbers, per study."""
    fams = [f for f in cfg.families]
    lines = [f"# Findings: {cfg.name}", ""]
    n_pert = sum(f.samples for f in fams)
    lines.append(
        f"{meta.get('runs', '?')} closed-loop runs: "
        + ", ".join(f"{s.name} ({len(s.controllers)} controllers)" for s in cfg.studies)
        + f" under the conditions "
        f"{', '.join(cfg.conditions)} ({n_pert} perturbed plants in {len(fams)} families, seed "
        f"{cfg.seed}); {meta.get('wall_time_s', 0.0):.0f} s with the {meta.get('backend')} backend "
        f"({meta.get('workers') or 'all'} workers). The MPC always predicts with its nominal "
        f"linear model: each condition changes only the plant it drives.")
    lines.append("")
    for study in cfg.studies:
        s = summary["studies"][study.name]
        st, rank = s["stats"], s["ranking"]
        names = study.controller_names
        lines += [f"## {study.name}: {_scenario_text(study)}", ""]
        lines += ["Controllers: " + "; ".join(f"**{c.name}** = {_source_text(c.source)}"
                                                for c in study.controllers) + ".", ""]

        def med(c: str, cond: str, st: Mapping[str, Any] = st) -> float:
            return st[c][cond]["fitness"]["median"]

        if "linear" in cfg.conditions:
            order = rank["linear"]
            lines.append(f"- On the linear plant (the paper's setting) **{order[0]}** is best "
                         f"(fitness {_fmt(med(order[0], 'linear'))}); order: "
                         + ", ".join(f"{c} {_fmt(med(c, 'linear'))}" for c in order) + ".")
        if "nominal" in cfg.conditions:
            order = rank["nominal"]
            text = (f"- On the nominal MuJoCo vehicle **{order[0]}** is best (fitness "
                    f"{_fmt(med(order[0], 'nominal'))}); order: "
                    + ", ".join(f"{c} {_fmt(med(c, 'nominal'))}" for c in order) + ".")
            if "linear" in cfg.conditions:
                text += (" Moving from the linear model to the nonlinear vehicle changes the "
                         "fitness by " + ", ".join(
                             f"{c} {_signed_pct(st[c]['nominal']['degradation_pct']['fitness'])}"
                             for c in names) + ".")
                if rank["linear"][0] != order[0]:
                    text += (f" The ranking changes: the linear plant's best ({rank['linear'][0]})"
                             f" is no longer first.")
            lines.append(text)
        if fams:
            wins: dict[str, list[str]] = defaultdict(list)
            for f in fams:
                wins[rank[f.name][0]].append(f.name)
            lines.append("- Under the perturbation families, by median fitness: " + "; ".join(
                f"**{c}** ranks first in {len(wins[c])} of {len(fams)}"
                + (f" ({', '.join(wins[c])})" if wins[c] else "") for c in names
                if wins.get(c)) + ".")
            base = "linear" if cfg.linear else ("nominal" if cfg.nominal else None)
            if base is not None:
                worst_fams = []
                for f in fams:
                    degs = [_pct(med(c, f.name), med(c, base)) for c in names]
                    finite = [d for d in degs if d is not None and math.isfinite(d)]
                    if finite:
                        worst_fams.append((float(np.median(finite)), f.name, degs))
                worst_fams.sort(key=lambda w: -w[0])
                for m, name, degs in worst_fams[:3]:
                    drivers = []
                    for p in study.scenario.planes:
                        for metric in ("IAE", "IAVU"):
                            ch = [_pct(st[c][name]["metrics"][p][metric]["median"],
                                       st[c][base]["metrics"][p][metric]["median"]) for c in names]
                            ch = [x for x in ch if x is not None and math.isfinite(x)]
                            if ch:
                                pre = f"{p} " if len(study.scenario.planes) > 1 else ""
                                drivers.append(f"{pre}{metric} {_signed_pct(float(np.median(ch)))}")
                    lines.append(
                        f"- Family {name} ({_family_text(cfg.family(name))}): the median "
                        f"fitness changes by {_signed_pct(m)} against the {base} plant (median "
                        f"over controllers; per controller: "
                        + ", ".join(f"{c} {_signed_pct(d)}" for c, d in zip(names, degs,
                                                                         strict=True))
                        + (f"; median change of {', '.join(drivers)}" if drivers else "")
                        + ").")
                if len(worst_fams) > 3:
                    m, name, _ = worst_fams[-1]
                    lines.append(f"- Mildest family: {name} ({_signed_pct(m)} against the "
                                 f"{base} plant).")
        pooled = s["pooled_perturbed"]
        div = [(c, pooled[c]["diverged"]) for c in names if c in pooled]
        if div:
            bad = [(c, d) for c, d in div if d > 0]
            if bad:
                lines.append("- Diverged (a finite penalty fitness) in the perturbed runs: "
                             + ", ".join(f"{c} {100 * d:.1f} %" for c, d in bad) + "; by family: "
                             + "; ".join(
                                 f"{f.name}: " + ", ".join(f"{c} {100 * st[c][f.name]['diverged']:.0f} %"
                                                           for c in names
                                                           if st[c][f.name]["diverged"] > 0)
                                 for f in fams if any(st[c][f.name]["diverged"] > 0 for c in names))
                             + ".")
            else:
                lines.append("- No perturbed run diverged.")
            sat = [(c, pooled[c]["saturated"]) for c in names if c in pooled]
            sat_bad = [(c, v) for c, v in sat if v > 0]
            if sat_bad:
                lines.append("- Runs spending more than half of the time at the fin limit: "
                             + ", ".join(f"{c} {100 * v:.1f} %" for c, v in sat_bad)
                             + " of the perturbed runs.")
            else:
                lines.append("- No perturbed run spent more than half of the time at the fin "
                             "limit.")
            spread = ", ".join(
                f"{c} {_fmt(pooled[c]['fitness']['median'])} [{_fmt(pooled[c]['fitness']['p5'], 3)}"
                f", {_fmt(pooled[c]['fitness']['p95'], 3)}]" for c in names if c in pooled)
            lines.append(f"- Over all perturbed runs pooled, fitness median [5 %, 95 %]: {spread}.")
            if cfg.linear:
                tail = [(c, pooled[c]["fitness"]["p95"] / med(c, "linear")) for c in names
                        if c in pooled and med(c, "linear") > 0]
                lines.append("- The 95th percentile of the pooled perturbed runs is "
                             + ", ".join(f"{c} {_fmt(x, 3)}x" for c, x in tail)
                             + " the controller's own linear-plant fitness.")
            worst_c = max((c for c in names if c in pooled),
                          key=lambda c: _inf(pooled[c]["worst_run"]["fitness"]))
            w = pooled[worst_c]["worst_run"]
            sample = cfg.plant_set(w["condition"])[w["index"]]
            lines.append(f"- The single worst run: {worst_c} under {w['condition']} #{w['index']} "
                         f"({describe_sample(sample)}), fitness {_fmt(_inf(w['fitness']))}"
                         + (f", diverged: {w['reason']}" if w["diverged"] else "") + ".")
        lines.append("")
    mism = summary.get("rerun_mismatches") or []
    if mism:
        lines += ["Note: re-running the recorded runs did not reproduce every number: "
                  + "; ".join(mism), ""]
    lines += [("Tables: `tables/summary.md` (all statistics), `tables/ranking.md`, "
               "`tables/degradation.md`; figures in `figures/`; per-run numbers in `runs.json`; "
               "median and worst runs in `recording.rrd`."), ""]
    return "\n".join(lines)


# ---- the whole report -----------------------------------------------------------------------------
def write_report(root: str | Path, cfg: RobustnessConfig, records: Sequence[Mapping[str, Any]],
                 meta: Mapping[str, Any]) -> dict[str, Any]:
    """Write runs.json, summary.json, tables, figures, recording and findings.md into ``root``."""
    root = Path(root)
    plants = {cond: plant_set_summary(cfg.plant_set(cond)) for cond in cfg.conditions}
    write_json_atomic(root / "runs.json", {"name": cfg.name, "seed": cfg.seed, "plants": plants,
                                           "runs": list(records)})
    summary: dict[str, Any] = {"name": cfg.name, "seed": cfg.seed, "conditions": cfg.conditions,
                               "families": [f.to_dict() for f in cfg.families],
                               "studies": aggregate(cfg, records), **dict(meta)}
    outputs: dict[str, Any] = {"tables": write_tables(root, cfg, summary["studies"])}
    if cfg.figures or cfg.rerun:
        reruns = rerun_selected(cfg, summary["studies"])
        summary["rerun_mismatches"] = _rerun_mismatches(reruns)
        if cfg.figures:
            figs = []
            for study in cfg.studies:
                stem = _file_name(study.name)
                figs.append(str(plot_boxes(cfg, study, records,
                                           root / "figures" / f"{stem}_boxes.png")))
                figs.append(str(plot_worst(cfg, study, reruns.get(study.name, {}),
                                           root / "figures" / f"{stem}_worst.png")))
            outputs["figures"] = figs
        if cfg.rerun:
            outputs["recording"] = write_recording(root, cfg, reruns)
    summary["outputs"] = outputs
    write_text_atomic(root / "findings.md", findings(cfg, summary, meta))
    write_json_atomic(root / "summary.json", summary)
    return summary
