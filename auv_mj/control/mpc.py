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

The QP is solved by OSQP, with one exact shortcut: when no constraint binds. The unconstrained
minimiser ``U* = -(P_UU)^-1 q_U`` is a precomputed linear map of ``(x_k, u_{k-1}, Xref)``, and so
are all the constraints evaluated at it (:func:`auv_mj.control.condensed.build_shortcut`). Each
step evaluates that map first (one matrix-vector product); if ``(U*, S = 0)`` satisfies every
constraint (input box, rate bounds from ``u_{k-1}``, soft state bounds with zero slack) it *is*
the QP's solution (a KKT point of a strictly convex QP), and OSQP is not called (``n_shortcut``).
Otherwise OSQP solves the QP as usual, warm-started from the last solution whichever path gave it.
``shortcut=False`` calls OSQP on every step.

Accuracy: every OSQP iterate is refined to the exact solution of the QP on its active set, and the
result is used only if it passes a KKT (optimality) certificate (:mod:`auv_mj.control.refine`).
A certified iterate is used even if OSQP stopped early (``maximum iterations reached``: counted in
``n_rescued``); an accepted but uncertified one (``solved``, degenerate case) is used as OSQP gave it.

Failure policy: :meth:`MPC.solve` never raises on a numerical problem. When OSQP does not return a
usable solution (status other than ``solved``/``solved inaccurate`` and no certified refinement,
non-finite iterate, exception) or the measured state / reference is not finite, the controller
applies a *safe input*: the next input of the last successful plan while that plan lasts (Np
steps), else the previously applied input, else zero, always clamped to the input and rate bounds.
Each such step is counted in ``n_fallbacks``. Shape errors in the arguments are programming errors
and raise ``ValueError``.

Cost: the per-step data live in one preallocated vector ``v = [x_k; u_{k-1}; Xref]``; a step copies
x and the preview into it and, on the shortcut path, does one matrix-vector product and one
comparison (a few microseconds). OSQP is driven through its extension object (no per-call
wrapper overhead), and the refiner is set up on the first step that needs it. Measurements:
docs/mpc.md.
"""

from __future__ import annotations

import enum
import time
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np
import osqp
import scipy.linalg as sla
import scipy.sparse as sp

from auv_mj.control.condensed import RowBlock, build_condensed_qp, build_shortcut
from auv_mj.control.prediction import get_prediction
from auv_mj.control.refine import ActiveSetRefiner

__all__ = [
    "DEFAULT_OSQP_SETTINGS",
    "DEFAULT_SOFT_WEIGHT",
    "DEFAULT_SOFT_WEIGHT_QUAD",
    "MPC",
    "SHORTCUT_STATUS",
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
#: ``last_status`` of a step answered by the exact unconstrained shortcut.
SHORTCUT_STATUS = "solved (shortcut)"
_OSQP_INFTY = 1e30  # OSQP's infinity; the wrapper clamps bounds to it, we do it once
_now = time.perf_counter
_INF = float("inf")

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


def _spd_inverse(mat: np.ndarray) -> np.ndarray | None:
    """Inverse of a symmetric positive-definite matrix by Cholesky, or None if it is not one."""
    try:
        factor = sla.cho_factor(mat, lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        return None
    inv = sla.cho_solve(factor, np.eye(mat.shape[0]), check_finite=False)
    inv = 0.5 * (inv + inv.T)
    return inv if np.isfinite(inv).all() else None


def _csc_parts(dense: np.ndarray, itype: type = np.int32) -> tuple[np.ndarray, ...]:
    """CSC arrays (data, row indices, column pointers) of the non-zeros of a dense matrix."""
    cols, rows = np.nonzero(dense.T)  # column-major order: sorted by column, then row
    indptr = np.zeros(dense.shape[1] + 1, dtype=itype)
    np.cumsum(np.bincount(cols, minlength=dense.shape[1]), out=indptr[1:])
    return dense[rows, cols], rows.astype(itype), indptr


class _CscView:
    """The attributes of a scipy CSC matrix that OSQP's extension reads (shape, data, ...)."""

    def __init__(self, dense: np.ndarray, itype: type) -> None:
        self.shape = dense.shape
        self.data, self.indices, self.indptr = _csc_parts(dense, itype)
        self.nnz = self.data.size


#: Settings the osqp wrapper translates rather than passes through (then its setup is used).
_WRAPPER_ONLY_SETTINGS = frozenset({"polish", "warm_start", "solver_type", "cg_preconditioner"})


