"""The snapshot header (docs/findings/README.md) names, per part, the code versions that wrote
its records and how many each: checked against the parts' findings.json (provenance) summed here,
so that a header that says "run at one commit" when a part's records came from another fails."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from auv_mj.report.pages.snapshot import Snapshot

ROOT = Path(__file__).resolve().parents[2]
FINDINGS = ROOT / "docs" / "findings"
#: The header's part names and the folder whose findings.json holds the part's provenance.
PARTS = {"protocol": "protocol", "equal_evaluations": "equal_evaluations",
         "robustness": "robustness", "robustness_every_run": "robustness_every_run",
         "tuners": "tuners/tests"}
LINE = re.compile(r"^- (\w+): (.*)$")
VERSION = re.compile(r"`([^`]+)` \((\d+) records\)")


def provenance_counts(findings_json: Path) -> dict[str, int]:
    """The records per code version over the folders of a findings.json's provenance."""
    if not findings_json.exists():
        return {}
    counts: dict[str, int] = {}
    for row in json.loads(findings_json.read_text()).get("provenance") or []:
        for version, n in row["code_versions"].items():
            counts[version] = counts.get(version, 0) + n
    return counts


def _header_lines(text: str) -> dict[str, str]:
    """The per-part lines of the header's code-version list."""
    start = text.index("Code versions that wrote each part's records")
    end = text.index("The parts:", start)
    out = {}
    for line in text[start:end].splitlines():
        m = LINE.match(line)
        if m:
            out[m.group(1)] = m.group(2)
    return out


def test_the_header_names_every_parts_code_versions_and_counts() -> None:
    text = (FINDINGS / "README.md").read_text()
    lines = _header_lines(text)
    present = [name for name in PARTS if (FINDINGS / name).is_dir()]
    assert sorted(lines) == sorted(present)
    for name, folder in PARTS.items():
        if name not in lines:
            continue
        expected = provenance_counts(FINDINGS / folder / "findings.json")
        stated = {v: int(n) for v, n in VERSION.findall(lines[name])}
        if expected:
            assert stated == expected, name
        else:
            assert not stated and "not recorded" in lines[name], name


def test_part_code_versions_sums_over_the_folders(tmp_path: Path) -> None:
    part = tmp_path / "protocol"
    part.mkdir()
    prov = [{"folder": "a", "code_versions": {"v2": 3, "v1": 1}},
            {"folder": "b", "code_versions": {"v2": 4}}]
    (part / "findings.json").write_text(json.dumps({"provenance": prov}))
    assert Snapshot(tmp_path).protocol.code_versions == {"v1": 1, "v2": 7}
    assert Snapshot(tmp_path).robustness.code_versions == {}


@pytest.mark.parametrize("mutation", ["count", "version"])
def test_a_wrong_header_fails(tmp_path: Path, mutation: str) -> None:
    """A changed count or version in a copy of the header is caught."""
    text = (FINDINGS / "README.md").read_text()
    lines = _header_lines(text)
    stated = [(n, VERSION.findall(v)) for n, v in lines.items() if VERSION.findall(v)]
    if not stated:
        pytest.skip("no part of the snapshot records code versions")
    name, versions = stated[0]
    v, n = versions[0]
    old = f"`{v}` ({n} records)"
    new = f"`{v}` ({int(n) + 1} records)" if mutation == "count" else f"`{v}x` ({n} records)"
    mutated = _header_lines(text.replace(old, new, 1))[name]
    expected = provenance_counts(FINDINGS / PARTS[name] / "findings.json")
    assert {a: int(b) for a, b in VERSION.findall(mutated)} != expected
