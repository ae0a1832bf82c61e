"""The tuned controllers study's findings (auv_mj.robustness.controllers) on synthetic folders whose
numbers are chosen by hand, so every expected value below is worked out from them, not by the code."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from auv_mj.robustness.controllers import SURVIVAL_FACTOR, main, write_controllers_findings


def _variant(root: Path, name: str, family: str, fits: dict[str, float], base: float) -> None:
    d = root / name
    d.mkdir(parents=True)
    ctrl = {"steering": {}} if family == "mpc" else {"family": family, "steering": {}}
    summary = {"scenario": "heading", "plant": "mujoco", "speed": 5.0,
               "baseline": {"fitness": base},
               "best_runs": {a: {"best_fitness": f, "best_controller": ctrl,
                                 "metrics": {"steering": {"IAE": 1.0}}} for a, f in fits.items()}}
    (d / "summary.json").write_text(json.dumps(summary))


def _stats(nominal: float, current_med: float, current_p95: float, iae_nom: float,
           iae_cur: float, diverged: float = 0.0) -> dict:
    def entry(med, p95, iae, div):
        return {"fitness": {"median": med, "p95": p95},
                "metrics": {"steering": {"IAE": {"median": iae}}}, "diverged": div}
    return {"nominal": entry(nominal, nominal, iae_nom, 0.0),
            "current": entry(current_med, current_p95, iae_cur, diverged)}


@pytest.fixture
def folders(tmp_path: Path) -> tuple[Path, Path]:
    tuning = tmp_path / "tuning"
    _variant(tuning, "heading_mujoco_mpc", "mpc", {"ibka": 100.0, "cmaes": 90.0}, 200.0)
    _variant(tuning, "heading_mujoco_lqr", "lqr", {"ibka": 80.0, "cmaes": 95.0}, 160.0)
    rob = tmp_path / "rob"
    rob.mkdir()
    # mpc: p95 under current 150 = 1.5 x nominal 100 -> survives; offset-free: 250 = 2.5 x 100 ->
    # fails; lqr: a diverged run -> fails whatever its fitness
    stats = {"mpc_ibka": _stats(100.0, 120.0, 150.0, 2.0, 4.0),
             "offset_free_mpc_ibka": _stats(100.0, 110.0, 250.0, 2.0, 1.0),
             "lqr_ibka": _stats(100.0, 105.0, 110.0, 2.0, 3.0, diverged=1 / 3)}
    controllers = {"mpc_ibka": {"gains": {"steering": {}}, "source": {"algorithm": "ibka"}},
                   "offset_free_mpc_ibka": {"gains": {"family": "offset_free_mpc"},
                                            "source": {"algorithm": "ibka"}},
                   "lqr_ibka": {"gains": {"family": "lqr"}, "source": {"algorithm": "ibka"}}}
    summary = {"conditions": ["nominal", "current"], "studies": {"heading": {
        "controllers": controllers, "stats": stats,
        "ranking": {"nominal": ["mpc_ibka", "offset_free_mpc_ibka", "lqr_ibka"],
                    "current": ["lqr_ibka", "offset_free_mpc_ibka", "mpc_ibka"]}}}}
    (rob / "summary.json").write_text(json.dumps(summary))
    return tuning, rob


def test_findings_numbers(folders: tuple[Path, Path], tmp_path: Path) -> None:
    tuning, rob = folders
    out = tmp_path / "out"
    res = write_controllers_findings(tuning, rob, out)
    nom = {(r["family"], r["tuner"]): r for r in res["nominal"]}
    assert nom[("lqr", "ibka")]["rank_in_scenario_plant_tuner"] == 1      # 80 < 100
    assert nom[("mpc", "cmaes")]["rank_in_scenario_plant_tuner"] == 1     # 90 < 95
    assert nom[("mpc", "ibka")]["change_pct"] == pytest.approx(-50.0)     # 100 vs 200
    assert nom[("lqr", "cmaes")]["change_pct"] == pytest.approx(95 / 160 * 100 - 100)
    surv = {r["controller"]: r for r in res["survival"] if r["condition"] == "current"}
    assert SURVIVAL_FACTOR == 2.0
    assert surv["mpc_ibka"]["survives"] is True
    assert surv["offset_free_mpc_ibka"]["survives"] is False
    assert surv["lqr_ibka"]["survives"] is False
    assert surv["lqr_ibka"]["diverged_pct"] == pytest.approx(100 / 3)
    assert all(r["survives"] is None for r in res["survival"] if r["condition"] == "nominal")
    (cur,) = res["current"]
    assert cur["offset_free_vs_mpc_IAE_pct"] == pytest.approx(-75.0)      # 1.0 vs 4.0
    assert cur["offset_free_vs_mpc_fitness_pct"] == pytest.approx(110 / 120 * 100 - 100)
    assert json.loads((out / "findings.json").read_text()) == json.loads(json.dumps(res))
    text = (out / "controllers_findings.md").read_text()
    assert "lower median IAE under current in 1 of 1" in text
    assert "heading, current: first **lqr_ibka**" in text
    with (out / "tables" / "controllers_survival.csv").open() as f:
        rows = list(csv.DictReader(f))
    assert len(rows) == 6 and {r["survives"] for r in rows} == {"-", "yes", "no"}
    for stem in ("nominal", "survival", "current"):
        assert (out / "tables" / f"controllers_{stem}.md").read_text().startswith("| ")


def test_default_out_is_the_robustness_folder(folders: tuple[Path, Path]) -> None:
    tuning, rob = folders
    assert main([str(tuning), str(rob)]) == 0
    assert (rob / "findings.json").exists() and (rob / "controllers_findings.md").exists()


def test_bad_folder_is_a_clear_error(folders: tuple[Path, Path], tmp_path: Path,
                                     capsys: pytest.CaptureFixture[str]) -> None:
    tuning, _ = folders
    assert main([str(tuning), str(tmp_path / "nowhere")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "summary.json" in err[0]


def _runs(root: Path, name: str, alg: str, fits: list[float]) -> None:
    d = root / name / "runs" / alg
    d.mkdir(parents=True)
    for i, f in enumerate(fits):
        (d / f"run_{i:03d}.json").write_text(json.dumps({"run": i, "seed": 1000 + i,
                                                         "best_fitness": f}))


def test_families_ranked_by_median_over_runs_with_paired_tests(tmp_path: Path) -> None:
    """Six seed-paired runs per family, chosen so the answer is known by hand: mpc runs 10..15
    (median 12.5); lqr = mpc + (1..6): median 16, every pair worse -> exact two-sided Wilcoxon
    p = 2/64; pid = mpc + (1, 2, 3, 4, 5, -6): median 14, W- = 6, 14 of the 64 sign patterns
    have W <= 6 -> p = 28/64. Holm over the two: 2 x 2/64 = 0.0625 and max(0.0625, 0.4375).
    pid's best run (9) beats mpc's (10): ranking by the best run would put pid first."""
    tuning, rob = tmp_path / "tuning", tmp_path / "rob"
    mpc = [10.0, 11.0, 12.0, 13.0, 14.0, 15.0]
    for fam, add in (("mpc", [0.0] * 6), ("lqr", [1.0, 2.0, 3.0, 4.0, 5.0, 6.0]),
                     ("pid", [1.0, 2.0, 3.0, 4.0, 5.0, -6.0])):
        fits = [m + a for m, a in zip(mpc, add, strict=True)]
        _variant(tuning, f"heading_mujoco_{fam}", fam, {"ibka": min(fits)}, 100.0)
        _runs(tuning, f"heading_mujoco_{fam}", "ibka", fits)
    rob.mkdir()
    (rob / "summary.json").write_text(json.dumps({"conditions": [], "studies": {}}))
    res = write_controllers_findings(tuning, rob, tmp_path / "out")
    nom = {r["family"]: r for r in res["nominal"]}
    assert {f: nom[f]["median_fitness"] for f in nom} == {"mpc": 12.5, "lqr": 16.0, "pid": 14.0}
    assert {f: nom[f]["rank_in_scenario_plant_tuner"] for f in nom} == {"mpc": 1, "pid": 2,
                                                                         "lqr": 3}
    assert nom["pid"]["fitness"] == 9.0 and all(r["runs"] == 6 for r in nom.values())
    tests = {t["family"]: t for t in res["family_tests"]}
    assert set(tests) == {"lqr", "pid"} and all(t["best_family"] == "mpc" for t in tests.values())
    assert tests["lqr"]["p_value"] == pytest.approx(2 / 64)
    assert tests["pid"]["p_value"] == pytest.approx(28 / 64)
    assert tests["lqr"]["p_holm"] == pytest.approx(0.0625)
    assert tests["pid"]["p_holm"] == pytest.approx(28 / 64)
    assert tests["lqr"]["n_pairs"] == 6 and tests["lqr"]["median_difference"] == pytest.approx(3.5)
    text = (tmp_path / "out" / "controllers_findings.md").read_text()
    assert "Holm-adjusted p < 0.05: 0 of 2" in text
    assert (tmp_path / "out" / "tables" / "controllers_family_tests.csv").exists()


def test_cli_subcommand_writes_the_findings(folders: tuple[Path, Path], tmp_path: Path, cli) -> None:
    """``auv-mj controllers TUNING ROBUSTNESS --out OUT`` = the module's own entry point."""
    tuning, rob = folders
    res = cli("controllers", str(tuning), str(rob), "--out", str(tmp_path / "via_cli"))
    assert res.returncode == 0, res.stderr
    assert main([str(tuning), str(rob), "--out", str(tmp_path / "via_main")]) == 0
    for name in ("controllers_findings.md", "findings.json"):
        assert ((tmp_path / "via_cli" / name).read_text()
                == (tmp_path / "via_main" / name).read_text())
    bad = cli("controllers", str(tuning), str(tmp_path / "nowhere"))
    assert bad.returncode == 2 and "Traceback" not in bad.stderr
    assert len(bad.stderr.strip().splitlines()) == 1