class _Result:
    """What :meth:`_OsqpSession.solve` returns: the fields of ``osqp.OSQP.solve``'s result used
    here (``x``, ``y``, ``info.status``, ``info.status_val``, ``info.iter``)."""

    __slots__ = ("info", "x", "y")

    def __init__(self, x: np.ndarray, y: np.ndarray, info: Any) -> None:
        self.x, self.y, self.info = x, y, info


class _OsqpSession:
    """An OSQP 1.x workspace driven with the least Python per call.

    ``osqp.OSQP.setup`` spends 130-180 us in Python (sparse-format checks and conversions) around
    a 5-40 us C setup, and ``update``/``solve`` 5-10 us per call (bound clamping, a namespace of
    every info field). The extension object behind the wrapper takes the same calls directly, so
    it is used when this osqp build has it (``direct``); otherwise the public wrapper API is used.
    Bounds passed here must already be clamped to OSQP's infinity (1e30).
    """

    def __init__(
        self,
        P_upper: np.ndarray,
        q: np.ndarray,
        C: np.ndarray,
        low: np.ndarray,
        up: np.ndarray,
        settings: Mapping[str, Any],
    ) -> None:
        wrapper = osqp.OSQP(algebra="builtin")  # skips probing for the mkl/cuda builds
        self.wrapper = wrapper
        self._ext = None
        if not _WRAPPER_ONLY_SETTINGS.intersection(settings):
            try:
                self._ext = self._direct_setup(wrapper, P_upper, q, C, low, up, settings)
            except Exception:  # noqa: BLE001 - another osqp layout, or a setup error: see below
                self._ext = None
        if self._ext is None:  # the public API (also reports setup errors as osqp does)
            P_csc = sp.csc_matrix(_csc_parts(P_upper, np.int64), shape=P_upper.shape)
            C_csc = sp.csc_matrix(_csc_parts(C, np.int64), shape=C.shape)
            wrapper.setup(P_csc, q.copy(), C_csc, low.copy(), up.copy(), **settings)
        self.direct = self._ext is not None

    @staticmethod
    def _direct_setup(wrapper, P_upper, q, C, low, up, settings):
        ext = wrapper.ext
        if wrapper._dtype is not np.float64:
            return None
        itype = wrapper._itype
        opts = ext.OSQPSettings()
        ext.osqp_set_default_settings(opts)
        for key, value in settings.items():
            if key.startswith("_") or not hasattr(opts, key):
                return None  # unknown name: let the wrapper raise its error
            setattr(opts, key, value)
        m, n = C.shape
        solver = ext.OSQPSolver(
            ext.CSC(_CscView(P_upper, itype)), q.copy(), ext.CSC(_CscView(C, itype)),
            low.copy(), up.copy(), m, n, opts,
        )  # fmt: skip
        if "rho" in settings:
            solver.update_rho(settings["rho"])  # as the wrapper does after its setup
        needed = ("update_data_vec", "warm_start", "solve", "solution", "info")
        if not all(hasattr(solver, name) for name in needed):
            return None
        wrapper._solver, wrapper.settings, wrapper.m, wrapper.n = solver, opts, m, n
        return solver

    def update(self, q: np.ndarray, l: np.ndarray | None = None, u: np.ndarray | None = None):
        if self._ext is None:
            self.wrapper.update(
                **{k: v for k, v in (("q", q), ("l", l), ("u", u)) if v is not None}
            )
        else:
            self._ext.update_data_vec(q=q, l=l, u=u)

    def warm_start(self, x: np.ndarray, y: np.ndarray) -> None:
        if self._ext is None:
            self.wrapper.warm_start(x=x, y=y)
        else:
            self._ext.warm_start(x, y)

    def solve(self, raise_error: bool = False) -> Any:
        ext = self._ext
        if ext is None:
            return self.wrapper.solve(raise_error=raise_error)
        ext.solve()
        sol = ext.solution
        return _Result(sol.x, sol.y, ext.info)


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
    shortcut:
        Answer a step in closed form when the unconstrained minimiser satisfies every constraint
        (then it is the QP's exact solution; see the module docstring); False calls OSQP always.
        (Unavailable, like the refinement, if the Hessian is numerically not positive definite.)

    Attributes
    ----------
    n_solves, n_fallbacks:
        Calls of :meth:`solve`, and of those how many applied the safe input.
    n_shortcut, n_osqp:
        Steps answered by the shortcut, and by OSQP (used OSQP's refined or accepted iterate);
        ``n_shortcut + n_osqp + n_fallbacks == n_solves``.
    n_osqp_calls:
        OSQP solves made (``n_osqp`` plus those that ended in a fallback).
    n_inaccurate, n_unrefined, n_rescued:
        Accepted ``solved inaccurate`` solutions; accepted solutions the refinement could not
        certify (used as OSQP returned them); solves OSQP did not finish whose refined iterate
        was certified optimal and used. All counters are reset by :meth:`reset`.
    last_status:
        OSQP's status string of the last solve, :data:`SHORTCUT_STATUS` for a shortcut step, or
        ``"non-finite input"`` / ``"exception: ..."``.
    last_fallback:
        Whether the last :meth:`solve` applied the safe input.
    last_iter, total_iter:
        ADMM iterations of the last solve (0 for a shortcut) and summed since the last reset.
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
        shortcut: bool = True,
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
            "refine": refine, "shortcut": shortcut,
        }  # fmt: skip
        n = self.horizon
        F, G = get_prediction(A, B).matrices(n)
        qp = self._qp = build_condensed_qp(
            F, G, self.q, self.r, self.u_min, self.u_max, self.du_max, self.x_min, self.x_max,
            self.soft_weight, self.soft_weight_quad,
        )  # fmt: skip
        n_u = qp.n_u
        # (P_UU)^-1, shared by the shortcut and the refiner (None: not numerically PD)
        self._h_inv = _spd_inverse(qp.P[:n_u, :n_u])
        self.shortcut = bool(shortcut) and self._h_inv is not None
        self._use_refiner = bool(refine) and self._h_inv is not None
        self._refiner_obj: ActiveSetRefiner | None = None  # built on the first OSQP solve

        # OSQP-ready vectors (infinite bounds clamped once to OSQP's infinity)
        self._qv = qp.q.copy()
        self._lv = np.clip(qp.l, -_OSQP_INFTY, _OSQP_INFTY)
        self._uv = np.clip(qp.u, -_OSQP_INFTY, _OSQP_INFTY)
        self._solver = _OsqpSession(
            np.triu(qp.P), self._qv, qp.C, self._lv, self._uv, self.settings
        )
        self._box_lo = np.clip(self.u_min, -_OSQP_INFTY, _OSQP_INFTY)
        self._box_hi = np.clip(self.u_max, -_OSQP_INFTY, _OSQP_INFTY)
        self._w = np.empty(qp.data.shape[0])
        self._q_u = self._qv[:n_u]  # view

        # v = [x_k; u_{k-1}; Xref] and its views
        self._v = np.zeros(qp.n_v)
        self._vx = self._v[:nx]
        self._vu = self._v[nx : nx + nu]
        self._vref = self._v[nx + nu :]
        self._vref2d = self._vref.reshape(n, nx)
        self._x_shape = (nx,)
        self._ref_shape = (n, nx)
        self._flat_shape = (n * nx,)
        self._ref_zero = True  # the preview part of v holds zeros

        if self.shortcut:
            sc = self._sc = build_shortcut(qp, self._h_inv, self.u_min, self.u_max, self.du_max)
            rows = sc.check.shape[0]
            self._rbufs = (np.empty(rows), np.empty(rows))  # alternate: the plan is a view
            self._plan_views = tuple(b[:n_u].reshape(n, nu) for b in self._rbufs)
            self._ok = np.empty(rows, dtype=bool)
            nz, m = qp.q.size, qp.l.size
            self._z_short = np.zeros(nz)  # warm start after a shortcut step: (U*, 0) ...
            self._y_short = np.zeros(m)  # ... with y = -rho1 on the rows S >= 0 (all else 0)
            if qp.n_s:
                self._y_short[m - qp.n_s :] = -self.soft_weight
        else:
            self._sc = None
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
        return self._vu.copy() if self._has_u_prev else None

    def reset(self, u_prev: ArrayLike | None = None) -> None:
        """Start a new episode: forget the plan, the warm start and the counters.

        ``u_prev`` (nu,), plant units, is the input applied just before the first step; it anchors
        the rate bound of the first move and the fallback. It is clamped to [u_min, u_max].
        Without it the first move has no rate bound.
        """
        if u_prev is None:
            self._has_u_prev = False
            self._vu[...] = 0.0
        else:
            self._vu[...] = np.clip(_vector("u_prev", u_prev, self.nu), self.u_min, self.u_max)
            self._has_u_prev = True
        if self._sc is not None:
            self._bound = self._sc.bound if self._has_u_prev else self._sc.bound_free
            self._cur = 0  # which of the two shortcut buffers the next step writes
        self._z: np.ndarray | None = None  # warm start for the next OSQP solve (primal, dual)
        self._y: np.ndarray | None = None
        self._z_from_plan = False  # the last success was a shortcut: warm start from its plan
        self._plan: np.ndarray | None = None  # (Np, nu) inputs of the last successful solve
        self._plan_age = 0
        self.n_solves = 0
        self.n_shortcut = 0
        self.n_osqp = 0
        self.n_osqp_calls = 0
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
        docstring); raises ``ValueError`` only if a shape is wrong. Fastest with float64 arrays.
        """
        t0 = _now()
        if x.__class__ is not np.ndarray or x.shape != self._x_shape:
            x = self._as_state(x)
        if x_ref is None:
            if not self._ref_zero:
                self._vref.fill(0.0)
                self._ref_zero = True
        else:
            if x_ref.__class__ is not np.ndarray:
                x_ref = np.asarray(x_ref, dtype=float)
            shape = x_ref.shape
            if shape != self._ref_shape and shape != self._x_shape:
                raise ValueError(
                    f"x_ref must have shape {self._ref_shape} or {self._x_shape}, got {shape}"
                )
            self._vref2d[...] = x_ref  # a (nx,) reference is broadcast over the horizon
            self._ref_zero = False
        self._vx[...] = x
        return self._step(t0)

    def solve_preview(self, x: np.ndarray, ref_flat: np.ndarray) -> np.ndarray:
        """:meth:`solve` with the preview already flat: ``ref_flat`` (Np*nx,) is
        ``[xref_{k+1}; ...; xref_{k+Np}]`` (a C-contiguous (Np, nx) array's ``ravel()``)."""
        t0 = _now()
        if x.__class__ is not np.ndarray or x.shape != self._x_shape:
            x = self._as_state(x)
        if ref_flat.__class__ is not np.ndarray or ref_flat.shape != self._flat_shape:
            ref_flat = np.asarray(ref_flat, dtype=float)
            if ref_flat.shape != self._flat_shape:
                raise ValueError(
                    f"ref_flat must have shape {self._flat_shape}, got {ref_flat.shape}"
                )
        self._vref[...] = ref_flat
        self._ref_zero = False
        self._vx[...] = x
        return self._step(t0)

    # ------------------------------------------------------------------ internals
    @property
    def _refiner(self) -> ActiveSetRefiner | None:
        """The active-set refiner (None if disabled), built on first use from (P_UU)^-1."""
        if self._refiner_obj is None and self._use_refiner:
            qp = self._qp
            n_u, nz = qp.n_u, qp.q.size
            p_inv = np.zeros((nz, nz))
            p_inv[:n_u, :n_u] = self._h_inv
            if nz > n_u:
                p_inv.flat[n_u * (nz + 1) :: nz + 1] = 0.5 / self.soft_weight_quad
            self._refiner_obj = ActiveSetRefiner(qp.P, qp.C, p_inv=p_inv)
        return self._refiner_obj

    def _as_state(self, x: ArrayLike) -> np.ndarray:
        arr = np.asarray(x, dtype=float).reshape(-1)
        if arr.shape != self._x_shape:
            raise ValueError(f"x must have shape ({self.nx},), got {arr.shape}")
        return arr

    def _step(self, t0: float) -> np.ndarray:
        """One step on the filled ``v``: the shortcut if it applies, else OSQP, else fallback."""
        self.n_solves += 1
        sc = self._sc
        v = self._v
        # finite iff the sum of squares is (no invalid-value warning on inf or NaN, unlike the
        # products below); a huge but finite v (> 1e154) is checked element-wise
        finite = v.dot(v) < _INF or bool(np.isfinite(v).all())
        if sc is not None and finite:
            cur = self._cur
            r = self._rbufs[cur]
            np.dot(sc.check, v, out=r)
            ok = self._ok
            np.less_equal(r, self._bound, out=ok)
            if np.count_nonzero(ok) == ok.size:
                u = r[: self.nu].copy()
                self._plan = self._plan_views[cur]
                self._cur = 1 - cur  # the next step must not overwrite this plan
                self._plan_age = 0
                self._z_from_plan = True
                self.n_shortcut += 1
                self.last_iter = 0
                self.last_status = SHORTCUT_STATUS
                self.last_fallback = False
                self._vu[...] = u
                self._has_u_prev = True
                self._bound = sc.bound
                self.last_solve_time = _now() - t0
                return u
        u = self._solve_qp() if finite else self._fallback("non-finite input")
        self._vu[...] = u
        self._has_u_prev = True
        if sc is not None:
            self._bound = sc.bound
        self.last_solve_time = _now() - t0
        return u

    def _first_move_box(self) -> tuple[np.ndarray, np.ndarray]:
        """Bounds (nu,) of u_k: input bounds intersected with the rate bound around u_{k-1}
        (infinite bounds clamped to +-1e30)."""
        if self.du_max is None or not self._has_u_prev:
            return self._box_lo, self._box_hi
        return (
            np.maximum(self._box_lo, self._vu - self.du_max),
            np.minimum(self._box_hi, self._vu + self.du_max),
        )

    def _start_point(self) -> tuple[np.ndarray, np.ndarray]:
        qp = self._qp
        if self._z_from_plan:  # last success was a shortcut: (U*, S = 0) and its multipliers
            z, y = self._z_short, self._y_short
            z[: qp.n_u] = self._plan.reshape(-1)
        elif self._z is None or self._y is None:
            return np.zeros(qp.q.size), np.zeros(qp.l.size)
        else:
            z, y = self._z, self._y
        if self.warm_start is WarmStart.SHIFT:
            return _shift(z, qp.var_blocks), _shift(y, qp.row_blocks)
        return z, y

    def _update_vectors(self) -> None:
        """q, l, u of the OSQP problem for the current ``v``."""
        qp = self._qp
        if qp.soft:
            w = self._w
            np.dot(qp.data, self._v, out=w)
            self._q_u[...] = w[: qp.n_u]
            for side in qp.soft:
                target = self._uv if side.upper else self._lv
                np.add(w[side.data_rows], side.bound, out=target[side.rows])
        else:
            np.dot(qp.data, self._v, out=self._q_u)
        if self.du_max is not None:
            lo, hi = self._first_move_box()
            self._lv[: self.nu] = lo
            self._uv[: self.nu] = hi

    def _solve_qp(self) -> np.ndarray:
        qp = self._qp
        solver = self._solver
        self.n_osqp_calls += 1
        try:
            self._update_vectors()
            if qp.bounds_vary:
                solver.update(q=self._qv, l=self._lv, u=self._uv)
            else:
                solver.update(q=self._qv)
            if self.warm_start is not WarmStart.COLD:
                z0, y0 = self._start_point()
                solver.warm_start(x=z0, y=y0)
            res = solver.solve(raise_error=False)
            status, n_iter = res.info.status_val, int(res.info.iter)
            self.last_status = str(res.info.status)
            z = np.full(qp.q.size, np.nan) if res.x is None else np.asarray(res.x, dtype=float)
            y = np.full(qp.l.size, np.nan) if res.y is None else np.asarray(res.y, dtype=float)
        except Exception as exc:  # noqa: BLE001 - the policy is to never raise here
            return self._fallback(f"exception: {exc!r}")
        self.last_iter = n_iter
        self.total_iter += n_iter
        accepted = status == _SOLVED or (self.accept_inaccurate and status == _INACCURATE)
        z_ok = z.shape == qp.q.shape and bool(np.isfinite(z).all())
        y_ok = y.shape == qp.l.shape and bool(np.isfinite(y).all())
        refined = None
        refiner = self._refiner
        if refiner is not None and z_ok and y_ok:
            try:
                refined = refiner.refine(self._qv, self._lv, self._uv, z, y)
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
            self.n_unrefined += int(refiner is not None)
        self.n_inaccurate += int(accepted and status == _INACCURATE)
        self.n_osqp += 1
        self._z = z
        self._y = y if y_ok else None
        self._z_from_plan = False
        self._plan = z[: qp.n_u].reshape(self.horizon, self.nu)
        self._plan_age = 0
        self.last_fallback = False
        lo, hi = self._first_move_box()
        return np.minimum(np.maximum(self._plan[0], lo), hi)

    def _fallback(self, reason: str) -> np.ndarray:
        """Safe input: next input of the last plan, else the previous input, else zero (clamped)."""
        self.n_fallbacks += 1
        self.last_fallback = True
        self.last_status = reason
        self._plan_age += 1
        if self._plan is not None and self._plan_age < self.horizon:
            u = self._plan[self._plan_age]
        elif self._has_u_prev:
            u = self._vu
        else:
            u = np.zeros(self.nu)
        if self.warm_start is WarmStart.SHIFT and (
            self._z_from_plan or (self._z is not None and self._y is not None)
        ):
            self._z, self._y = self._start_point()  # keep the shifted start in step with time
            self._z_from_plan = False
        lo, hi = self._first_move_box()
        return np.minimum(np.maximum(u, lo), hi)


def _rebuild(spec: dict[str, Any]) -> MPC:
    """Unpickling helper (OSQP workspaces cannot be pickled; the controller is rebuilt)."""
    spec = dict(spec)
    return MPC(
        spec.pop("A"), spec.pop("B"), spec.pop("q"), spec.pop("r"), spec.pop("horizon"), **spec
    )
