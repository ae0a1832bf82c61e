"""Every study-made part of the snapshot (tests/report/test_snapshot_<part>.py hold each part's
check: every p-value, Holm p and effect size recomputed from its committed per-run data), and
for each a changed committed number that the check must refuse."""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path

import pytest

from tests.report.test_snapshot_controllers_fair import check_controllers_fair
from tests.report.test_snapshot_missions import check_missions, check_missions_robustness
from tests.report.test_snapshot_navigation import check_navigation
from tests.report.test_snapshot_stats import FINDINGS, mutated_copy

PARTS: dict[str, Callable[[Path], int]] = {
    "missions": check_missions,
    "missions_robustness": check_missions_robustness,
    "navigation": check_navigation,
    "controllers_fair": check_controllers_fair,
    "controllers": check_controllers_fair,  # the tuned controllers study: the same outputs
}

#: (part, table, row index, column) of a committed p-value (or effect size) to perturb.
MUTATIONS = [
    ("missions", "missions_tests.csv", 0, "p_value"),
    ("missions_robustness", "mission_robust_degradation.csv", 5, "p_value"),
    ("missions_robustness", "mission_robust_tests.csv", 7, "p_holm"),
    ("missions_robustness", "mission_robust_degradation.csv", 3, "hodges_lehmann"),
    ("navigation", "tables/navigation_pairs.csv", 2, "p_value"),
    ("navigation", "tables/navigation_pairs.csv", 0, "rank_biserial"),
    ("controllers_fair", "tables/controllers_family_tests.csv", 10, "p_value"),
    ("controllers_fair", "tables/controllers_current.csv", 0, "p_value_IAE"),
    ("controllers", "tables/controllers_family_tests.csv", 3, "p_value"),
    ("controllers", "tables/controllers_current.csv", 0, "mpc_current_IAE"),
]


@pytest.mark.parametrize("part", sorted(PARTS))
def test_every_p_value_and_effect_size_recomputed_from_per_run_data(part: str) -> None:
    assert PARTS[part](FINDINGS / part) > 0


@pytest.mark.parametrize(("part", "table", "index", "column"), MUTATIONS)
def test_a_changed_p_value_fails_the_check(tmp_path: Path, part: str, table: str, index: int,
                                           column: str) -> None:
    with pytest.raises(AssertionError):
        PARTS[part](mutated_copy(tmp_path, part, table, index, column))
