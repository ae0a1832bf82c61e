"""Argument checks of the MPC's constructor (ValueError naming the offending argument)."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np

from auv_mj.control.warmstart import WarmStart

__all__ = [
    "ArrayLike", "bounds", "horizon", "plant", "positive", "soft_weights", "vector",
    "warm_start",
]  # fmt: skip

ArrayLike = float | Sequence[float] | np.ndarray


def plant(A: Any, B: Any) -> tuple[np.ndarray, np.ndarray]:
    """``(A, B)`` as float arrays of shapes (nx, nx), (nx, nu); a 1-D B is one input."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    if B.ndim == 1:
        B = B[:, None]
    if A.ndim != 2 or A.shape[0] != A.shape[1]:
        raise ValueError(f"A must be square, got shape {A.shape}")
    if B.ndim != 2 or B.shape[0] != A.shape[0] or B.shape[1] < 1:
        raise ValueError(f"B must have shape ({A.shape[0]}, nu >= 1), got {B.shape}")
    if not (np.isfinite(A).all() and np.isfinite(B).all()):
        raise ValueError("A and B must be finite")
    return A, B


def horizon(value: Any) -> int:
    """Validate the prediction horizon: an integer >= 1 (an integral float is accepted)."""
    try:
        number = float(value)
        ok = not isinstance(value, bool | str | bytes) and number.is_integer() and number >= 1
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ValueError(f"horizon (Np) must be an integer >= 1, got {value!r}")
    return int(number)


def vector(name: str, value: ArrayLike, n: int, *, allow_inf: bool = False) -> np.ndarray:
    """A length-n float vector from a scalar (broadcast) or a sequence of length n."""
    try:
        arr = np.asarray(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise ValueError(f"{name} must be numeric, got {value!r}") from exc
    if arr.ndim == 0:
        arr = np.full(n, float(arr))
    if arr.shape != (n,):
        raise ValueError(f"{name} must have length {n}, got shape {arr.shape}")
    if np.isnan(arr).any() or (not allow_inf and not np.isfinite(arr).all()):
        raise ValueError(f"{name} must be finite, got {arr}")
    return arr.copy()


def positive(name: str, value: ArrayLike, n: int, *, allow_inf: bool = False) -> np.ndarray:
    """:func:`vector`, element-wise > 0."""
    arr = vector(name, value, n, allow_inf=allow_inf)
    if (arr <= 0).any():
        raise ValueError(f"{name} must be > 0 element-wise, got {arr}")
    return arr


def bounds(
    nx: int,
    nu: int,
    u_min: ArrayLike,
    u_max: ArrayLike,
    du_max: ArrayLike | None,
    x_min: ArrayLike | None,
    x_max: ArrayLike | None,
) -> tuple[np.ndarray, np.ndarray, np.ndarray | None, np.ndarray | None, np.ndarray | None]:
    """``(u_min, u_max, du_max, x_min, x_max)`` as vectors (+-inf allowed; None stays None)."""
    lo = vector("u_min", u_min, nu, allow_inf=True)
    hi = vector("u_max", u_max, nu, allow_inf=True)
    if (lo > hi).any():
        raise ValueError(f"u_min must be <= u_max, got {lo} > {hi}")
    du = None if du_max is None else positive("du_max", du_max, nu, allow_inf=True)
    x_lo = None if x_min is None else vector("x_min", x_min, nx, allow_inf=True)
    x_hi = None if x_max is None else vector("x_max", x_max, nx, allow_inf=True)
    if x_lo is not None and x_hi is not None and (x_lo > x_hi).any():
        raise ValueError(f"x_min must be <= x_max, got {x_lo} > {x_hi}")
    return lo, hi, du, x_lo, x_hi


def soft_weights(soft_weight: float, soft_weight_quad: float) -> tuple[float, float]:
    """The L1 (finite, >= 0) and quadratic (finite, > 0) soft-bound weights."""
    if not (np.isfinite(soft_weight) and soft_weight >= 0):
        raise ValueError(f"soft_weight must be finite and >= 0, got {soft_weight}")
    if not (np.isfinite(soft_weight_quad) and soft_weight_quad > 0):
        raise ValueError(f"soft_weight_quad must be finite and > 0, got {soft_weight_quad}")
    return float(soft_weight), float(soft_weight_quad)


def warm_start(value: WarmStart | str | bool) -> WarmStart:
    """A :class:`WarmStart` from itself, its value, or a bool (True: PREVIOUS, False: COLD)."""
    if isinstance(value, bool):
        value = WarmStart.PREVIOUS if value else WarmStart.COLD
    try:
        return WarmStart(value)
    except ValueError as exc:
        choices = [w.value for w in WarmStart]
        raise ValueError(f"warm_start must be one of {choices}, got {value!r}") from exc
