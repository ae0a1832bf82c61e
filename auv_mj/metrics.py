"""Performance metrics and the fitness of the seed paper (eqs. 24-28; protocol section 4).

On the samples ``t_k = k Ts``, k = 0..N-1, with the error ``e_k = y_ref(t_k) - y(t_k)`` in output
units (deg for heading, m for depth) and the input ``u_k`` in deg:

    IAE  = sum_k |e_k| Ts                       [output unit * s]
    ITAE = sum_k t_k |e_k| Ts                   [output unit * s^2]
    IAVU = sum_{k=1..N-1} |u_k - u_{k-1}|       [deg]  (summed over inputs if there are several)
    OV   = max(0, max_k d (y_k - y_ss)) / |y_ss| * 100   [percent], step scenarios only, else 0
    fitness = w1 OV + w2 IAE + w3 ITAE + w4 IAVU

Overshoot is measured in the direction of the step, ``d = sign(y_ss - y_0)`` (y_0 = y at t_0; d = +1
if y_0 = y_ss): for a positive step it is the paper's ``(max y - y_ss) / |y_ss|``, for a negative step
``(y_ss - min y) / |y_ss|``. It is normalised by ``|y_ss|`` as in the paper (the step amplitude for
the paper's steps from zero); only when ``y_ss = 0`` is the step amplitude ``|y_ss - y_0|`` used.

Non-finite samples: a NaN or inf in ``y`` or ``y_ref`` makes IAE, ITAE (and OV in a step scenario)
``inf``; one in ``u`` makes IAVU ``inf``. A diverged run is therefore infinitely bad, never NaN, and
:func:`fitness` is ``inf`` whenever a metric with a non-zero weight is not finite (a zero weight
ignores its metric, so ``0 * inf`` never produces NaN). Mapping ``inf`` to a finite penalty is the
runner's job.
"""

from __future__ import annotations

import math
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from types import MappingProxyType

import numpy as np

__all__ = [
    "METRIC_NAMES",
    "WEIGHTS",
    "Metrics",
    "RunningFitness",
    "Weights",
    "compute_metrics",
    "fitness",
    "iae",
    "iavu",
    "itae",
    "overshoot",
    "parse_weights",
]

#: Metric names, in the order of the weight vector.
METRIC_NAMES = ("OV", "IAE", "ITAE", "IAVU")


@dataclass(frozen=True)
class Weights:
    """Fitness weights [w1, w2, w3, w4] for [OV, IAE, ITAE, IAVU] (finite, >= 0, not all 0)."""

    ov: float
    iae: float
    itae: float
    iavu: float

    def __post_init__(self) -> None:
        values = self.as_tuple()
        if not all(math.isfinite(v) for v in values):
            raise ValueError(f"weights must be finite, got {list(values)}")
        if any(v < 0 for v in values):
            raise ValueError(f"weights must be >= 0, got {list(values)}")
        if not any(v > 0 for v in values):
            raise ValueError("weights must not all be zero")

    def as_tuple(self) -> tuple[float, float, float, float]:
        """The weights in the order of :data:`METRIC_NAMES`."""
        return (self.ov, self.iae, self.itae, self.iavu)


#: The paper's named weight sets: W1, W2 (heading; W2 as the paper's tables add up, see the
#: protocol), W3 (depth).
WEIGHTS: Mapping[str, Weights] = MappingProxyType(
    {
        "W1": Weights(10.0, 10.0, 0.1, 10.0),
        "W2": Weights(1.0, 10.0, 0.1, 10.0),
        "W3": Weights(0.0, 100.0, 1.0, 10.0),
    }
)


def parse_weights(spec: str | Sequence[float] | Weights) -> Weights:
    """Weights from a name ("W1", "w2", case-insensitive), a string "1,2,3,4", or 4 numbers.

    Raises ``ValueError`` naming the problem: unknown name, unparsable number, wrong count,
    negative or non-finite value, all zero.
    """
    if isinstance(spec, Weights):
        return spec
    if isinstance(spec, str):
        text = spec.strip()
        named = WEIGHTS.get(text.upper())
        if named is not None:
            return named
        if "," not in text:
            names = ", ".join(WEIGHTS)
            raise ValueError(f"unknown weights {spec!r}: use one of {names} or 'w1,w2,w3,w4'")
        parts = [p.strip() for p in text.split(",")]
        try:
            values = [float(p) for p in parts]
        except ValueError as exc:
            raise ValueError(f"weights {spec!r}: not a number ({exc})") from None
    else:
        try:
            values = [float(v) for v in spec]
        except (TypeError, ValueError) as exc:
            raise ValueError(f"weights {spec!r}: expected 4 numbers ({exc})") from None
    if len(values) != len(METRIC_NAMES):
        raise ValueError(
            f"weights {spec!r}: expected {len(METRIC_NAMES)} values "
            f"({', '.join(METRIC_NAMES)}), got {len(values)}"
        )
    return Weights(*values)


