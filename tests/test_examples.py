"""The README's user controller (examples/scheduled_pd.py) through the CLI: evaluated on both
plants and tuned by IBKA from examples/scheduled_pd.yaml."""

from __future__ import annotations

import json
import math

import pytest

FAMILY = "examples.scheduled_pd:ScheduledPD"


@pytest.mark.parametrize("plant", ["linear", "mujoco"])
def test_user_controller_evaluates_on_both_plants(cli, plant):
    out = cli("evaluate", "--scenario", "heading_design", "--plant", plant, "--controller", FAMILY,
              "--kp", "3", "--json")
    assert out.returncode == 0, out.stderr
    summary = json.loads(out.stdout)
    assert not summary["diverged"]
    assert summary["controller"] == {"family": FAMILY, "steering": {"kp": 3.0, "kd": 4.0}}
    assert summary["metrics"]["IAE"] > 0


def test_user_controller_is_tuned_by_ibka_from_its_config(cli, tmp_path):
    out = cli("run", "examples/scheduled_pd.yaml", "--out", str(tmp_path / "r"), "--backend",
              "serial", "--runs", "1", "--no-progress")
    assert out.returncode == 0, out.stderr
    for variant in ("linear", "mujoco"):
        (run,) = sorted((tmp_path / "r" / variant / "runs").rglob("*.json"))
        rec = json.loads(run.read_text())
        assert rec["best_controller"]["family"] == FAMILY
        base = json.loads((tmp_path / "r" / variant / "baseline.json").read_text())
        assert base["controller"] == {"family": FAMILY, "steering": {"kp": 2.0, "kd": 4.0}}
        assert math.isfinite(rec["best_fitness"])


@pytest.mark.slow
def test_gym_policy_example_in_the_env_and_through_robustness(cli, tmp_path):
    """examples/heading_policy.py: one episode in the env and through run_episodes (the same
    return), and the policy stress-tested by the robustness study from its config."""
    import os
    import subprocess
    import sys

    from conftest import ROOT

    out = subprocess.run([sys.executable, "examples/heading_policy.py"], capture_output=True,
                         text=True, cwd=ROOT, env={**os.environ, "PYTHONPATH": str(ROOT)},
                         timeout=600)
    assert out.returncode == 0, out.stderr
    ret, fit = (float(w.rstrip(";")) for w in out.stdout.split() if w[0] in "-0123456789")
    assert ret == pytest.approx(-fit, rel=1e-5)  # float32 actions in the env
    res = cli("robustness", "examples/heading_policy_robustness.yaml", "--out",
              str(tmp_path / "p"), "--no-progress")
    assert res.returncode == 0, res.stderr
    summary = json.loads((tmp_path / "p" / "summary.json").read_text())
    assert set(summary["studies"]["heading"]["controllers"]) == {"mpc", "policy"}
