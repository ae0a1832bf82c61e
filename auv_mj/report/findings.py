"""Cross-study findings of result folders (``auv-mj findings``), every number traced to its file.

:func:`collect` sorts the folders under the given DIRs by what they hold: experiment (variant)
folders with the ``summary.json`` that :func:`auv_mj.report.experiment.build_report` writes;
robustness folders (``study.json`` of kind robustness, ``summary.json``); tuners reports
(``tuners/tuners.json``); any other folder with a ``findings.json`` of statements (e.g. the
controllers study). From the experiments :func:`findings` computes the statements that span
studies:

* ``lens``: how often IBKA's lens-opposition point replaced the leader (the most in one study, and
  in how many studies never);
* ``ibka_equals_bka``: in how many studies IBKA's and BKA's best runs have the same fitness;
* ``claim1``: in how many studies claim 1 holds on the best run and on the median run;
* ``best_median``: per algorithm, in how many studies it has the best median fitness (equal
  iterations; ties credit every tied algorithm), and the same for each WOA reading alone
  (``best_median_without_<label>``: the comparison without the other WOA variant);
* ``ibka_significance``: in how many studies IBKA is significantly better / worse than another
  algorithm (Holm-adjusted primary test, :func:`auv_mj.report.stats.ranksum_vs`);
* ``best_run_spread``: the spread of the algorithms' best runs within a study, (max - min) / min
  in percent, its range over studies;

and the robustness, tuners and other statements come from :mod:`auv_mj.report.findings_studies`.
Each statement carries its numbers and the files it came from. Written as ``findings.md``,
``findings.json``, ``findings.csv`` (one row per experiment), ``robustness.csv`` (per robustness
study and controller: median fitness per condition), ``robustness_groups.csv`` (per group of
runs and condition: median and spread) and ``tuners.csv``.
"""

from __future__ import annotations

import csv
import json
import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from auv_mj.errors import InputError
from auv_mj.report.findings_studies import (
    other_statements,
    robustness_findings,
    tuners_findings,
)
from auv_mj.report.formatting import fmt
from auv_mj.study.store import write_json_atomic, write_text_atomic

__all__ = ["Sources", "collect", "collect_summaries", "findings", "render_findings", "study_rows",
           "write_findings"]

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


@dataclass
class Sources:
    """The result files :func:`findings` reads, ``(path, content)`` per kind."""

    experiments: list[tuple[Path, dict[str, Any]]] = field(default_factory=list)
    robustness: list[tuple[Path, dict[str, Any]]] = field(default_factory=list)
    tuners: list[tuple[Path, dict[str, Any]]] = field(default_factory=list)
    other: list[tuple[Path, dict[str, Any]]] = field(default_factory=list)


def _read_json(path: Path) -> dict[str, Any]:
    try:
        return json.loads(path.read_text())
    except json.JSONDecodeError as exc:
        raise InputError(f"{path}: not valid JSON ({exc.msg})") from None


def _is_ours(data: Mapping[str, Any]) -> bool:
    """A findings.json this command wrote (not a study's own)."""
    return str(data.get("command", "")).startswith("auv-mj findings")


