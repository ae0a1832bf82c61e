"""auv-mj findings on synthetic studies whose cross-study answers are known by construction."""

from __future__ import annotations

import csv
import json
from pathlib import Path

import pytest

from auv_mj.cli import main
from auv_mj.report.claims import experiment_claims
from auv_mj.report.experiment import summarize
from tests.report.test_claims import BASE, _cfg, _runs


def _study(root: Path, name: str, runs: list[dict]) -> Path:
    """An experiment folder with the summary.json the report would write for ``runs``."""
    d = root / name
    d.mkdir(parents=True)
    (d / "config.yaml").write_text("name: synthetic\n")  # findings read only summary.json
    summary = summarize(runs, None)
    summary.update(experiment=f"synthetic/{name}", plant="linear", speed=5.0, scenario="s")
    summary["claims"] = experiment_claims(_cfg(), summary)
    (d / "summary.json").write_text(json.dumps(summary))
    return d


def _lens(k: list[int]) -> list[dict]:
    return [{"lens_evaluations": 10, "lens_accepted": a} for a in k]


@pytest.fixture
def studies(tmp_path: Path) -> Path:
    root = tmp_path / "results"
    # a: IBKA = BKA (lens never accepted), WOA better by construction; spread (5-1)/1
    _study(root, "a", _runs("ibka", BASE, diagnostics=_lens([0] * 8)) + _runs("bka", BASE)
           + _runs("woa", [b - 1.0 for b in BASE]))
    # b: IBKA better by construction, lens accepted 3 times; spread (2+2-2)/2 = 100 %
    _study(root, "b", _runs("ibka", BASE, diagnostics=_lens([1, 0, 2, 0, 0, 0, 0, 0]))
           + _runs("bka", [b + 2.0 for b in BASE]) + _runs("woa", [b + 2.0 for b in BASE]))
    # c: all equal: every algorithm ties for the best median
    _study(root, "c", _runs("ibka", [4.0] * 8, diagnostics=_lens([0] * 8))
           + _runs("bka", [4.0] * 8) + _runs("woa", [4.0] * 8))
    return root


def test_findings_cli_counts_known_answers(studies: Path, tmp_path: Path,
                                           capsys: pytest.CaptureFixture) -> None:
    out = tmp_path / "out"
    assert main(["findings", str(studies), "--out", str(out)]) == 0
    res = json.loads((out / "findings.json").read_text())
    st = {s["id"]: s for s in res["statements"]}
    assert res["studies"] == 3
    assert st["lens"]["numbers"] == {"max_accepted": 3, "of_iterations": 80, "studies_never": 2,
                                     "studies": 3}
    assert st["ibka_equals_bka"]["numbers"] == {"same": 2, "studies": 3}  # a and c
    assert st["best_median"]["numbers"]["counts"] == {"woa": 2, "ibka": 2, "bka": 1}
    assert st["ibka_significance"]["numbers"] == {"better": 1, "worse": 1, "studies": 3}
    assert st["best_run_spread"]["numbers"]["min_pct"] == 0.0  # c
    assert st["best_run_spread"]["numbers"]["max_pct"] == pytest.approx(100.0)  # b: 2 vs 4
    for s in res["statements"]:  # every statement names the files it came from
        assert s["sources"] and all(Path(p).name == "summary.json" and Path(p).exists()
                                    for p in s["sources"])
    md = (out / "findings.md").read_text()
    assert "at most 3 of 80 iterations" in md and "never in 2 of 3 studies" in md
    rows = list(csv.DictReader((out / "findings.csv").open()))
    assert [r["study"] for r in rows] == ["synthetic/a", "synthetic/b", "synthetic/c"]
    assert "3 studies" in capsys.readouterr().err


def test_findings_bad_folder_is_one_line_exit_2(tmp_path: Path,
                                               capsys: pytest.CaptureFixture) -> None:
    assert main(["findings", str(tmp_path / "missing")]) == 2
    err = capsys.readouterr().err.strip()
    assert "no such results folder" in err and len(err.splitlines()) == 1
    d = tmp_path / "r" / "x"
    d.mkdir(parents=True)
    (d / "config.yaml").write_text("name: x\n")
    assert main(["findings", str(tmp_path / "r")]) == 2
    assert "no summary.json" in capsys.readouterr().err