def test_current_compares_every_run_pair_with_runs_all() -> None:
    """``runs: all`` (one controller per tuning run): the current section pairs the families'
    controllers by run index, not the last pair; expected values worked out by hand."""
    from auv_mj.robustness.controllers import current_rows

    def entry(fit: float, iae: float) -> dict:
        return {"fitness": {"median": fit, "p95": fit}, "metrics": {"steering": {"IAE": {
            "median": iae}}}, "diverged": 0.0}

    controllers, stats = {}, {}
    # (family, run): (nominal IAE, current IAE, current fitness); mpc run 3 has no partner
    values = {("mpc", 0): (2.0, 4.0, 100.0), ("mpc", 1): (2.0, 6.0, 300.0),
              ("mpc", 2): (2.0, 5.0, 200.0), ("mpc", 3): (2.0, 90.0, 9000.0),
              ("offset_free_mpc", 0): (1.0, 1.0, 50.0), ("offset_free_mpc", 1): (3.0, 7.0, 400.0),
              ("offset_free_mpc", 2): (2.0, 2.0, 60.0)}
    for (family, run), (nom, cur, fit) in values.items():
        name = f"{family}_cmaes_run00{run}"
        gains = {"steering": {}} if family == "mpc" else {"family": family}
        of_runs = 4 if family == "mpc" else 3
        controllers[name] = {"gains": gains,
                             "source": {"algorithm": "cmaes", "run": run, "of_runs": of_runs}}
        stats[name] = {"nominal": entry(10.0, nom), "current": entry(fit, cur)}
    summary = {"conditions": ["nominal", "current"],
               "studies": {"heading": {"controllers": controllers, "stats": stats}}}
    (row,) = current_rows(summary)
    assert row["pairs"] == 3
    assert row["mpc_current_IAE"] == 5.0 and row["offset_free_current_IAE"] == 2.0  # medians
    assert row["mpc_nominal_IAE"] == 2.0 and row["offset_free_nominal_IAE"] == 2.0
    assert row["offset_free_vs_mpc_IAE_pct"] == pytest.approx(-60.0)  # 2 / 5 - 1
    assert row["mpc_current_fitness"] == 200.0 and row["offset_free_current_fitness"] == 60.0
    assert row["offset_free_vs_mpc_fitness_pct"] == pytest.approx(-70.0)
    assert row["offset_free_lower_IAE_pairs"] == 2  # runs 0 and 2
    # differences -3, +1, -3: mid-ranks 2.5, 1, 2.5, T+ = 1; of the 8 sign patterns
    # T+ = 0, 1, 5, 6 are as far from 3 as 1 or farther: p = 4 / 8
    assert row["p_value_IAE"] == pytest.approx(0.5)


