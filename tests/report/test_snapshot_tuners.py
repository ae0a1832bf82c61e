"""The hand-written header of the tuners snapshot (docs/findings/tuners/README.md) against the data
the snapshot holds: the commit of every run record (``tests/findings.json``'s provenance), the
tuners and runs per plant (the per-run data, ``tests/runs/**/tuners/runs.csv``) and the wall times
(the sum of each study's variants' ``wall_time_s``, ``tests/findings.csv``). A changed count,
commit or time in the header, or new data under an old header, fails here."""

from __future__ import annotations

import csv
import re
from collections import defaultdict
from pathlib import Path

from tests.report.test_snapshot_header import provenance_counts

PART = Path(__file__).resolve().parents[2] / "docs" / "findings" / "tuners"
TESTS = PART / "tests"
# the header's study names -> the tuners config's variant prefixes
STUDIES = {("linear", "heading"): "heading_linear", ("linear", "feasible depth"): "feasible_linear",
           ("linear", "design-speed depth"): "design_linear", ("MuJoCo", "heading"): "heading_mujoco",
           ("MuJoCo", "feasible depth"): "feasible_mujoco",
           ("MuJoCo", "design-speed depth"): "design_mujoco"}


def _header() -> str:
    return (PART / "README.md").read_text(encoding="utf-8")


def test_every_run_record_is_of_the_commit_the_header_names() -> None:
    commit = re.search(r"Code: commit ([0-9a-f]{7}) ran every tuning run", _header()).group(1)
    versions = provenance_counts(TESTS / "findings.json")
    assert len(versions) == 1 and next(iter(versions)).split("+g")[1].startswith(commit), versions
    assert sum(versions.values()) > 0


def test_the_tuners_and_runs_per_plant_are_the_data() -> None:
    (path,) = TESTS.glob("runs/**/tuners/runs.csv")
    with path.open(newline="") as fh:
        rows = list(csv.DictReader(fh))
    runs: dict[tuple[str, str, str, str], set[str]] = defaultdict(set)
    for r in rows:
        runs[(r["study"].split("/")[1], r["study"], r["budget"], r["algorithm"])].add(r["run"])
    per_plant = {plant: {len(v) for k, v in runs.items() if k[0] == plant} for plant in ("linear", "mujoco")}
    m = re.search(r"(\d+) tuners \(.*?(\d+) seeded runs per tuner on the linear plant, (\d+) on the\s+"
                  r"MuJoCo plant", _header(), re.S)
    assert m, "the header's design sentence"
    assert int(m.group(1)) == len({r["algorithm"] for r in rows})
    assert per_plant == {"linear": {int(m.group(2))}, "mujoco": {int(m.group(3))}}


def test_the_wall_times_are_the_sum_of_the_variants() -> None:
    with (TESTS / "findings.csv").open(newline="") as fh:
        wall = {r["study"]: float(r["wall_time_s"]) for r in csv.DictReader(fh)}
    text = re.search(r"Wall times.*?\(([0-9]+) s in all\)", re.sub(r"\s+", " ", _header()))
    assert text, "the header's wall-time sentence"
    said = {}
    for plant, block in re.findall(r"(linear|MuJoCo) plant (.*?)(?:;|\(\d+ s in)", text.group(0)):
        for name, seconds in re.findall(r"([a-z-]+(?: depth)?) (\d+) s", block):
            said[STUDIES[(plant, name.strip())]] = int(seconds)
    assert set(said) == set(STUDIES.values())
    for prefix, seconds in said.items():
        assert seconds == round(sum(v for k, v in wall.items() if k.startswith(f"tuners/{prefix}_")))
    assert int(text.group(1)) == round(sum(wall.values()))
