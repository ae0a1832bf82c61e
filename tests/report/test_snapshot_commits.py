"""Parts of the snapshot made at different commits agree where they run the same code path.

The snapshot header (docs/findings/README.md) lists each part's code versions: the protocol,
equal-evaluations, tuners and robustness parts at one commit, the winner's-curse part
(robustness_every_run) at a later one. Between them the closed loop on the linear plant and on
the nominal MuJoCo vehicle must not have changed what it computes, or the parts could not be read
together. Two checks from the committed data, each value written at one commit and recomputed
at the other:

- every run of the protocol's linear-plant tuning (``protocol/runs/**/runs.csv``, its best
  fitness on the linear plant) against the same controller's fitness on the linear plant in
  robustness_every_run's robustness.csv;
- the robustness study's linear-tuned best runs and non-optimised MPC (robustness/robustness.csv:
  the linear plant and the nominal vehicle) against the same controllers in
  robustness_every_run's robustness.csv.
"""

from __future__ import annotations

import csv
import re
from pathlib import Path

import pytest

from tests.report.test_snapshot_header import provenance_counts

FINDINGS = Path(__file__).resolve().parents[2] / "docs" / "findings"
EVERY = FINDINGS / "robustness_every_run"
#: the winner's-curse study -> the protocol folder its controllers were tuned in, and the full
#: robustness study's study of the same scenario, weights and speed
TUNED_IN = {"heading": ("heading_w1/linear_5", "heading"),
            "depth": ("depth_six/feasible_linear", "depth")}
RUN = re.compile(r"^linear_(\w+)_run(\d{3})$")
#: same code, same inputs: equal to the last bits of a double (the sums of a rollout's metrics in
#: another order at most)
REL = 1e-12

pytestmark = pytest.mark.skipif(not EVERY.is_dir(), reason="no robustness_every_run part")


def _rows(path: Path) -> list[dict[str, str]]:
    with path.open(newline="") as fh:
        return list(csv.DictReader(fh))


def _by_controller(path: Path, study: str) -> dict[str, dict[str, str]]:
    return {r["controller"]: r for r in _rows(path) if r["study"] == study}


def _versions(part: Path) -> set[str]:
    return set(provenance_counts(part / "findings.json"))


def _close(a: float, b: float) -> bool:
    return abs(a - b) <= REL * max(abs(a), abs(b))


def test_the_parts_compared_are_of_two_commits() -> None:
    """What the checks below are worth: the protocol's records and the winner's-curse part's
    are of different code versions, one each."""
    protocol, every = _versions(FINDINGS / "protocol"), _versions(EVERY)
    assert len(protocol) == 1 and len(every) == 1 and protocol != every


@pytest.mark.parametrize("study", sorted(TUNED_IN))
def test_every_linear_tuning_run_reproduces_at_the_later_commit(study: str) -> None:
    folder, _ = TUNED_IN[study]
    later = _by_controller(EVERY / "robustness.csv", f"robustness_every_run/{study}")
    runs = _rows(FINDINGS / "protocol" / "runs" / "results" / folder / "runs.csv")
    checked = 0
    for r in runs:
        name = f"linear_{r['algorithm']}_run{int(r['run']):03d}"
        if name not in later:  # an algorithm the winner's-curse study does not take
            continue
        assert _close(float(r["best_fitness"]), float(later[name]["linear"])), name
        checked += 1
    assert checked == sum(1 for c in later if RUN.match(c)) >= 80


@pytest.mark.parametrize("study", sorted(TUNED_IN))
def test_the_robustness_studys_controllers_reproduce_at_the_later_commit(study: str) -> None:
    """The robustness part's linear-tuned best runs are found among robustness_every_run's runs
    by their fitness on the linear plant; their fitness on the nominal vehicle must agree too
    (the MuJoCo plant's code path), as must the non-optimised MPC's on both plants."""
    _, full = TUNED_IN[study]
    path = FINDINGS / "robustness" / "robustness.csv"
    if not _versions(FINDINGS / "robustness"):
        pytest.skip("the robustness part predates per-record code versions")
    earlier = _by_controller(path, f"robustness/{full}")
    later = _by_controller(EVERY / "robustness.csv", f"robustness_every_run/{study}")
    for cond in ("linear", "nominal"):
        assert _close(float(earlier["non-optimised"][cond]), float(later["non-optimised"][cond]))
    checked = 0
    for name, row in earlier.items():
        m = re.fullmatch(r"linear_(\w+)", name)
        if not m:
            continue
        runs = [r for c, r in later.items()
                if (k := RUN.match(c)) and k.group(1) == m.group(1)
                and _close(float(r["linear"]), float(row["linear"]))]
        if not runs:  # an algorithm the winner's-curse study does not take
            continue
        assert any(_close(float(r["nominal"]), float(row["nominal"])) for r in runs), name
        checked += 1
    assert checked >= 2