def test_current_pairs_the_two_families_best_runs_whatever_their_run_indices() -> None:
    """``runs: best`` (each family's best run, which may be a different run of each): the two
    families' best runs are one pair, with no test (one pair)."""
    from auv_mj.robustness.controllers import current_rows

    def entry(fit: float, iae: float) -> dict:
        return {"fitness": {"median": fit, "p95": fit}, "metrics": {"steering": {"IAE": {
            "median": iae}}}, "diverged": 0.0}

    controllers = {
        "mpc_ibka": {"gains": {"steering": {}}, "source": {"algorithm": "ibka", "run": 2}},
        "offset_free_mpc_ibka": {"gains": {"family": "offset_free_mpc"},
                                 "source": {"algorithm": "ibka", "run": 0}}}
    stats = {"mpc_ibka": {"nominal": entry(10.0, 2.0), "current": entry(300.0, 8.0)},
             "offset_free_mpc_ibka": {"nominal": entry(10.0, 2.5), "current": entry(100.0, 3.0)}}
    summary = {"conditions": ["nominal", "current"],
               "studies": {"heading": {"controllers": controllers, "stats": stats}}}
    (row,) = current_rows(summary)
    assert row["pairs"] == 1 and row["p_value_IAE"] is None
    assert row["mpc_current_IAE"] == 8.0 and row["offset_free_current_IAE"] == 3.0
    assert row["offset_free_vs_mpc_IAE_pct"] == pytest.approx(-62.5)  # 3 / 8 - 1