def collect(dirs: Sequence[str | Path]) -> Sources:
    """Every result file under ``dirs`` that :func:`findings` reads (see the module docstring).
    A DIR is an experiment folder or a folder of them (two levels, as ``auv-mj report``), a
    robustness folder, a folder holding ``tuners/``, or a folder with its own ``findings.json``;
    a folder of such folders is searched one level down."""
    from auv_mj.report.experiment import experiment_dirs
    from auv_mj.study.folder import folder_kind

    out = Sources()
    seen: set[Path] = set()  # folders visited
    read: set[Path] = set()  # experiment folders read

    def visit(d: Path, depth: int) -> None:
        if d.resolve() in seen or not d.is_dir():
            return
        seen.add(d.resolve())
        kind = folder_kind(d)
        if kind == "robustness":
            if not (d / "summary.json").exists():
                raise InputError(f"{d}: robustness folder without summary.json (finish it "
                                 f"with `auv-mj robustness CONFIG --out {d} --resume`)")
            out.robustness.append((d / "summary.json", _read_json(d / "summary.json")))
            return
        if (d / "tuners" / "tuners.json").exists():
            out.tuners.append((d / "tuners" / "tuners.json",
                               _read_json(d / "tuners" / "tuners.json")))
        if (d / "findings.json").exists() and kind != "experiment":
            data = _read_json(d / "findings.json")
            if not _is_ours(data):
                out.other.append((d / "findings.json", data))
        try:
            exps = experiment_dirs(d)
        except InputError:
            exps = []
        for sub in exps:
            if sub.resolve() in read:
                continue
            read.add(sub.resolve())
            path = sub / "summary.json"
            if not path.exists():
                raise InputError(f"{sub}: no summary.json (run `auv-mj report {sub}` first)")
            out.experiments.append((path, _read_json(path)))
        if depth > 0 and kind is None and not (d / "config.yaml").exists():
            for p in sorted(d.iterdir()):
                if p.is_dir() and folder_kind(p) != "experiment" and p.name != "tuners":
                    visit(p, depth - 1)

    for d in dirs:
        visit(Path(d), 1)
    if not (out.experiments or out.robustness or out.tuners or out.other):
        raise InputError("no result folders found under " + ", ".join(str(d) for d in dirs))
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
        eq = claims.get("ranking_equal_evaluations") or {}
        lens = (s.get("diagnostics") or {}).get("ibka") or {}
        fin = [b for b in bests.values() if math.isfinite(b)]
        spread = (100.0 * (max(fin) - min(fin)) / abs(min(fin))
                  if len(fin) >= 2 and min(fin) != 0 else math.nan)
        rows.append({
            "study": f"{s.get('experiment')}", "plant": s.get("plant"), "speed": s.get("speed"),
            "scenario": s.get("scenario"), "algorithms": " ".join(algs),
            "best_median": " ".join(a for a in algs if medians[a] == low),
            "best_run_spread_pct": spread,
            "_medians": medians,
            "ibka_equals_bka": ("ibka" in bests and "bka" in bests
                                and bests["ibka"] == bests["bka"]),
            "lens_accepted": lens.get("lens_accepted"),
            "lens_evaluations": lens.get("lens_evaluations"),
            "claim1_best_run": imp.get("holds_best_run"),
            "claim1_median": imp.get("holds_median"),
            "ibka_significantly_better_than": " ".join(rank.get("significantly_better_than", [])),
            "ibka_significantly_worse_than": " ".join(rank.get("significantly_worse_than", [])),
            "order_by_median": rank.get("order_by_median"),
            "p_holm_vs_ibka": _p_text(rank.get("p_values")),
            "ibka_best_run_IAE_pct": (imp.get("best_run") or {}).get("IAE"),
            "ibka_best_run_ITAE_pct": (imp.get("best_run") or {}).get("ITAE"),
            "ibka_best_run_fitness_pct": (imp.get("best_run") or {}).get("fitness"),
            "ibka_median_run_IAE_pct": (imp.get("median_run") or {}).get("IAE"),
            "ibka_median_run_ITAE_pct": (imp.get("median_run") or {}).get("ITAE"),
            "evaluations_per_run": " ".join(f"{a}={'/'.join(str(n) for n in v)}" for a, v in
                                            (s.get("evaluations_per_run") or {}).items()),
            "equal_evaluations": s.get("equal_evaluations"),
            "equal_evaluations_exact": s.get("equal_evaluations_exact", False),
            "order_by_median_equal_evaluations": eq.get("order_by_median"),
            "ibka_significantly_better_than_equal_evaluations":
                " ".join(eq.get("significantly_better_than", [])),
            "ibka_significantly_worse_than_equal_evaluations":
                " ".join(eq.get("significantly_worse_than", [])),
            "p_holm_vs_ibka_equal_evaluations": _p_text(eq.get("p_values")),
            "wall_time_s": s.get("wall_time_s"),
            "source": str(path),
        })
    return rows


