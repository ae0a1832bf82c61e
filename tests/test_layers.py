"""The package's layers: a lower layer never imports a higher one (including lazy imports)."""

from __future__ import annotations

import ast
from pathlib import Path

PACKAGE = Path(__file__).resolve().parents[1] / "auv_mj"

#: Rank of every top-level module or subpackage; shared base modules have rank 0.
RANKS = {
    "errors": 0, "paper": 0, "limits": 0, "outputs": 0, "textio": 0, "scheduler": 0,
    "vehicle": 1,
    "plant": 2,
    "linear": 3, "openloop": 3,
    "control": 4,
    "scenarios": 5, "metrics": 5,
    "closedloop": 6,
    "perturbations": 7,
    "optim": 1,  # independent of the vehicle: it sees only a function and bounds
    "experiment": 8,
    "record": 9, "report": 9,
    "robustness": 10, "bench": 10,
    "cli": 11,
}


def _unit(path: Path) -> str:
    rel = path.relative_to(PACKAGE)
    return rel.parts[0].removesuffix(".py")


def _imports(path: Path) -> set[str]:
    tree = ast.parse(path.read_text())
    out = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.ImportFrom) and node.module and node.module.startswith("auv_mj."):
            out.add(node.module.split(".")[1])
        elif isinstance(node, ast.Import):
            for alias in node.names:
                if alias.name.startswith("auv_mj."):
                    out.add(alias.name.split(".")[1])
    return out


def test_every_module_has_a_layer():
    units = {_unit(p) for p in PACKAGE.rglob("*.py") if p.name != "__init__.py" or p.parent != PACKAGE}
    units.discard("__init__")
    missing = sorted(u for u in units if u not in RANKS)
    assert not missing, f"add these to RANKS: {missing}"


def test_no_upward_imports():
    bad = []
    for path in PACKAGE.rglob("*.py"):
        unit = _unit(path)
        if unit == "__init__":
            continue
        for target in _imports(path):
            if target != unit and RANKS.get(target, 0) > RANKS[unit]:
                bad.append(f"{path.relative_to(PACKAGE)} imports auv_mj.{target}")
    assert not bad, "\n".join(sorted(bad))
