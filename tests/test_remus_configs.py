"""The shipped REMUS 100 configs, end to end through the CLI on shrunken copies (seconds of work):
experiments/remus_tuning.yaml and experiments/remus_robustness_quick.yaml."""

from __future__ import annotations

import json
import math

import pytest
import yaml

from conftest import ROOT  # noqa: E402  (tests/ is on sys.path, see conftest)


def _shrunk(name: str) -> dict:
    return yaml.safe_load((ROOT / "experiments" / name).read_text())


@pytest.mark.slow
def test_remus_tuning_config_runs_end_to_end(cli, tmp_path):
    data = _shrunk("remus_tuning.yaml")
    assert data["vehicle"] == "remus100"
    data["scenario"]["duration"] = 8.0
    data["budget"] = {"pop_size": 4, "iterations": 2}
    data["variants"]["depth_mujoco"]["scenario"]["duration"] = 10.0
    path = tmp_path / "remus_tuning.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    out = cli("run", str(path), "--out", str(tmp_path / "r"), "--runs", "1", "--backend", "serial",
              "--variant", "heading_linear", "--variant", "depth_mujoco", "--no-progress")
    assert out.returncode == 0, out.stderr
    for variant in ("heading_linear", "depth_mujoco"):
        runs = sorted((tmp_path / "r" / variant / "runs").rglob("*.json"))
        assert len(runs) == 2  # ibka and cmaes, one run each
        for run in runs:
            rec = json.loads(run.read_text())
            assert math.isfinite(rec["best_fitness"])
        config = yaml.safe_load((tmp_path / "r" / variant / "config.yaml").read_text())
        assert "remus100" in config["vehicle"]["source"]


@pytest.mark.slow
def test_remus_robustness_config_runs_end_to_end(cli, tmp_path):
    data = _shrunk("remus_robustness_quick.yaml")
    assert data["vehicle"] == "remus100"
    refused = {"weight_buoyancy", "coefficients"}
    assert not refused & {f["family"] for f in data["conditions"]["families"]}
    for study in data["studies"]:
        study["scenario"] = {"preset": study["scenario"], "duration": 8.0}
    for family in data["conditions"]["families"]:
        family["samples"] = 1
    path = tmp_path / "remus_robustness.yaml"
    path.write_text(yaml.safe_dump(data, sort_keys=False))
    out = cli("robustness", str(path), "--out", str(tmp_path / "p"), "--backend", "serial",
              "--no-progress")
    assert out.returncode == 0, out.stderr
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    for study in ("heading", "depth"):
        assert set(summary["studies"][study]["controllers"]) == {"mpc", "lqr", "pid"}