@dataclass(frozen=True)
class Metrics:
    """The paper's four metrics of one run (units in the module docstring)."""

    ov: float
    iae: float
    itae: float
    iavu: float

    def as_dict(self) -> dict[str, float]:
        """``{"OV": ..., "IAE": ..., "ITAE": ..., "IAVU": ...}``."""
        return dict(zip(METRIC_NAMES, self.as_tuple(), strict=True))

    def as_tuple(self) -> tuple[float, float, float, float]:
        """The metrics in the order of :data:`METRIC_NAMES`."""
        return (self.ov, self.iae, self.itae, self.iavu)


def _series(name: str, values: object, n: int | None = None) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if arr.ndim != 1 or arr.size == 0:
        raise ValueError(f"{name} must be a non-empty 1-D array, got shape {arr.shape}")
    if n is not None and arr.size != n:
        raise ValueError(f"{name} must have {n} samples, got {arr.size}")
    return arr


def _times(t: Sequence[float] | np.ndarray | None, n: int, ts: float) -> np.ndarray:
    if not (math.isfinite(ts) and ts > 0):
        raise ValueError(f"ts must be finite and > 0, got {ts}")
    if t is None:
        return ts * np.arange(n)
    times = _series("t", t, n)
    if not np.isfinite(times).all():
        raise ValueError("t must be finite")
    return times


def iae(error: np.ndarray, ts: float) -> float:
    """Integral of the absolute error, sum |e_k| Ts; inf if any e_k is not finite."""
    e = np.abs(np.asarray(error, dtype=float))
    return math.inf if not np.isfinite(e).all() else float(e.sum() * ts)


def itae(error: np.ndarray, t: np.ndarray, ts: float) -> float:
    """Integral of time times absolute error, sum t_k |e_k| Ts; inf if any e_k is not finite."""
    e = np.abs(np.asarray(error, dtype=float))
    return math.inf if not np.isfinite(e).all() else float((np.asarray(t) * e).sum() * ts)


def iavu(u: np.ndarray) -> float:
    """Total variation of the input, sum_k |u_k - u_{k-1}| (over all inputs); inf if not finite.

    ``u`` is (N,) or (N, nu), in the input's units (deg for the paper's metrics).
    """
    arr = np.asarray(u, dtype=float)
    if not np.isfinite(arr).all():
        return math.inf
    return float(np.abs(np.diff(arr, axis=0)).sum())


def overshoot(y: np.ndarray, y_ss: float) -> float:
    """Percent overshoot of ``y`` beyond ``y_ss`` in the direction of the step from ``y[0]``.

    Normalised by ``|y_ss|`` (by ``|y_ss - y[0]|`` if ``y_ss == 0``); inf if ``y`` is not finite.
    Raises ``ValueError`` if both are zero (no step).
    """
    arr = np.asarray(y, dtype=float)
    if not math.isfinite(y_ss):
        raise ValueError(f"y_ss must be finite, got {y_ss}")
    if not np.isfinite(arr).all():
        return math.inf
    y0 = float(arr[0])
    scale = abs(y_ss) if y_ss != 0 else abs(y_ss - y0)
    if scale == 0:
        raise ValueError("overshoot of a step of zero amplitude (y_ss = y[0] = 0) is undefined")
    direction = 1.0 if y_ss >= y0 else -1.0
    excess = float(np.max(direction * (arr - y_ss)))
    return max(0.0, excess) / scale * 100.0


