"""experiments/profile_run.py (the per-run profile docs/bench.md quotes): it profiles one real
tuning run, and names a bad config, variant or algorithm in one line with exit code 2."""

from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

from experiment.conftest import TINY  # tests/ is on sys.path (see conftest)

ROOT = Path(__file__).resolve().parents[1]
SCRIPT = ROOT / "experiments" / "profile_run.py"


def run_script(*args: str) -> subprocess.CompletedProcess:
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True,
                          cwd=ROOT, timeout=600)


def test_profiles_one_run_with_its_episode_count(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    out = run_script(str(cfg), "ibka", "--top", "5")
    assert out.returncode == 0, out.stderr
    # IBKA with 4 kites and 2 iterations: 4 initial evaluations, then per iteration the attack and
    # the migration phase (4 each) and the lens point (1); plus the best controller's nominal episode
    match = re.search(r"tiny ibka: [\d.]+ s, (\d+) episodes", out.stdout)
    assert match and int(match.group(1)) == 4 + 2 * (4 + 4 + 1) + 1
    assert "Ordered by: internal time" in out.stdout


def test_bad_arguments_are_one_clear_error(tmp_path):
    cfg = tmp_path / "tiny.yaml"
    cfg.write_text(TINY)
    out = run_script(str(cfg), "woa")
    assert out.returncode == 2
    assert "no algorithm 'woa'" in out.stderr and "ibka, pso" in out.stderr
    out = run_script("experiments/heading_w1.yaml", "ibka")
    assert out.returncode == 2 and "name one with --variant" in out.stderr
