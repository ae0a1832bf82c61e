"""README, section "Which controller survives which mismatch (tuned)": every number in it occurs in
the committed snapshot of the controllers study's generated findings (docs/findings/controllers/),
so the section cannot drift from what the code wrote. Numbers are compared as written (e.g.
"601.4", "-75.0"): quote them as the files do."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOT = ROOT / "docs" / "findings" / "controllers"
HEADING = "### Which controller survives which mismatch (tuned)"

# a number standing alone: not part of a name such as W1, i11 or x0, nor of a longer number
NUMBER = re.compile(r"(?<![\w.])\d+(?:\.\d+)?(?!\w)")


def section(text: str, heading: str) -> str:
    """The README text from ``heading`` to the next heading of the same or a higher level."""
    start = text.index(heading)
    level = len(heading) - len(heading.lstrip("#"))
    rest = text[start + len(heading):]
    ends = [m.start() for m in re.finditer(r"^#{1,%d} " % level, rest, flags=re.MULTILINE)]
    return rest[: ends[0]] if ends else rest


def numbers(text: str) -> set[str]:
    return set(NUMBER.findall(text))


def test_number_pattern() -> None:
    assert numbers("W1 at 5 m/s: 82.0% (IQR 70 to 105), p = 0.0137; i11 x0 640.") == {
        "5", "82.0", "70", "105", "0.0137", "640"}


def test_section_ends_at_the_next_heading() -> None:
    text = "## A\n### Which controller survives which mismatch (tuned)\nx 1\n### B\ny 2\n"
    assert numbers(section(text, HEADING)) == {"1"}


def test_every_number_of_the_section_is_in_the_findings_snapshot() -> None:
    readme = section((ROOT / "README.md").read_text(encoding="utf-8"), HEADING)
    files = [p for p in sorted(SNAPSHOT.rglob("*")) if p.suffix in (".md", ".csv")]
    assert files, f"{SNAPSHOT} holds no findings"
    found = set().union(*(numbers(p.read_text(encoding="utf-8")) for p in files))
    missing = sorted(numbers(readme) - found, key=float)
    assert not missing, f"README '{HEADING}' quotes numbers not in {SNAPSHOT}: {missing}"