def compute_metrics(
    t: Sequence[float] | np.ndarray | None,
    y_ref: Sequence[float] | np.ndarray,
    y: Sequence[float] | np.ndarray,
    u: Sequence[float] | np.ndarray,
    ts: float,
    *,
    step: bool,
    y_ss: float | None = None,
) -> Metrics:
    """All four metrics of one run.

    Parameters
    ----------
    t:
        Sample times (N,) in s, used by ITAE; None means ``t_k = k ts``.
    y_ref, y:
        Reference and measured output (N,), output units (deg for heading, m for depth).
    u:
        Applied input (N,) or (N, nu), deg.
    ts:
        Sample time, s (the rectangle width of IAE and ITAE).
    step:
        Step scenario (OV computed) or tracking scenario (OV = 0).
    y_ss:
        Final value of the step; None means the last reference sample ``y_ref[-1]``.
    """
    y_arr = _series("y", y)
    n = y_arr.size
    ref = _series("y_ref", y_ref, n)
    u_arr = np.asarray(u, dtype=float)
    if u_arr.ndim not in (1, 2) or u_arr.shape[0] != n:
        raise ValueError(f"u must have shape ({n},) or ({n}, nu), got {u_arr.shape}")
    times = _times(t, n, ts)
    error = ref - y_arr
    ov = 0.0
    if step:
        final = float(ref[-1]) if y_ss is None else float(y_ss)
        ov = math.inf if not math.isfinite(final) else overshoot(y_arr, final)
    return Metrics(ov=ov, iae=iae(error, ts), itae=itae(error, times, ts), iavu=iavu(u_arr))


def fitness(
    metrics: Metrics | Mapping[str, float], weights: Weights | str | Sequence[float]
) -> float:
    """``w1 OV + w2 IAE + w3 ITAE + w4 IAVU``; inf if a metric with a non-zero weight is not finite.

    ``metrics`` is a :class:`Metrics` or a mapping with the keys of :data:`METRIC_NAMES`;
    ``weights`` anything :func:`parse_weights` accepts.
    """
    w = parse_weights(weights)
    if isinstance(metrics, Metrics):
        values = metrics.as_tuple()
    else:
        missing = [name for name in METRIC_NAMES if name not in metrics]
        if missing:
            raise ValueError(f"metrics mapping lacks {missing}")
        values = tuple(float(metrics[name]) for name in METRIC_NAMES)
    total = 0.0
    for weight, value in zip(w.as_tuple(), values, strict=True):
        if weight == 0:
            continue
        if not math.isfinite(value):
            return math.inf
        total += weight * value
    return total


class RunningFitness:
    """The fitness of ``n`` runs sample by sample: :meth:`update` returns each sample's contribution.

    For samples ``k = 0, 1, ..`` (time ``t_k`` in s, reference and output in output units, input
    in deg, each shape ``(n,)``) the contribution is ``w2 |e_k| Ts + w3 t_k |e_k| Ts``, plus
    ``w4 |u_k - u_{k-1}|`` for ``k >= 1``, plus ``w1`` times the growth of the running overshoot
    (step runs, as :func:`overshoot` with ``y_0`` the first sample's output), so the contributions
    of the samples ``0..N-1`` add up to :func:`fitness` of :func:`compute_metrics` on them (to
    rounding). A zero weight drops its term (so a non-finite metric it would weight stays out).
    """

    def __init__(self, weights: Weights | str | Sequence[float], ts: float, n: int, *,
                 step: bool, y_ss: float | None = None) -> None:
        if step and (y_ss is None or not math.isfinite(y_ss)):
            raise ValueError(f"a step run needs a finite final value y_ss, got {y_ss}")
        self.weights = parse_weights(weights)
        self.ts, self.n, self.step, self.y_ss = float(ts), int(n), bool(step), y_ss
        self._u_prev: np.ndarray | None = None
        self._direction = np.ones(n)
        self._scale = np.ones(n)
        self._ov = np.zeros(n)

    def update(self, t: float, y_ref: np.ndarray, y: np.ndarray, u: np.ndarray) -> np.ndarray:
        """The contribution ``(n,)`` of the next sample (see the class docstring)."""
        w = self.weights
        y, u = np.asarray(y, dtype=float), np.asarray(u, dtype=float)
        e = np.abs(np.asarray(y_ref, dtype=float) - y)
        inc = np.zeros(self.n)
        if w.iae:
            inc += w.iae * e * self.ts
        if w.itae:
            inc += w.itae * t * e * self.ts
        if w.iavu and self._u_prev is not None:
            inc += w.iavu * np.abs(u - self._u_prev)
        if self.step and w.ov:
            y_ss = float(self.y_ss)  # type: ignore[arg-type]
            if self._u_prev is None:  # the first sample fixes the step's direction and scale
                self._direction = np.where(y_ss >= y, 1.0, -1.0)
                self._scale = np.abs(y_ss - y) if y_ss == 0 else np.full(self.n, abs(y_ss))
            ov = np.maximum(self._ov, self._direction * (y - y_ss) / self._scale * 100.0)
            inc += w.ov * (ov - self._ov)
            self._ov = ov
        self._u_prev = u.copy()
        return inc