def _p_text(p: Mapping[str, Any] | None) -> str:
    """``woa=0.0051 pso=0.31``: Holm-adjusted p-values against IBKA, 2 significant digits."""
    return " ".join(f"{a}={fmt(v, 2)}" for a, v in (p or {}).items())


def _sources(rows: Sequence[Mapping[str, Any]]) -> list[str]:
    return [r["source"] for r in rows]


def findings(sources: Sources | Sequence[tuple[Path, Mapping[str, Any]]]) -> dict[str, Any]:
    """The cross-study statements (see the module docstring), each with numbers and sources.
    ``sources``: :func:`collect`'s result, or the experiments' ``(path, summary)`` alone."""
    src = sources if isinstance(sources, Sources) else Sources(experiments=list(sources))
    rows = study_rows(src.experiments)
    n = len(rows)
    out: dict[str, Any] = {"studies": n, "statements": [], "rows": rows, "robustness_rows": [],
                           "robustness_groups": [], "tuners_rows": []}
    _experiment_statements(out, rows)
    for r in rows:
        r.pop("_medians")
    for path, summary in src.robustness:
        st, r, g = robustness_findings(path, summary)
        out["statements"] += st
        out["robustness_rows"] += r
        out["robustness_groups"] += g
    for path, data in src.tuners:
        st, r = tuners_findings(path, data)
        out["statements"] += st
        out["tuners_rows"] += r
    for path, data in src.other:
        out["statements"] += other_statements(path, data)
    return out


def _experiment_statements(out: dict[str, Any], rows: list[dict[str, Any]]) -> None:
    n = len(rows)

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
    # claim 2 under each reading of WOA: the comparison without the other variant
    both = [r for r in rows if {"woa", "woa_dim"} <= set(r["algorithms"].split())]
    for keep, drop in (("woa", "woa_dim"), ("woa_dim", "woa")):
        if not both:
            break
        per: dict[str, int] = {}
        for r in both:
            algs = [a for a in r["algorithms"].split() if a != drop]
            med = {a: r["_medians"][a] for a in algs}
            low = min(med.values())
            for a in algs:
                if med[a] == low:
                    per[a] = per.get(a, 0) + 1
        text = "; ".join(f"{a} in {k} of {len(both)}" for a, k in
                         sorted(per.items(), key=lambda kv: (-kv[1], kv[0])))
        state(f"best_median_without_{drop}", f"Best median fitness at equal iterations with "
              f"{keep} as the only WOA (without {drop}): {text}.",
              {"counts": per, "studies": len(both)}, both)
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


def _cell(v: Any) -> str:
    return (v or "-") if isinstance(v, str) else fmt(v, 5)


def _table(rows: Sequence[Mapping[str, Any]], cols: Sequence[str]) -> list[str]:
    lines = ["| " + " | ".join(cols) + " |", "|" + "---|" * len(cols)]
    lines += ["| " + " | ".join(_cell(r.get(c)) for c in cols) + " |" for r in rows]
    return lines


EXPERIMENT_TABLES = (
    ("Verdicts per study (equal iterations)",
     ["study", "plant", "speed", "scenario", "best_median", "order_by_median", "p_holm_vs_ibka",
      "best_run_spread_pct", "ibka_equals_bka", "lens_accepted", "lens_evaluations",
      "ibka_significantly_better_than", "ibka_significantly_worse_than"]),
    ("Claim 1: IBKA against the non-optimised MPC, percent change",
     ["study", "ibka_best_run_IAE_pct", "ibka_best_run_ITAE_pct", "ibka_best_run_fitness_pct",
      "claim1_best_run", "ibka_median_run_IAE_pct", "ibka_median_run_ITAE_pct", "claim1_median",
      "wall_time_s"]),
    ("At equal evaluations",
     ["study", "evaluations_per_run", "equal_evaluations", "equal_evaluations_exact",
      "order_by_median_equal_evaluations", "p_holm_vs_ibka_equal_evaluations",
      "ibka_significantly_better_than_equal_evaluations",
      "ibka_significantly_worse_than_equal_evaluations"]),
)


