"""Cross-study findings of experiment result folders, every number traced to its file.

:func:`findings` reads the ``summary.json`` that :func:`auv_mj.report.experiment.build_report`
writes in every experiment (variant) folder, and computes the statements that span studies:

* ``lens``: how often IBKA's lens-opposition point replaced the leader (the most in one study, and
  in how many studies never);
* ``ibka_equals_bka``: in how many studies IBKA's and BKA's best runs have the same fitness;
* ``claim1``: in how many studies claim 1 holds on the best run and on the median run;
* ``best_median``: per algorithm, in how many studies it has the best median fitness (equal
  iterations; ties credit every tied algorithm);
* ``ibka_significance``: in how many studies IBKA is significantly better / worse than another
  algorithm (Holm-adjusted primary test, :func:`auv_mj.report.stats.ranksum_vs`);
* ``best_run_spread``: the spread of the algorithms' best runs within a study, (max - min) / min
  in percent, its range over studies.

Each statement carries its numbers and the ``summary.json`` files it came from. Written as
``findings.md``, ``findings.json`` and ``findings.csv`` (one row per study).
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from auv_mj.errors import InputError
from auv_mj.report.formatting import fmt
from auv_mj.study.store import write_json_atomic, write_text_atomic

__all__ = ["collect_summaries", "findings", "render_findings", "study_rows", "write_findings"]

ALPHA = 0.05


def collect_summaries(dirs: Sequence[str | Path]) -> list[tuple[Path, dict[str, Any]]]:
    """``(path of summary.json, its content)`` of every experiment folder under ``dirs``."""
    from auv_mj.report.experiment import experiment_dirs

    out = []
    for d in dirs:
        for sub in experiment_dirs(Path(d)):
            path = sub / "summary.json"
            if not path.exists():
                raise InputError(f"{sub}: no summary.json (run `auv-mj report {sub}` first)")
            try:
                out.append((path, json.loads(path.read_text())))
            except json.JSONDecodeError as exc:
                raise InputError(f"{path}: not valid JSON ({exc.msg})") from None
    if not out:
        raise InputError("no experiment folders given")
    return out


def _num(v: Any) -> float:
    return math.inf if v is None else float(v)


def study_rows(summaries: Sequence[tuple[Path, Mapping[str, Any]]]) -> list[dict[str, Any]]:
    """One row per study: its verdicts and the numbers the statements are computed from."""
    rows = []
    for path, s in summaries:
        block = s["equal_iterations"]["summary"]
        algs = list(s["algorithms"])
        medians = {a: _num(block[a]["median"]) for a in algs}
        bests = {a: _num(block[a]["best"]) for a in algs}
        low = min(medians.values())
        claims = s.get("claims") or {}
        imp = claims.get("improvement") or {}
        rank = claims.get("ranking_equal_iterations") or {}
        lens = (s.get("diagnostics") or {}).get("ibka") or {}
        fin = [b for b in bests.values() if math.isfinite(b)]
        spread = (100.0 * (max(fin) - min(fin)) / abs(min(fin))
                  if len(fin) >= 2 and min(fin) != 0 else math.nan)
        rows.append({
            "study": f"{s.get('experiment')}", "plant": s.get("plant"), "speed": s.get("speed"),
            "scenario": s.get("scenario"), "algorithms": " ".join(algs),
            "best_median": " ".join(a for a in algs if medians[a] == low),
            "best_run_spread_pct": spread,
            "ibka_equals_bka": ("ibka" in bests and "bka" in bests
                                and bests["ibka"] == bests["bka"]),
            "lens_accepted": lens.get("lens_accepted"),
            "lens_evaluations": lens.get("lens_evaluations"),
            "claim1_best_run": imp.get("holds_best_run"),
            "claim1_median": imp.get("holds_median"),
            "ibka_significantly_better_than": " ".join(rank.get("significantly_better_than", [])),
            "ibka_significantly_worse_than": " ".join(rank.get("significantly_worse_than", [])),
            "source": str(path),
        })
    return rows


def _sources(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    return [r["source"] for r in rows]


def findings(summaries: Sequence[tuple[Path, Mapping[str, Any]]]) -> dict[str, Any]:
    """The cross-study statements (see the module docstring), each with numbers and sources."""
    rows = study_rows(summaries)
    n = len(rows)
    out: dict[str, Any] = {"studies": n, "statements": [], "rows": rows}

    def state(key: str, text: str, numbers: Mapping[str, Any], used: Sequence[Mapping]) -> None:
        out["statements"].append({"id": key, "text": text, "numbers": dict(numbers),
                                  "sources": _sources(used)})

    lens = [r for r in rows if r["lens_evaluations"]]
    if lens:
        most = max(lens, key=lambda r: r["lens_accepted"])
        never = sum(1 for r in lens if r["lens_accepted"] == 0)
        state("lens", f"IBKA's lens point replaced the leader in at most {most['lens_accepted']} "
              f"of {most['lens_evaluations']} iterations of a study ({most['study']}), and never "
              f"in {never} of {len(lens)} studies.",
              {"max_accepted": most["lens_accepted"], "of_iterations": most["lens_evaluations"],
               "studies_never": never, "studies": len(lens)}, lens)
    both = [r for r in rows if " ibka " in f" {r['algorithms']} " and " bka " in
            f" {r['algorithms']} "]
    if both:
        same = sum(1 for r in both if r["ibka_equals_bka"])
        state("ibka_equals_bka", f"IBKA's and BKA's best runs have the same fitness in {same} of "
              f"{len(both)} studies.", {"same": same, "studies": len(both)}, both)
    c1 = [r for r in rows if r["claim1_best_run"] is not None]
    if c1:
        hb = [r["study"] for r in c1 if r["claim1_best_run"]]
        hm = [r["study"] for r in c1 if r["claim1_median"]]
        state("claim1", f"Claim 1 (IBKA improves IAE and ITAE on the non-optimised MPC) holds on "
              f"the best run in {len(hb)} of {len(c1)} studies and on the median run in "
              f"{len(hm)} of {len(c1)}.",
              {"best_run": len(hb), "median_run": len(hm), "studies": len(c1),
               "best_run_studies": hb, "median_run_studies": hm}, c1)
    counts: dict[str, int] = {}
    for r in rows:
        for a in r["best_median"].split():
            counts[a] = counts.get(a, 0) + 1
    if counts:
        text = "; ".join(f"{a} in {k} of {n}" for a, k in
                         sorted(counts.items(), key=lambda kv: (-kv[1], kv[0])))
        state("best_median", f"Best median fitness at equal iterations (ties credit each): "
              f"{text}.", {"counts": counts, "studies": n}, rows)
    ranked = [r for r in rows if "ibka" in r["algorithms"].split()
              and len(r["algorithms"].split()) > 1]
    if ranked:
        better = sum(1 for r in ranked if r["ibka_significantly_better_than"])
        worse = sum(1 for r in ranked if r["ibka_significantly_worse_than"])
        state("ibka_significance", f"IBKA is significantly better than at least one other "
              f"algorithm in {better} of {len(ranked)} studies and significantly worse than at "
              f"least one in {worse} (Holm-adjusted p < {ALPHA}).",
              {"better": better, "worse": worse, "studies": len(ranked)}, ranked)
    spread = [r for r in rows if math.isfinite(r["best_run_spread_pct"])]
    if spread:
        lo = min(r["best_run_spread_pct"] for r in spread)
        hi = max(r["best_run_spread_pct"] for r in spread)
        state("best_run_spread", f"Within a study the algorithms' best runs lie within "
              f"{fmt(lo, 2)}-{fmt(hi, 2)} % of each other ((max - min) / min).",
              {"min_pct": lo, "max_pct": hi, "studies": len(spread)}, spread)
    return out


def render_findings(result: Mapping[str, Any], command: str) -> str:
    """Markdown: the statements with their sources, then the per-study table."""
    lines = ["# Findings across studies", "", f"Generated by `{command}` from "
             f"{result['studies']} studies' `summary.json`.", ""]
    for st in result["statements"]:
        lines += [f"- **{st['id']}**: {st['text']}",
                  "  Sources: " + ", ".join(f"`{p}`" for p in st["sources"])]
    cols = ["study", "plant", "speed", "scenario", "best_median", "best_run_spread_pct",
            "ibka_equals_bka", "lens_accepted", "lens_evaluations", "claim1_best_run",
            "claim1_median", "ibka_significantly_better_than", "ibka_significantly_worse_than"]
    lines += ["", "| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    for r in result["rows"]:
        lines.append("| " + " | ".join(r[c] or "-" if isinstance(r[c], str) else fmt(r[c], 5)
                                       for c in cols) + " |")
    return "\n".join(lines) + "\n"


def write_findings(dirs: Sequence[str | Path], out: str | Path, command: str) -> dict[str, Any]:
    """Compute the findings of ``dirs`` and write ``findings.md|json|csv`` into ``out``."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    result = findings(collect_summaries(dirs))
    write_text_atomic(out / "findings.md", render_findings(result, command))
    write_json_atomic(out / "findings.json", {"command": command, **result})
    rows = result["rows"]
    with (out / "findings.csv").open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=list(rows[0]))
        w.writeheader()
        w.writerows(rows)
    return result
