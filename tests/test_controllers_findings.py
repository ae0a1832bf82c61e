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
