"""The winner's-curse cells of the robustness page, computed from a snapshot part's statements
``robustness.<robustness study>/<study>.<group>.best_run_rank`` (written by
:func:`auv_mj.robustness.statements.best_run_statement`: per group of runs, the rank of the run
with the best tuning fitness among the group's runs under each condition, 1 = lowest).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from auv_mj.report.pages.snapshot import Part

__all__ = ["best_run_cells"]

_SUFFIX = ".best_run_rank"


def best_run_cells(part: Part, study: str) -> dict[str, Any]:
    """For the robustness study ``study`` (e.g. ``robustness_every_run/depth``) of ``part``:
    ``groups`` (their names, in the order of the statements), ``runs`` (runs per group: the
    smallest, the largest), ``nominal_lowest`` (groups whose best tuning run is the lowest of its
    runs on the nominal vehicle), ``families`` (the perturbation families), ``cells`` (group x
    family), ``cells_lowest`` (cells where it is the lowest), ``median_rank`` (its median rank
    over the cells) and ``worst_rank`` (its largest rank over the cells); empty ({}) when the part
    has no such statements."""
    prefix = f"robustness.{study}."
    found: list[tuple[str, Mapping[str, Any]]] = [
        (st["id"][len(prefix):-len(_SUFFIX)], st["numbers"])
        for st in part.json.get("statements") or []
        if st["id"].startswith(prefix) and st["id"].endswith(_SUFFIX)]
    if not found:
        return {}
    runs = [int(n["runs"]) for _, n in found]
    families = list(found[0][1]["families"])
    ranks = np.array([[n["ranks"][f] for f in families] for _, n in found], dtype=float)
    return {"groups": [g for g, _ in found], "runs": (min(runs), max(runs)),
            "nominal_lowest": sum(1 for _, n in found if n["ranks"].get("nominal") == 1),
            "families": families, "cells": int(ranks.size),
            "cells_lowest": int((ranks == 1).sum()),
            "median_rank": float(np.median(ranks)) if ranks.size else float("nan"),
            "worst_rank": int(ranks.max()) if ranks.size else 0}
