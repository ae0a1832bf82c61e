"""The optional JSON files of an experiment folder, read with their shape checked.

``auv-mj report DIR`` on a folder whose ``baseline.json`` or ``timing.json`` is truncated or of
another shape answers with one :class:`~auv_mj.errors.InputError` line naming the file and what is
wrong (run files are checked by :meth:`auv_mj.study.store.ResultStore.load_runs`, the config
by :func:`auv_mj.report.experiment.load_experiment_config`).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from auv_mj.textio import NUMBER_OR_NULL, check_shape, read_json

#: The keys (and JSON types) of ``baseline.json`` that the report reads.
BASELINE_SHAPE = {"fitness": NUMBER_OR_NULL, "metrics": (dict, type(None)),
                  "diverged": (bool,), "controller": (dict,)}


def read_baseline(root: Path) -> dict[str, Any] | None:
    """``root/baseline.json`` (None if absent), shape-checked."""
    path = Path(root) / "baseline.json"
    if not path.exists():
        return None
    data = read_json(path)
    check_shape(data, BASELINE_SHAPE, str(path))
    return data


def read_timing(root: Path) -> dict[str, Any] | None:
    """``root/timing.json`` (None if absent): ``{"sessions": [{"wall_time_s": s, ...}, ...]}``."""
    path = Path(root) / "timing.json"
    if not path.exists():
        return None
    data = read_json(path)
    check_shape(data, {"sessions": (list,)}, str(path))
    for i, session in enumerate(data["sessions"]):
        check_shape(session, {"wall_time_s": (int, float)}, f"{path}: sessions[{i}]")
    return data
