"""Tiny experiment configs for the runner tests."""

from __future__ import annotations

import textwrap
from pathlib import Path

import pytest

TINY = """\
name: tiny
scenario: {preset: heading_design, duration: 6}
plant: {kind: linear}
weights: W1
search:
  coords: log
algorithms: [ibka, {name: pso, label: pso}]
budget: {pop_size: 4, iterations: 2}
runs: 3
seed: 7
outputs: {figures: false, rerun: false}
"""


@pytest.fixture
def tiny_config(tmp_path: Path) -> Path:
    path = tmp_path / "tiny.yaml"
    path.write_text(TINY)
    return path


def write_config(tmp_path: Path, text: str, name: str = "c.yaml") -> Path:
    path = tmp_path / name
    path.write_text(textwrap.dedent(text))
    return path
