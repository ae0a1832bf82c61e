"""Every number in the README's findings sections occurs in the committed snapshot docs/findings/.

The sections are the text between ``<!-- findings:begin -->`` and ``<!-- findings:end -->``
(the paper's protocol and the robustness study; the tuners section has its own test). A README
number matches when some number of the snapshot's text files (md, csv, json) rounds to it at the
README's precision (signs ignored: the README writes "+116 %" for a change the tables list as
116.2), so a number copied from the snapshot and rounded passes and a typed one does not.
"""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
SNAPSHOT = ROOT / "docs" / "findings"
SECTION = re.compile(r"<!-- findings:begin -->(.*?)<!-- findings:end -->", re.S)
NUMBER = re.compile(r"(?<![\w.])(\d+(?:\.\d+)?(?:e-?\d+)?)(?!\.?\d)")
SNAPSHOT_NUMBER = re.compile(r"\d+(?:\.\d+)?(?:[eE][-+]?\d+)?")


def readme_sections() -> str:
    text = (ROOT / "README.md").read_text()
    sections = SECTION.findall(text)
    assert sections, "README: no <!-- findings:begin --> ... <!-- findings:end --> sections"
    body = "\n".join(sections)
    body = re.sub(r"`[^`]*`", " ", body)  # commands, paths and file names
    body = re.sub(r"\]\([^)]*\)", "]", body)  # link and image targets
    return re.sub(r"\d{4}-\d{2}-\d{2}", " ", body)  # dates


def snapshot_numbers() -> np.ndarray:
    values = []
    for path in SNAPSHOT.rglob("*"):
        if path.suffix in (".md", ".csv", ".json") and "tuners" not in path.relative_to(
                SNAPSHOT).parts[:1]:
            values += [float(v) for v in SNAPSHOT_NUMBER.findall(path.read_text())]
    return np.unique(np.abs(np.array(values)))


def matches(token: str, pool: np.ndarray) -> bool:
    """Some snapshot number rounds to ``token`` at its precision."""
    value = float(token)
    if "e" in token:
        mantissa = token.split("e")[0]
        digits = len(mantissa.replace(".", "")) - 1
        half = 0.5 * 10.0 ** (int(token.split("e")[1]) - digits)
    else:
        decimals = len(token.split(".")[1]) if "." in token else 0
        half = 0.5 * 10.0 ** -decimals
    lo, hi = np.searchsorted(pool, [value - half - 1e-12, value + half + 1e-12])
    return bool(hi > lo)


@pytest.mark.skipif(not SNAPSHOT.is_dir(), reason="no docs/findings snapshot")
def test_every_readme_findings_number_is_in_the_snapshot() -> None:
    pool = snapshot_numbers()
    tokens = NUMBER.findall(readme_sections())
    assert len(tokens) > 50  # the sections do state numbers
    missing = sorted({t for t in tokens if not matches(t, pool)}, key=float)
    assert not missing, f"README findings numbers not in docs/findings/: {missing}"


def test_the_matcher_rounds_and_refuses() -> None:
    pool = np.unique([0.0051, 116.2, 622.31, 4.2e-7])
    assert matches("116", pool) and matches("116.2", pool) and not matches("116.3", pool)
    assert matches("622.3", pool) and not matches("622.4", pool)
    assert matches("0.005", pool) and matches("4e-7", pool) and not matches("5e-7", pool)
    assert NUMBER.findall("W1 heading_w1 +116 % / -46 %, 1.8288 m/s, 4e-7, 3D") == [
        "116", "46", "1.8288", "4e-7", "3"]
