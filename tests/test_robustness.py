"""The robustness study: config and controller sources, a tiny study end to end, independence from
the number of workers, report statistics, config errors."""

from __future__ import annotations

import copy
import json
import math
import shutil
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_mj.closedloop import BASELINE_GAINS
from auv_mj.errors import InputError
from auv_mj.robustness import load_study_config, run_robustness
from auv_mj.robustness.config import rebuild
from auv_mj.robustness.report import aggregate

ROOT = Path(__file__).resolve().parents[1]

TINY = """\
name: tiny_study
seed: 3
plant: {rpm_limit: 4500}
chunk_size: 2
studies:
  - name: heading
    scenario: {preset: heading, duration: 3}
    weights: W1
    controllers:
      - {name: base, baseline: true}
      - {name: paper, paper: {table: "3/5", controller: ibka}}
  - name: depth
    scenario: {preset: depth_feasible, duration: 3}
    controllers:
      - {baseline: true}
      - {name: tuned, gains: {diving: {q: [19.5, 14.0, 26.4, 13.0], r: [0.76], horizon: 8}}}
conditions:
  linear: true
  nominal: true
  families:
    - {family: coefficients, group: added_mass, spread: 0.2, samples: 3}
    - {family: current, spread: 0.5, samples: 2}
    - {family: sensor_noise, spread: 1.0, samples: 2}
    - {family: input_delay, spread: 2, samples: 1}
    - {family: speed, spread: 0.2, samples: 2}
outputs: {figures: OUTPUTS, rerun: OUTPUTS}
"""