def render_findings(result: Mapping[str, Any], command: str) -> str:
    """Markdown: the statements with their sources, then the tables."""
    lines = ["# Findings across studies", "", f"Generated by `{command}` from "
             f"{result['studies']} experiments' `summary.json`"
             + (", robustness and tuners reports" if result.get("robustness_rows")
                or result.get("tuners_rows") else "") + ".", ""]
    for st in result["statements"]:
        lines += [f"- **{st['id']}**: {st['text']}",
                  "  Sources: " + ", ".join(f"`{p}`" for p in st["sources"])]
    if result["rows"]:
        for title, cols in EXPERIMENT_TABLES:
            lines += ["", f"## {title}", ""] + _table(result["rows"], cols)
    rob = result.get("robustness_rows") or []
    for study in dict.fromkeys(r["study"] for r in rob):
        rs = [r for r in rob if r["study"] == study]
        conds = [k for k in rs[0] if k not in ("study", "controller", "source",
                                                "linear_to_nominal_pct", "first_in_families")]
        lines += ["", f"## Robustness, {study}: median fitness per condition", "",
                  f"Source: `{rs[0]['source']}`.", ""]
        lines += _table(rs, ["controller", *conds, "linear_to_nominal_pct", "first_in_families"])
    groups = result.get("robustness_groups") or []
    if groups:
        lines += ["", "## Robustness, groups of runs: median [min, max] over the runs' "
                  "controllers of their median fitness", ""]
        lines += _table(groups, ["study", "group", "runs", "condition", "median", "min", "max"])
    tun = result.get("tuners_rows") or []
    if tun:
        lines += ["", "## Tuners: lowest median best fitness per study and budget", ""]
        lines += _table(tun, ["study", "budget", "lowest_median", "median_best",
                              "differs_from_ibka", "source"])
    return "\n".join(lines) + "\n"


def _write_csv(path: Path, rows: Sequence[Mapping[str, Any]]) -> None:
    if not rows:
        return
    names = list(dict.fromkeys(k for r in rows for k in r))
    with path.open("w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=names)
        w.writeheader()
        w.writerows(rows)


#: The small text reports of each kind of source, copied by ``--copy-sources``.
REPORT_FILES = {
    "experiments": ("claims.md", "tables/results.md", "tables/equal_evaluations.md"),
    "robustness": ("findings.md", "tables/summary.md", "tables/ranking.md",
                   "tables/degradation.md"),
    "tuners": ("findings.md", "tables/evaluations_to_target.md", "tables/paired_vs_ibka.md"),
    "other": ("findings.md",),
}


def copy_reports(sources: Sources, out: Path) -> list[Path]:
    """Copy each source's text reports (:data:`REPORT_FILES`) to ``out/sources/<its path>``, so
    a snapshot carries the per-study numbers its statements cite."""
    copied = []
    for kind, files in REPORT_FILES.items():
        for path, _ in getattr(sources, kind):
            folder = path.parent
            rel = Path(*[p for p in folder.parts if p not in ("..", ".", "/")])
            for name in files:
                src = folder / name
                if src.exists():
                    dst = out / "sources" / rel / name
                    dst.parent.mkdir(parents=True, exist_ok=True)
                    write_text_atomic(dst, src.read_text())
                    copied.append(dst)
    return copied


def write_findings(dirs: Sequence[str | Path], out: str | Path, command: str,
                   copy_sources: bool = False) -> dict[str, Any]:
    """Compute the findings of ``dirs`` and write ``findings.md|json|csv`` (and the robustness and
    tuners tables as CSV) into ``out``; with ``copy_sources`` also the sources' text reports."""
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    sources = collect(dirs)
    result = findings(sources)
    write_text_atomic(out / "findings.md", render_findings(result, command))
    write_json_atomic(out / "findings.json", {"command": command, **result})
    _write_csv(out / "findings.csv", result["rows"])
    _write_csv(out / "robustness.csv", result["robustness_rows"])
    _write_csv(out / "robustness_groups.csv", result["robustness_groups"])
    _write_csv(out / "tuners.csv", result["tuners_rows"])
    if copy_sources:
        copy_reports(sources, out)
    return result
