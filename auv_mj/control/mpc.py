"""Linear MPC on OSQP (condensed formulation), as in the seed paper (eqs. 11-21).

At step k, with the measured state ``x_k`` and the previewed reference ``xref_{k+1..k+Np}``::

    min_U  sum_{j=1..Np} (x_{k+j} - xref_{k+j})^T Q (x_{k+j} - xref_{k+j})
         + sum_{j=0..Np-1} u_{k+j}^T R u_{k+j}
         + sum_{j=1..Np} sum_c (rho1 s_{j,c} + rho2 s_{j,c}^2)            (only with state bounds)
    s.t.   x_{k+j+1} = A x_{k+j} + B u_{k+j}
           u_min <= u_{k+j} <= u_max
           |u_{k+j} - u_{k+j-1}| <= du_max          (optional; u_{k-1} = the input applied last step)
           x_min - s_j <= x_{k+j} <= x_max + s_j,  s_j >= 0   (optional, soft, j = 1..Np)

Control horizon Nc = Np; only u_k is applied. Units are those of the plant (the scenarios use SI
units and radians inside the MPC). States are eliminated (:mod:`auv_mj.control.condensed`), so the
QP has Np*nu (+ slack) variables; its Hessian and constraint matrix are fixed, and each step only
updates the linear term (and, with rate or state bounds, the bounds) of one OSQP workspace.

Accuracy: every OSQP iterate is refined to the exact solution of the QP on its active set, and the
result is used only if it passes a KKT (optimality) certificate (:mod:`auv_mj.control.refine`).
A certified iterate is used even if OSQP stopped early (``maximum iterations reached``: counted in
``n_rescued``); an accepted but uncertified one (``solved``, degenerate case) is used as OSQP gave it.

Failure policy: :meth:`MPC.solve` never raises on a numerical problem. When OSQP does not return a
usable solution (status other than ``solved``/``solved inaccurate`` and no certified refinement,
non-finite iterate, exception) or the measured state / reference is not finite, the controller
applies a *safe input*: the next input of the last successful plan while that plan lasts (Np
steps), else the previously applied input, else zero, always clamped to the input and rate bounds.
Each such step is counted in ``n_fallbacks``. Shape errors in the arguments are programming errors and raise ``ValueError``.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

from auv_mj.control.condensed import RowBlock, build_condensed_qp
from auv_mj.control.prediction import get_prediction
from auv_mj.control.refine import ActiveSetRefiner

__all__ = [
    "DEFAULT_OSQP_SETTINGS",
    "DEFAULT_SOFT_WEIGHT",
    "DEFAULT_SOFT_WEIGHT_QUAD",
    "MPC",
    "WarmStart",
]

#: OSQP 1.x settings used unless overridden (measurements behind them: docs/mpc.md). OSQP's own
#: polishing is off because OSQP 1.1 prints to the C stdout when it finds nothing to polish; the
#: active-set refinement (auv_mj.control.refine) does the polishing instead.
DEFAULT_OSQP_SETTINGS: Mapping[str, Any] = MappingProxyType(
    {
        "verbose": False,
        "eps_abs": 1e-6,
        "eps_rel": 1e-6,
        "max_iter": 4000,
        "polishing": False,
        "check_termination": 5,
        "warm_starting": True,
    }
)

#: L1 (exact-penalty) weight of a state-bound violation, cost units per unit of state per step.
DEFAULT_SOFT_WEIGHT = 1e3
#: Quadratic weight of a state-bound violation, cost units per (unit of state)^2 per step.
DEFAULT_SOFT_WEIGHT_QUAD = 1e5

_SOLVED = osqp.SolverStatus.OSQP_SOLVED
_INACCURATE = osqp.SolverStatus.OSQP_SOLVED_INACCURATE

ArrayLike = float | Sequence[float] | np.ndarray


class WarmStart(enum.Enum):
    """How each OSQP solve is started."""

    #: From the previous solution (primal and dual) as it is. Measured best (docs/mpc.md).
    PREVIOUS = "previous"
    #: From the previous solution shifted one step ahead (last step repeated).
    SHIFT = "shift"
    #: From zero every time (OSQP's warm_starting off).
    COLD = "cold"


def _horizon(value: Any) -> int:
    """Validate the prediction horizon: an integer >= 1 (an integral float is accepted)."""
    try:
        number = float(value)
        ok = not isinstance(value, bool | str | bytes) and number.is_integer() and number >= 1
    except (TypeError, ValueError, OverflowError):
        ok = False
    if not ok:
        raise ValueError(f"horizon (Np) must be an integer >= 1, got {value!r}")
    return int(number)


def _vector(name: str, value: ArrayLike, n: int, *, allow_inf: bool = False) -> np.ndarray:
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


def _positive(name: str, value: ArrayLike, n: int, *, allow_inf: bool = False) -> np.ndarray:
    arr = _vector(name, value, n, allow_inf=allow_inf)
    if (arr <= 0).any():
        raise ValueError(f"{name} must be > 0 element-wise, got {arr}")
    return arr


def _shift(v: np.ndarray, blocks: list[RowBlock]) -> np.ndarray:
    """Copy of ``v`` with each per-step block moved one step ahead (the last step repeated)."""
    out = v.copy()
    for b in blocks:
        if b.steps > 1:
            seg = v[b.first : b.first + b.steps * b.width]
            out[b.first : b.first + (b.steps - 1) * b.width] = seg[b.width :]
    return out


class MPC:
    """Receding-horizon linear MPC with diagonal weights, solved by OSQP.

    Parameters
    ----------
    A, B:
        Discrete-time plant ``x+ = A x + B u``, shapes (nx, nx), (nx, nu) (a 1-D B is one input).
    q, r:
        Diagonals of Q (nx,) and R (nu,), > 0. A scalar is broadcast.
    horizon:
        Prediction (= control) horizon Np, an integer >= 1.
    u_min, u_max:
        Input bounds (scalar or (nu,)), plant units (rad for the fins); +-inf allowed.
    du_max:
        Optional bound on |u_{k+j} - u_{k+j-1}| per sample (scalar or (nu,), > 0), plant units.
    x_min, x_max:
        Optional soft state bounds ((nx,), +-inf for an unbounded component), plant units.
    soft_weight, soft_weight_quad:
        L1 and quadratic penalty of a state-bound violation (per predicted step and component).
        The L1 term makes the penalty exact: when the hard-constrained problem is feasible and
        ``soft_weight`` exceeds its largest multiplier, the soft solution equals the hard one.
    settings:
        OSQP settings overriding :data:`DEFAULT_OSQP_SETTINGS` (OSQP 1.x names, e.g. ``polishing``).
    warm_start:
        A :class:`WarmStart` (or its value); True means PREVIOUS, False means COLD.
    accept_inaccurate:
        Accept OSQP's ``solved inaccurate`` status (a finite iterate that met relaxed tolerances).
    refine:
        Refine every accepted OSQP iterate to the exact solution on its active set, certified by
        the KKT conditions (:mod:`auv_mj.control.refine`); if the certificate fails (degenerate
        active sets), OSQP's iterate is used as is (counted in ``n_unrefined``).

    Attributes
    ----------
    n_solves, n_fallbacks:
        Calls of :meth:`solve`, and of those how many applied the safe input.
    n_inaccurate, n_unrefined, n_rescued:
        Accepted ``solved inaccurate`` solutions; accepted solutions the refinement could not
        certify (used as OSQP returned them); solves OSQP did not finish whose refined iterate
        was certified optimal and used. All counters are reset by :meth:`reset`.
    last_status:
        OSQP's status string of the last solve, or ``"non-finite input"`` / ``"exception: ..."``.
    last_fallback:
        Whether the last :meth:`solve` applied the safe input.
    last_iter, total_iter:
        ADMM iterations of the last solve and summed since the last reset.
    last_solve_time:
        Wall time of the last :meth:`solve` call, seconds (time.perf_counter).
    """

    def __init__(
        self,
        A: np.ndarray,
        B: np.ndarray,
        q: ArrayLike,
        r: ArrayLike,
        horizon: int,
        *,
        u_min: ArrayLike,
        u_max: ArrayLike,
        du_max: ArrayLike | None = None,
        x_min: ArrayLike | None = None,
        x_max: ArrayLike | None = None,
        soft_weight: float = DEFAULT_SOFT_WEIGHT,
        soft_weight_quad: float = DEFAULT_SOFT_WEIGHT_QUAD,
        settings: Mapping[str, Any] | None = None,
        warm_start: WarmStart | str | bool = WarmStart.PREVIOUS,
        accept_inaccurate: bool = True,
        refine: bool = True,
    ) -> None:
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
        nx, nu = B.shape
        self.nx, self.nu = nx, nu
        self.horizon = _horizon(horizon)
        self.q = _positive("q", q, nx)
        self.r = _positive("r", r, nu)
        self.u_min = _vector("u_min", u_min, nu, allow_inf=True)
        self.u_max = _vector("u_max", u_max, nu, allow_inf=True)
        if (self.u_min > self.u_max).any():
            raise ValueError(f"u_min must be <= u_max, got {self.u_min} > {self.u_max}")
        self.du_max = None if du_max is None else _positive("du_max", du_max, nu, allow_inf=True)
        self.x_min = None if x_min is None else _vector("x_min", x_min, nx, allow_inf=True)
        self.x_max = None if x_max is None else _vector("x_max", x_max, nx, allow_inf=True)
        if self.x_min is not None and self.x_max is not None and (self.x_min > self.x_max).any():
            raise ValueError(f"x_min must be <= x_max, got {self.x_min} > {self.x_max}")
        if not (np.isfinite(soft_weight) and soft_weight >= 0):
            raise ValueError(f"soft_weight must be finite and >= 0, got {soft_weight}")
        if not (np.isfinite(soft_weight_quad) and soft_weight_quad > 0):
            raise ValueError(f"soft_weight_quad must be finite and > 0, got {soft_weight_quad}")
        self.soft_weight = float(soft_weight)
        self.soft_weight_quad = float(soft_weight_quad)
        if isinstance(warm_start, bool):
            warm_start = WarmStart.PREVIOUS if warm_start else WarmStart.COLD
        try:
            self.warm_start = WarmStart(warm_start)
        except ValueError as exc:
            choices = [w.value for w in WarmStart]
            raise ValueError(f"warm_start must be one of {choices}, got {warm_start!r}") from exc
        self.accept_inaccurate = bool(accept_inaccurate)
        self.settings = {**DEFAULT_OSQP_SETTINGS, **(settings or {})}
        if self.warm_start is WarmStart.COLD:
            self.settings["warm_starting"] = False

        self._spec = {
            "A": A, "B": B, "q": self.q, "r": self.r, "horizon": self.horizon,
            "u_min": self.u_min, "u_max": self.u_max, "du_max": self.du_max,
            "x_min": self.x_min, "x_max": self.x_max, "soft_weight": self.soft_weight,
            "soft_weight_quad": self.soft_weight_quad, "settings": dict(self.settings),
            "warm_start": self.warm_start, "accept_inaccurate": self.accept_inaccurate,
            "refine": refine,
        }  # fmt: skip
        F, G = get_prediction(A, B).matrices(self.horizon)
        self._qp = build_condensed_qp(
            F, G, self.q, self.r, self.u_min, self.u_max, self.du_max, self.x_min, self.x_max,
            self.soft_weight, self.soft_weight_quad,
        )  # fmt: skip
        qp = self._qp
        self._refiner = ActiveSetRefiner(qp.P, qp.C) if refine else None
        self._solver = osqp.OSQP(algebra="builtin")  # skips probing for the mkl/cuda builds
        self._solver.setup(
            sp.csc_matrix(np.triu(qp.P)), qp.q.copy(), sp.csc_matrix(qp.C), qp.l.copy(),
            qp.u.copy(), **self.settings,
        )  # fmt: skip
        self.reset()

    def __reduce__(self) -> tuple[Any, tuple[dict[str, Any]]]:
        """Pickle as the constructor arguments: an unpickled controller is freshly reset."""
        return (_rebuild, (self._spec,))

    # ------------------------------------------------------------------ public API
    @property
    def n_variables(self) -> int:
        """QP size: Np*nu inputs plus the slacks of the soft state bounds."""
        return int(self._qp.q.size)

    @property
    def plan(self) -> np.ndarray | None:
        """Copy of the inputs (Np, nu) planned by the last successful solve, or None."""
        return None if self._plan is None else self._plan.copy()

    @property
    def u_prev(self) -> np.ndarray | None:
        """Copy of the input (nu,) applied at the last step, or None."""
        return None if self._u_prev is None else self._u_prev.copy()

    def reset(self, u_prev: ArrayLike | None = None) -> None:
        """Start a new episode: forget the plan, the warm start and the counters.

        ``u_prev`` (nu,), plant units, is the input applied just before the first step; it anchors
        the rate bound of the first move and the fallback. It is clamped to [u_min, u_max].
        Without it the first move has no rate bound.
        """
        if u_prev is None:
            self._u_prev: np.ndarray | None = None
        else:
            self._u_prev = np.clip(_vector("u_prev", u_prev, self.nu), self.u_min, self.u_max)
        self._z: np.ndarray | None = None  # warm start for the next solve (primal, dual)
        self._y: np.ndarray | None = None
        self._plan: np.ndarray | None = None  # (Np, nu) inputs of the last successful solve
        self._plan_age = 0
        self.n_solves = 0
        self.n_fallbacks = 0
        self.n_inaccurate = 0
        self.n_unrefined = 0
        self.n_rescued = 0
        self.total_iter = 0
        self.last_iter = 0
        self.last_status = "unsolved"
        self.last_fallback = False
        self.last_solve_time = 0.0

    def solve(self, x: ArrayLike, x_ref: ArrayLike | None = None) -> np.ndarray:
        """Return the input u_k (nu,) to apply at the measured state ``x`` (nx,).

        ``x_ref`` is the previewed reference x_ref[k+1..k+Np] of shape (Np, nx), or (nx,) for a
        constant one, or None for zero. Never raises on numerical trouble (see the module
        docstring); raises ``ValueError`` only if a shape is wrong.
        """
        t0 = time.perf_counter()
        x = np.asarray(x, dtype=float).reshape(-1)
        if x.shape != (self.nx,):
            raise ValueError(f"x must have shape ({self.nx},), got {x.shape}")
        ref = self._reference(x_ref)
        self.n_solves += 1
        if np.isfinite(x).all() and np.isfinite(ref).all():
            u = self._solve_qp(x, ref)
        else:
            u = self._fallback("non-finite input")
        self._u_prev = u
        self.last_solve_time = time.perf_counter() - t0
        return u.copy()

    # ------------------------------------------------------------------ internals
    def _reference(self, x_ref: ArrayLike | None) -> np.ndarray:
        n, nx = self.horizon, self.nx
        if x_ref is None:
            return np.zeros(n * nx)
        ref = np.asarray(x_ref, dtype=float)
        if ref.shape == (nx,):
            return np.tile(ref, n)
        if ref.shape != (n, nx):
            raise ValueError(f"x_ref must have shape ({n}, {nx}) or ({nx},), got {ref.shape}")
        return ref.reshape(-1)

    def _first_move_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds (nu,) of u_k: input bounds intersected with the rate bound around u_{k-1}."""
        if self.du_max is None or self._u_prev is None:
            return self.u_min, self.u_max
        return (
            np.maximum(self.u_min, self._u_prev - self.du_max),
            np.minimum(self.u_max, self._u_prev + self.du_max),
        )

    def _start_point(self) -> tuple[np.ndarray, np.ndarray]:
        if self._z is None or self._y is None:
            return np.zeros(self._qp.q.size), np.zeros(self._qp.l.size)
        if self.warm_start is WarmStart.SHIFT:
            return _shift(self._z, self._qp.var_blocks), _shift(self._y, self._qp.row_blocks)
        return self._z, self._y

    def _solve_qp(self, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
        qp = self._qp
        try:
            qp.vectors(x, ref, *self._first_move_box())
            if qp.bounds_vary:
                self._solver.update(q=qp.q, l=qp.l, u=qp.u)
            else:
                self._solver.update(q=qp.q)
            if self.warm_start is not WarmStart.COLD:
                z0, y0 = self._start_point()
                self._solver.warm_start(x=z0, y=y0)
            res = self._solver.solve(raise_error=False)
            status, n_iter = res.info.status_val, int(res.info.iter)
            self.last_status = str(res.info.status)
            z = np.full(qp.q.size, np.nan) if res.x is None else np.array(res.x, dtype=float)
            y = np.full(qp.l.size, np.nan) if res.y is None else np.array(res.y, dtype=float)
        except Exception as exc:  # noqa: BLE001 - the policy is to never raise here
            return self._fallback(f"exception: {exc!r}")
        self.last_iter = n_iter
        self.total_iter += n_iter
        accepted = status == _SOLVED or (self.accept_inaccurate and status == _INACCURATE)
        z_ok = z.shape == qp.q.shape and bool(np.isfinite(z).all())
        y_ok = y.shape == qp.l.shape and bool(np.isfinite(y).all())
        refined = None
        if self._refiner is not None and z_ok and y_ok:
            try:
                refined = self._refiner.refine(qp.q, qp.l, qp.u, z, y)
            except Exception:  # noqa: BLE001 - e.g. a LinAlgError: keep OSQP's iterate
                refined = None
        if refined is not None:
            z, y = refined
            self.n_rescued += int(not accepted)
        elif not accepted:
            return self._fallback(self.last_status)
        elif not z_ok:
            return self._fallback(f"{self.last_status} (non-finite iterate)")
        else:
            self.n_unrefined += int(self._refiner is not None)
        self.n_inaccurate += int(accepted and status == _INACCURATE)
        self._z = z
        self._y = y if y_ok else None
        self._plan = z[: qp.n_u].reshape(self.horizon, self.nu).copy()
        self._plan_age = 0
        self.last_fallback = False
        return np.clip(self._plan[0], *self._first_move_box())

    def _fallback(self, reason: str) -> np.ndarray:
        """Safe input: next input of the last plan, else the previous input, else zero (clamped)."""
        self.n_fallbacks += 1
        self.last_fallback = True
        self.last_status = reason
        self._plan_age += 1
        if self._plan is not None and self._plan_age < self.horizon:
            u = self._plan[self._plan_age]
        elif self._u_prev is not None:
            u = self._u_prev
        else:
            u = np.zeros(self.nu)
        if self.warm_start is WarmStart.SHIFT and self._z is not None and self._y is not None:
            self._z, self._y = self._start_point()  # keep the shifted start in step with time
        return np.clip(u, *self._first_move_box())


def _rebuild(spec: dict[str, Any]) -> MPC:
    """Unpickling helper (OSQP workspaces cannot be pickled; the controller is rebuilt)."""
    spec = dict(spec)
    return MPC(
        spec.pop("A"), spec.pop("B"), spec.pop("q"), spec.pop("r"), spec.pop("horizon"), **spec
    )