def write(tmp_path: Path, text: str, name: str = "study.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def tiny(tmp_path: Path, outputs: bool = True) -> Path:
    return write(tmp_path, TINY.replace("OUTPUTS", "true" if outputs else "false"))


def _runs(root: Path) -> list[dict]:
    runs = json.loads((root / "runs.json").read_text())["runs"]
    for r in runs:
        r.pop("wall_time_s")
    return runs


def test_tiny_study_writes_every_report_file(tmp_path):
    out = run_robustness(tiny(tmp_path), tmp_path / "out", workers=1, progress=False)
    for name in ("config.yaml", "runs.json", "summary.json", "findings.md", "recording.rrd",
                 "tables/summary.md", "tables/summary.csv", "tables/ranking.md",
                 "tables/ranking.csv", "tables/degradation.md", "tables/degradation.csv",
                 "figures/heading_boxes.png", "figures/heading_worst.png",
                 "figures/depth_boxes.png", "figures/depth_worst.png"):
        assert (out / name).is_file() and (out / name).stat().st_size > 0, name
    data = json.loads((out / "runs.json").read_text())
    runs = data["runs"]
    n_plants = 2 + 3 + 2 + 2 + 1 + 2
    assert len(runs) == 2 * 2 * n_plants
    assert {r["condition"] for r in runs} == {"linear", "nominal", "coefficients_added_mass",
                                              "current", "sensor_noise", "input_delay", "speed"}
    assert len(data["plants"]["current"]) == 2 and "current_speed" in data["plants"]["current"][0][
        "values"]
    summary = json.loads((out / "summary.json").read_text())
    assert summary["rerun_mismatches"] == []
    h = summary["studies"]["heading"]
    assert set(h["first"]) == set(summary["conditions"])
    assert h["stats"]["base"]["linear"]["degradation_pct"]["fitness"] == 0.0
    assert h["stats"]["paper"]["nominal"]["n"] == 1 and h["stats"]["paper"]["current"]["n"] == 2
    assert summary["studies"]["depth"]["controllers"]["non-optimised"]["gains"]["diving"][
        "horizon"] == BASELINE_GAINS["diving"].horizon
    findings = (out / "findings.md").read_text()
    assert "## heading" in findings and "## depth" in findings and "linear plant" in findings
    md = (out / "tables" / "summary.md").read_text()
    assert "fitness median [p5, p95]" in md and "| sensor_noise | paper |" in md
    # the recording holds each controller's median and worst perturbed run
    from auv_mj.record import read_recording

    rec = read_recording(out / "recording.rrd")
    roots = {e.split("/")[1] for e in rec.entities if e.startswith("episodes/")}
    expected = set()
    for sname, st in summary["studies"].items():
        for c, pooled in st["pooled_perturbed"].items():
            for role in ("median_run", "worst_run", "worst_iae_run"):
                expected.add((sname, c, pooled[role]["condition"], pooled[role]["index"]))
    assert len(roots) == len(expected) >= 8 and any("_worst_" in r for r in roots)
    assert any(r.startswith("heading_paper_median_") for r in roots)


def test_results_do_not_depend_on_the_number_of_workers(tmp_path):
    cfg = tiny(tmp_path, outputs=False)
    serial = run_robustness(cfg, tmp_path / "serial", backend="serial", progress=False)
    local = run_robustness(cfg, tmp_path / "local", backend="local", workers=2, progress=False)
    assert _runs(local) == _runs(serial)
    # chunking is part of the config; it does not change any number either
    text = cfg.read_text().replace("chunk_size: 2", "chunk_size: 5")
    other = run_robustness(write(tmp_path, text, "c5.yaml"), tmp_path / "c5", workers=1,
                           progress=False)
    a, b = _runs(other), _runs(serial)
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert x["fitness"] == pytest.approx(y["fitness"], rel=1e-9)


@pytest.mark.slow
def test_dask_backend_gives_the_same_numbers(tmp_path):
    cfg = tiny(tmp_path, outputs=False)
    serial = run_robustness(cfg, tmp_path / "serial", backend="serial", progress=False)
    dask = run_robustness(cfg, tmp_path / "dask", backend="dask", workers=2, progress=False)
    assert _runs(dask) == _runs(serial)


def _result_dir(tmp_path: Path, name: str = "res", plant: str = "linear") -> Path:
    root = tmp_path / name
    (root / "runs" / "ibka").mkdir(parents=True)
    (root / "runs" / "pso").mkdir(parents=True)
    (root / "config.yaml").write_text(yaml.safe_dump({
        "name": "h", "scenario": {"name": "heading", "speed": 5.0}, "plant": {"kind": plant}}))
    gains = {"ibka": [(0.2, 0.2, 5.0, 0.4, 6, 300.0), (0.1, 0.1, 2.0, 0.3, 5, 290.0)],
             "pso": [(0.3, 0.3, 9.0, 0.5, 7, 310.0)]}
    for alg, rows in gains.items():
        for i, (a, b, c, r, h, f) in enumerate(rows):
            (root / "runs" / alg / f"run_{i:03d}.json").write_text(json.dumps({
                "algorithm": alg, "run": i, "best_fitness": f,
                "best_controller": {"steering": {"q": [a, b, c], "r": [r], "horizon": h}}}))
    return root


STUDY_FROM_RESULTS = """\
name: from_results
studies:
  - scenario: {preset: heading, duration: 3}
    controllers:
      - {results: RES, algorithm: ibka}
      - {name: all, results: RES, algorithms: all}
conditions: {linear: true, nominal: false}
outputs: {figures: false, rerun: false}
"""


def test_controllers_from_result_folders(tmp_path):
    res = _result_dir(tmp_path)
    cfg = load_study_config(write(tmp_path, STUDY_FROM_RESULTS.replace("RES", str(res))))
    (study,) = cfg.studies
    assert study.controller_names == ["ibka_res", "all_ibka", "all_pso"]
    best = study.controllers[0]
    assert best.controller.gains["steering"].horizon == 5  # the best run (fitness 290)
    assert best.source["tuned_on"]["plant"] == "linear" and best.source["run"] == 1
    # a summary.json, when present, names the best run
    (res / "summary.json").write_text(json.dumps({"best_runs": {"ibka": {
        "run": 0, "best_fitness": 300.0,
        "best_controller": {"steering": {"q": [0.2, 0.2, 5.0], "r": [0.4], "horizon": 6}}}}}))
    cfg2 = load_study_config(write(tmp_path, STUDY_FROM_RESULTS.replace("RES", str(res))))
    assert cfg2.studies[0].controllers[0].controller.gains["steering"].horizon == 6
    # the resolved data carries the gains: it rebuilds without the result folder
    shutil.rmtree(res)
    again = rebuild(copy.deepcopy(cfg2.data))
    assert [c.controller for c in again.studies[0].controllers] == [
        c.controller for c in cfg2.studies[0].controllers]
    out = run_robustness(again, tmp_path / "o", workers=1, progress=False)
    assert len(_runs(out)) == 3


def test_every_run_of_a_result_folder_as_one_group(tmp_path):
    res = _result_dir(tmp_path)
    text = STUDY_FROM_RESULTS.replace("RES", str(res)).replace(
        "{results: " + str(res) + ", algorithm: ibka}",
        "{name: arm, results: " + str(res) + ", algorithm: ibka, runs: all}")
    cfg = load_study_config(write(tmp_path, text))
    (study,) = cfg.studies
    assert study.controller_names == ["arm_run000", "arm_run001", "all_ibka", "all_pso"]
    runs = study.controllers[:2]
    assert [c.controller.gains["steering"].horizon for c in runs] == [6, 5]  # run order
    assert [(c.source["group"], c.source["run"], c.source["of_runs"]) for c in runs] == [
        ("arm", 0, 2), ("arm", 1, 2)]
    assert "group" not in study.controllers[2].source
    with pytest.raises(InputError, match="runs: unknown value 'some'"):
        load_study_config(write(tmp_path, text.replace("runs: all", "runs: some")))
    # the robustness of the shipped study compares both robust_tuning arms run by run
    shipped = (ROOT / "experiments" / "robustness.yaml").read_text()
    assert shipped.count("results: results/robust_tuning/") == 2
    assert shipped.count("runs: all}") == 2


@pytest.mark.parametrize("edit, message", [
    (lambda t, r: t.replace(str(r), str(r) + "_nope"), "does not exist"),
    (lambda t, r: t.replace("algorithm: ibka", "algorithm: woa"),
     r"unknown algorithm 'woa' in .*; it has \['ibka', 'pso'\]"),
    (lambda t, r: t.replace("algorithms: all", "algorithms: [ibka, gwo]"), "unknown algorithm 'gwo'"),
    (lambda t, r: t.replace(str(r), str(r.parent)), "variants"),
])
def test_result_folder_errors(tmp_path, edit, message):
    res = _result_dir(tmp_path)
    (tmp_path / "other").mkdir()
    (tmp_path / "other" / "config.yaml").write_text("name: x\n")
    text = edit(STUDY_FROM_RESULTS.replace("RES", str(res)), res)
    with pytest.raises(InputError, match=message):
        load_study_config(write(tmp_path, text))


@pytest.mark.parametrize("old, new, message", [
    ("family: current,", "family: tides,", (r"study.yaml:\d+: conditions.families\[1\].family: "
                                           r"unknown perturbation family 'tides'")),
    ("spread: 0.5,", "spread: -0.5,", (r"study.yaml:\d+: conditions.families\[1\].spread: must be "
                                      r">= 0")),
    ("samples: 3}", "samples: 0}", r"families\[0\].samples"),
    ("plant: {rpm_limit: 4500}", "plant: {kind: linear}", "the 'linear' condition"),
    ("plant: {rpm_limit: 4500}", "plant: {rpm_limit: 4500, wind: 3}", "plant.wind: unknown key"),
    ("{name: paper, paper:", "{name: base, paper:", "duplicate controller name"),
    ('controller: ibka}', 'controller: gwo}', "the paper has no controller 'gwo'"),
    ('{name: base, baseline: true}', '{name: base, baseline: true, gains: {}}', "exactly one of"),
    ("q: [19.5, 14.0, 26.4, 13.0]", "q: [19.5, 14.0, 26.4]", "Q needs 4 entries"),
    ("{name: tuned, gains: {diving:", "{name: tuned, gains: {steering:", "steering loop has 3 "),
    (("- {name: base, baseline: true}\n      - {name: paper, paper: {table: \"3/5\", "
     "controller: ibka}}"), "- {name: d, paper: {table: \"7/8\", controller: ibka}}",
     "no gains for the steering loop"),
    ("linear: true\n  nominal: true\n  families:", "linear: false\n  nominal: false\n  other:",
     "unknown key"),
    ("seed: 3", "seed: -3", "seed: must be >= 0"),
])
def test_config_errors_name_the_problem(tmp_path, old, new, message):
    text = TINY.replace("OUTPUTS", "false")
    assert old in text
    with pytest.raises(InputError, match=message):
        load_study_config(write(tmp_path, text.replace(old, new)))


def test_no_conditions_is_an_error(tmp_path):
    text = TINY.replace("OUTPUTS", "false")
    start = text.index("conditions:")
    end = text.index("outputs:")
    text = text[:start] + "conditions: {linear: false, nominal: false}\n" + text[end:]
    with pytest.raises(InputError, match="no conditions"):
        load_study_config(write(tmp_path, text))


def test_report_statistics(tmp_path):
    cfg = load_study_config(tiny(tmp_path, outputs=False))
    study = cfg.studies[0]

    def rec(ctrl, cond, i, fit, iae, diverged=False, sat=False):
        m = {"OV": 1.0, "IAE": iae, "ITAE": 2 * iae, "IAVU": 3.0}
        return {"study": study.name, "controller": ctrl, "condition": cond, "index": i,
                "fitness": fit, "diverged": diverged, "reason": "pitch" if diverged else "",
                "metrics": {"steering": m}, "saturated": sat}

    records = []
    for c, scale in (("base", 1.0), ("paper", 2.0)):
        records.append(rec(c, "linear", 0, 100.0 * scale, 10.0 * scale))
        records.append(rec(c, "nominal", 0, 150.0 * scale, 12.0 * scale))
        fits = [100, 300, 200] if c == "base" else [150, 160, 170]
        for i, f in enumerate(fits):
            records.append(rec(c, "coefficients_added_mass", i, float(f), 10.0 + i,
                               diverged=(c == "base" and i == 1), sat=(i == 2)))
        for cond in ("current", "sensor_noise", "input_delay", "speed"):
            for i in range(cfg.n_samples(cond)):
                records.append(rec(c, cond, i, 50.0 * scale, 5.0))
    s = aggregate(cfg, records)["heading"]
    e = s["stats"]["base"]["coefficients_added_mass"]
    assert e["fitness"]["median"] == 200.0
    assert e["fitness"]["p5"] == pytest.approx(np.percentile([100, 200, 300], 5))
    assert e["fitness"]["p95"] == pytest.approx(np.percentile([100, 200, 300], 95))
    assert e["diverged"] == pytest.approx(1 / 3) and e["saturated"] == pytest.approx(1 / 3)
    # a diverged run's metrics count as +inf: IAE over [10, inf, 12]
    assert e["metrics"]["steering"]["IAE"]["median"] == 12.0
    assert math.isinf(e["metrics"]["steering"]["IAE"]["p95"])
    assert e["degradation_pct"]["fitness"] == pytest.approx(100.0)
    assert s["stats"]["paper"]["nominal"]["degradation_pct"]["fitness"] == pytest.approx(50.0)
    assert s["ranking"]["coefficients_added_mass"] == ["paper", "base"]
    assert s["ranking"]["linear"] == ["base", "paper"]
    assert s["first"]["current"] == "base"
    pooled = s["pooled_perturbed"]["base"]
    assert pooled["worst_run"]["condition"] == "coefficients_added_mass"
    assert pooled["worst_run"]["index"] == 1 and pooled["worst_run"]["diverged"]


def test_shipped_study_configs_are_valid():
    cfg = load_study_config(ROOT / "experiments" / "robustness_quick.yaml")
    assert {s.scenario.name for s in cfg.studies} == {"heading", "depth_feasible"}
    assert "linear" in cfg.conditions and "nominal" in cfg.conditions and len(cfg.families) >= 10
    from auv_mj.experiment.config import load_config

    variants = {c.name: c for c in load_config(ROOT / "experiments" / "robust_tuning.yaml")}
    assert variants["robust_tuning/robust"].robust is not None
    assert variants["robust_tuning/nominal"].robust is None
    # like for like: the two arms differ only in the fitness (same tuner, budget, coordinates,
    # runs and seed), with at least 5 runs each
    nom, rob = variants["robust_tuning/nominal"], variants["robust_tuning/robust"]
    assert nom.budget == rob.budget and nom.search == rob.search and nom.seed == rob.seed
    assert nom.algorithms == rob.algorithms and nom.runs == rob.runs >= 5


def test_interrupted_study_resumes_to_the_same_results(tmp_path):
    """Finished chunks are on disk at once; --resume runs only the missing ones."""
    cfg = tiny(tmp_path, outputs=False)
    full = run_robustness(cfg, tmp_path / "full", backend="serial", progress=False)
    chunks = sorted((full / "chunks").glob("*.json"))
    assert chunks
    part = tmp_path / "part"
    run_robustness(cfg, part, backend="serial", progress=False)
    with pytest.raises(InputError, match="--resume"):
        run_robustness(cfg, part, backend="serial", progress=False)
    # as if interrupted: some chunks never finished
    for path in sorted((part / "chunks").glob("*.json"))[::2]:
        path.unlink()
    run_robustness(cfg, part, backend="serial", progress=False, resume=True)
    assert _runs(part) == _runs(full)
