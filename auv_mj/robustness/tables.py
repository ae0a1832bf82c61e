"""The tables of a robustness report: ``tables/summary``, ``ranking`` and ``degradation`` (``.md``
and ``.csv``), and the number formats shared with the findings."""

from __future__ import annotations

import csv
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any


from auv_mj.study.store import write_text_atomic
from auv_mj.report.formatting import fmt
from auv_mj.robustness.config import RobustnessConfig, Study
from auv_mj.robustness.summary import METRICS


def _band(q: Mapping[str, float]) -> str:
    if q["p5"] == q["median"] == q["p95"]:  # one run (or all equal)
        return fmt(q["median"])
    return f"{fmt(q['median'])} [{fmt(q['p5'], 3)}, {fmt(q['p95'], 3)}]"


def signed_pct(v: float | None) -> str:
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
        md += ["| " + " | ".join(v if isinstance(v, str) else fmt(v) for v in row) + " |"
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
                rows.append([cond, c, e["n"], _band(e["fitness"]), signed_pct(deg)]
                            + [_band(e["metrics"][p][m]) for p, m, _ in mk]
                            + [f"{100 * e['diverged']:.0f} %", f"{100 * e['saturated']:.0f} %",
                               rank])
                flat = {f"{label.replace(' ', '_')}_{q}": e["metrics"][p][m][q]
                        for p, m, label in mk for q in ("median", "p5", "p95")}
                csv_rows.append([study.name, cond, c, e["n"], e["fitness"]["median"],
                                 e["fitness"]["p5"], e["fitness"]["p95"], deg]
                                + [flat.get(k) for k in mkeys_all]
                                + [e["diverged"], e["saturated"], rank])
        sections.append((f"{study.name}: {scenario_text(study)}", header, rows))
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
                         ", ".join(f"{c} ({fmt(s['stats'][c][cond]['fitness']['median'])})"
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
                rows.append([c, fmt(s["stats"][c]["linear"]["fitness"]["median"])]
                            + [signed_pct(d) for d in degs])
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


def scenario_text(study: Study) -> str:
    sc = study.scenario
    return f"scenario {sc.name}, {sc.speed:g} m/s, {sc.duration:g} s"
