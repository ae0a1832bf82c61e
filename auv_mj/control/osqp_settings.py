"""The OSQP 1.x settings a config may override (``mpc: {osqp: {...}}``), with their kinds and ranges.

A config's ``osqp`` mapping is checked against :data:`ALLOWED_OSQP_SETTINGS` where it is loaded
(the experiment and robustness configs), so a misspelt or out-of-range setting is one line naming
the file, line and key instead of a traceback from a worker process. Settings outside the table
(the linear-system solver, the device, the conjugate-gradient options) change which OSQP code
path runs and are not offered.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from types import MappingProxyType
from typing import Any


@dataclasses.dataclass(frozen=True)
class OsqpSetting:
    """One setting: ``kind`` is ``bool``, ``int`` or ``float``; values must lie in [lo, hi]."""

    kind: str
    lo: float = -math.inf
    hi: float = math.inf
    lo_open: bool = False

    def describe(self) -> str:
        if self.kind == "bool":
            return "true or false"
        left = "(" if self.lo_open else "["
        hi = "inf)" if math.isinf(self.hi) else f"{self.hi:g}]"
        return f"{'an integer' if self.kind == 'int' else 'a number'} in {left}{self.lo:g}, {hi}"


#: The settings a config may give, by OSQP 1.x name.
ALLOWED_OSQP_SETTINGS: Mapping[str, OsqpSetting] = MappingProxyType({
    "verbose": OsqpSetting("bool"),
    "warm_starting": OsqpSetting("bool"),
    "polishing": OsqpSetting("bool"),
    "adaptive_rho": OsqpSetting("bool"),
    "scaled_termination": OsqpSetting("bool"),
    "check_dualgap": OsqpSetting("bool"),
    "max_iter": OsqpSetting("int", 1, 10_000_000),
    "check_termination": OsqpSetting("int", 0, 10_000_000),
    "scaling": OsqpSetting("int", 0, 100),
    "polish_refine_iter": OsqpSetting("int", 0, 1000),
    "adaptive_rho_interval": OsqpSetting("int", 0, 10_000_000),
    "eps_abs": OsqpSetting("float", 0.0, 1.0),
    "eps_rel": OsqpSetting("float", 0.0, 1.0),
    "eps_prim_inf": OsqpSetting("float", 0.0, 1.0),
    "eps_dual_inf": OsqpSetting("float", 0.0, 1.0),
    "rho": OsqpSetting("float", 0.0, 1e6, lo_open=True),
    "sigma": OsqpSetting("float", 0.0, 1e6, lo_open=True),
    "alpha": OsqpSetting("float", 0.0, 2.0, lo_open=True),
    "delta": OsqpSetting("float", 0.0, 1e6, lo_open=True),
    "adaptive_rho_tolerance": OsqpSetting("float", 1.0, 1e6),
    "adaptive_rho_fraction": OsqpSetting("float", 0.0, 1.0, lo_open=True),
    "time_limit": OsqpSetting("float", 0.0, 1e6),
})


def osqp_setting_error(key: Any, value: Any) -> str | None:
    """Why ``key: value`` is not an allowed OSQP setting, or None if it is."""
    spec = ALLOWED_OSQP_SETTINGS.get(key) if isinstance(key, str) else None
    if spec is None:
        return f"unknown OSQP setting; expected one of {sorted(ALLOWED_OSQP_SETTINGS)}"
    if spec.kind == "bool":
        return None if isinstance(value, bool) else f"must be true or false, got {value!r}"
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        return f"must be {spec.describe()}, got {value!r}"
    if spec.kind == "int" and not isinstance(value, int):
        return f"must be {spec.describe()}, got {value!r}"
    v = float(value)
    low_ok = v > spec.lo if spec.lo_open else v >= spec.lo
    if not (math.isfinite(v) and low_ok and v <= spec.hi):
        return f"must be {spec.describe()}, got {value!r}"
    return None

