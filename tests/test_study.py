"""The study layer through the CLI: names that would leave --out, the folder lock (a second
writer, Ctrl-C, a killed owner), folders of another kind, and ``--resume --runs`` against the
folder."""

from __future__ import annotations

import json
import math
import os
import re
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import yaml

from auv_mj import cli as cli_mod
from auv_mj.study import folder as folder_mod
from auv_mj.study.folder import LOCK_NAME, FolderLock

from experiment.conftest import TINY  # noqa: E402  (tests/ is on sys.path, see conftest)

ROOT = Path(__file__).resolve().parents[1]

STUDY = """\
name: tiny_study
seed: 3
studies:
  - name: heading
    scenario: {preset: heading_design, duration: 2}
    controllers:
      - {name: base, baseline: true}
conditions: {linear: true, nominal: false}
outputs: {figures: false, rerun: false}
"""


def main(capsys, *args: str) -> tuple[int, str]:
    code = cli_mod.main(list(args))
    return code, capsys.readouterr().err


def write(tmp_path: Path, text: str, name: str = "c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path


def error_line(err: str) -> str:
    lines = [ln for ln in err.splitlines() if ln.startswith("auv-mj: error:")]
    assert len(lines) == 1, err
    return lines[0]


# ---- names that become paths ------------------------------------------------------------------
@pytest.mark.parametrize("old, new, what", [
    ("name: tiny", "name: ../../escape", "experiment name"),
    ("algorithms: [ibka, {name: pso, label: pso}]",
     "algorithms: [ibka, {name: pso, label: ../../evil}]", "algorithm label"),
    ("algorithms: [ibka, {name: pso, label: pso}]",
     "algorithms: [ibka, {name: pso, label: .hidden}]", "algorithm label"),
    ("algorithms: [ibka, {name: pso, label: pso}]",
     'algorithms: [ibka, {name: pso, label: "a\\\\b"}]', "algorithm label"),
    ("algorithms: [ibka, {name: pso, label: pso}]",
     'algorithms: [ibka, {name: pso, label: ""}]', "algorithm label"),
    ("seed: 7", "seed: 7\nvariants:\n  ../x: {runs: 1}", "variant name"),
])
def test_unsafe_names_in_an_experiment_are_refused_at_load(tmp_path, capsys, old, new, what):
    assert old in TINY
    cfg = write(tmp_path, TINY.replace(old, new))
    out = tmp_path / "sub" / "out"
    code, err = main(capsys, "run", str(cfg), "--out", str(out), "--backend", "serial",
                     "--no-progress")
    assert code == 2
    line = error_line(err)
    assert re.search(rf"{re.escape(str(cfg))}:\d+: ", line), line  # file and line of the key
    assert what in line and "cannot be a file name" in line
    assert not out.exists() and sorted(p.name for p in tmp_path.iterdir()) == ["c.yaml"]


@pytest.mark.parametrize("old, new, what", [
    ("name: tiny_study", "name: ../up", "study config name"),
    ("  - name: heading", "  - name: a/b", "study name"),
    ("{name: base, baseline: true}", "{name: ../base, baseline: true}", "controller name"),
])
def test_unsafe_names_in_a_robustness_study_are_refused_at_load(tmp_path, capsys, old, new,
                                                                   what):
    cfg = write(tmp_path, STUDY.replace(old, new))
    code, err = main(capsys, "robustness", str(cfg), "--out", str(tmp_path / "o"),
                     "--backend", "serial", "--no-progress")
    assert code == 2
    line = error_line(err)
    assert re.search(rf"{re.escape(str(cfg))}:\d+: ", line) and what in line, line
    assert not (tmp_path / "o").exists()


# ---- one owner per folder ---------------------------------------------------------------------
HOLDER = """\
import sys
from auv_mj.study.folder import claim_folder
with claim_folder(sys.argv[1], "experiment"):
    print("locked", flush=True)
    sys.stdin.readline()
"""


def _holder(out: Path) -> subprocess.Popen:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.Popen([sys.executable, "-c", HOLDER, str(out)], cwd=ROOT, env=env,
                            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True)
    assert proc.stdout.readline().strip() == "locked"
    return proc


def test_a_second_writer_is_refused_while_another_process_holds_the_folder(tmp_path, capsys):
    cfg = write(tmp_path, TINY)
    out = tmp_path / "out"
    holder = _holder(out)
    try:
        code, err = main(capsys, "run", str(cfg), "--out", str(out), "--backend", "serial",
                         "--no-progress")
        assert code == 2
        assert f"pid {holder.pid}" in error_line(err) and "in use" in err
        code, err = main(capsys, "report", str(out))
        assert code == 2 or "no experiment results" in err
        assert not (out / "runs").exists()
    finally:
        holder.stdin.write("\n")
        holder.stdin.flush()
        holder.wait(timeout=30)
    assert not (out / LOCK_NAME).exists()  # released on normal exit
    code, err = main(capsys, "run", str(cfg), "--out", str(out), "--backend", "serial",
                     "--no-progress")
    assert code == 0, err
    assert not (out / LOCK_NAME).exists()


def test_the_lock_of_a_killed_owner_is_stale_and_taken_over(tmp_path, capsys):
    out = tmp_path / "out"
    holder = _holder(out)
    holder.kill()  # kill -9: no clean-up
    holder.wait(timeout=30)
    lock = json.loads((out / LOCK_NAME).read_text())
    assert lock["pid"] == holder.pid and lock["host"]
    cfg = write(tmp_path, TINY)
    code, err = main(capsys, "run", str(cfg), "--out", str(out), "--backend", "serial",
                     "--no-progress")
    assert code == 0, err
    assert "stale lock" in err and str(holder.pid) in err
    assert not (out / LOCK_NAME).exists()


def test_a_lock_from_another_host_is_not_taken_over(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    (out / LOCK_NAME).write_text(json.dumps({"pid": 1, "host": "elsewhere.invalid"}))
    with pytest.raises(Exception, match="elsewhere.invalid.*remove"):
        FolderLock(out).acquire()


def test_ctrl_c_releases_the_lock(tmp_path, capsys, monkeypatch):
    import auv_mj.study.pipeline as pipeline

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(pipeline, "run_tasks", interrupted)
    cfg = write(tmp_path, TINY)
    out = tmp_path / "out"
    code, err = main(capsys, "run", str(cfg), "--out", str(out), "--backend", "serial",
                     "--no-progress")
    assert code == 130 and "interrupted" in err
    assert not (out / LOCK_NAME).exists() and not folder_mod._HELD


def test_folders_of_another_kind_are_refused(tmp_path, capsys):
    exp_cfg, study_cfg = write(tmp_path, TINY), write(tmp_path, STUDY, "s.yaml")
    exp, rob = tmp_path / "exp", tmp_path / "rob"
    assert main(capsys, "run", str(exp_cfg), "--out", str(exp), "--backend", "serial",
                "--no-progress")[0] == 0
    assert main(capsys, "robustness", str(study_cfg), "--out", str(rob), "--backend", "serial",
                "--no-progress")[0] == 0
    assert json.loads((exp / "study.json").read_text()) == {"kind": "experiment"}
    assert json.loads((rob / "study.json").read_text()) == {"kind": "robustness"}
    before = {p: p.read_bytes() for p in (exp / "config.yaml", exp / "summary.json",
                                          rob / "config.yaml", rob / "summary.json")}
    code, err = main(capsys, "robustness", str(study_cfg), "--out", str(exp), "--resume",
                     "--backend", "serial", "--no-progress")
    assert code == 2 and "experiment study" in error_line(err)
    code, err = main(capsys, "run", str(exp_cfg), "--out", str(rob), "--resume",
                     "--backend", "serial", "--no-progress")
    assert code == 2 and "robustness study" in error_line(err)
    code, err = main(capsys, "report", str(rob))
    assert code == 2 and "robustness study" in error_line(err)
    code, err = main(capsys, "report", str(tmp_path))  # a folder of results of both kinds
    assert code == 0, err
    assert "tiny rebuilt" in err and "tiny_study" not in err
    # folders written before the marker existed are recognised by their contents
    (exp / "study.json").unlink()
    code, err = main(capsys, "robustness", str(study_cfg), "--out", str(exp), "--resume",
                     "--backend", "serial", "--no-progress")
    assert code == 2 and "experiment study" in error_line(err)
    assert {p: p.read_bytes() for p in before} == before


# ---- --resume --runs against the folder ---------------------------------------------------------
def test_resume_with_fewer_runs_than_the_folder_holds_is_refused(tmp_path, capsys):
    cfg = write(tmp_path, TINY)
    out = tmp_path / "out"
    base = ["--out", str(out), "--backend", "serial", "--no-progress"]
    assert main(capsys, "run", str(cfg), *base)[0] == 0
    code, err = main(capsys, "run", str(cfg), *base, "--resume", "--runs", "2")
    assert code == 2 and "--runs 3 or more" in error_line(err)
    assert yaml.safe_load((out / "config.yaml").read_text())["runs"] == 3
    code, err = main(capsys, "run", str(cfg), *base, "--resume", "--runs", "4")
    assert code == 0, err
    assert yaml.safe_load((out / "config.yaml").read_text())["runs"] == 4
    summary = json.loads((out / "summary.json").read_text())
    assert [summary["equal_iterations"]["summary"][a]["n"] for a in ("ibka", "pso")] == [4, 4]


# ---- the same numbers as before the study layer -------------------------------------------------
def _close(a, b, path: str = "") -> list[str]:
    if isinstance(a, dict):
        if set(a) != set(b):
            return [f"{path}: keys {sorted(set(a) ^ set(b))}"]
        return [d for k in a for d in _close(a[k], b[k], f"{path}.{k}")]
    if isinstance(a, list):
        if len(a) != len(b):
            return [f"{path}: length {len(a)} != {len(b)}"]
        return [d for i, (u, v) in enumerate(zip(a, b, strict=True))
                for d in _close(u, v, f"{path}[{i}]")]
    if isinstance(a, float) and isinstance(b, (int, float)):
        # the compiled MPC route (control/batch.py) agrees with the per-controller route of
        # b25f8e4 to 1e-9 relative in the metrics; an integral that was exactly 0 (a fin held at
        # its limit: IAVU) comes out at ~1e-11 from the other QP solver's rounding
        return ([] if math.isclose(a, b, rel_tol=1e-9, abs_tol=1e-9)
                else [f"{path}: {a} != {b}"])
    return [] if a == b else [f"{path}: {a!r} != {b!r}"]


def test_results_are_those_of_the_code_before_the_study_layer(tmp_path):
    """A tiny experiment, a tiny robustness study, a speed-family study (the rpm auto-raise) and
    numeric linear models (their rpm limit) against the numbers commit b25f8e4 wrote (bit-identical
    through the study layer; to 1e-9 since the compiled MPC route)."""
    expected = json.loads((ROOT / "tests" / "data" / "pre_refactor_b25f8e4.json").read_text())
    expected.pop("_about")
    out = tmp_path / "now.json"
    res = subprocess.run([sys.executable, str(ROOT / "tests" / "data" / "make_pre_refactor.py"),
                          str(out)], cwd=ROOT, capture_output=True, text=True, timeout=600,
                         env=dict(os.environ, PYTHONPATH=str(ROOT)))
    assert res.returncode == 0, res.stderr
    diffs = _close(expected, json.loads(out.read_text()))
    assert not diffs, "\n".join(diffs[:20])


# ---- parsed once ----------------------------------------------------------------------------------
def test_tuning_problem_map_honours_its_function(tmp_path):
    from auv_mj.experiment.config import load_config
    from auv_mj.experiment.problem import TuningProblem, controller_from_vector

    (cfg,) = load_config(write(tmp_path, TINY))
    problem = TuningProblem.from_config(cfg)
    space = problem.space
    lo, hi = space.user_lower, space.user_upper
    xs = [space.to_user(space.to_internal(lo + f * (hi - lo))) for f in (0.2, 0.5, 0.8)]
    assert problem.map(lambda x: float(np.sum(x)), xs) == [float(np.sum(x)) for x in xs]
    assert problem.n_episodes == 0  # another function: no episode of the problem ran
    batch = problem.map(problem, xs)
    assert problem.n_episodes == 3
    single = [problem(x) for x in xs]  # one batch == one by one (to rounding: batched algebra)
    assert np.allclose(batch, single, rtol=1e-9, atol=0.0)
    x = list(xs[0])
    x[-1] += 0.5  # the search space rounds the horizon; the decoder does not round it again
    with pytest.raises(ValueError, match="horizon .* must be an integer"):
        controller_from_vector(cfg.scenario, x)
