"""The condensed MPC quadratic program: fixed matrices, per-step vectors.

Decision vector ``z = [U; S]``: the Np*nu planned inputs ``U = [u_k; ...; u_{k+Np-1}]`` and, with
state bounds, one slack per predicted step j = 1..Np and bounded state component,
``S = [s_1; ...; s_Np]``. With ``X = F x_k + G U`` (:mod:`auv_mj.control.prediction`) the MPC cost is

    J = (X - Xref)^T Qbar (X - Xref) + U^T Rbar U + rho1 1^T S + rho2 S^T S
      = 1/2 z^T P z + q^T z + const,
    P = blkdiag(2 (G^T Qbar G + Rbar), 2 rho2 I),  q = [2 G^T Qbar (F x_k - Xref); rho1 1],

i.e. OSQP's objective equals J minus a constant (J itself, not a scaled copy). Constraint rows
``l <= C z <= u``, in blocks laid out per predicted step:

1. input bounds ``u_min <= u_{k+j} <= u_max``; the first nu rows also carry the rate bound of the
   first move, ``|u_k - u_{k-1}| <= du_max``, as the intersection of both boxes;
2. rate bounds ``-du_max <= u_{k+j} - u_{k+j-1} <= du_max``, j = 1..Np-1 (optional);
3. soft upper bounds ``G_c U - S <= x_max - F_c x_k`` (rows of bounded components only);
4. soft lower bounds ``G_c U + S >= x_min - F_c x_k``;
5. ``S >= 0``.

Only q, the first-move box and the soft-bound right-hand sides change from step to step.

Per-step maps. The controller keeps one vector ``v = [x_k; u_{k-1}; Xref]`` (nx + nu + Np*nx) and
everything a step needs is an affine function of it, precomputed here:

* ``data @ v + data_offset`` gives q's input block and the soft-bound right-hand sides (OSQP path);
* :func:`build_shortcut`: ``check @ v`` gives the *unconstrained* minimiser ``U* = -(P_UU)^-1 q_U``
  (first Np*nu rows) followed by every constraint of the QP evaluated at ``(U*, S = 0)`` as one-sided
  rows ``row <= bound``. If all rows hold, ``(U*, 0)`` is the QP's solution (see that function).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import scipy.linalg as sla

__all__ = [
    "CondensedQP", "RowBlock", "Shortcut", "build_condensed_qp", "build_shortcut", "spd_inverse",
]  # fmt: skip


@dataclass(frozen=True)
class RowBlock:
    """A block of rows (or of variables) laid out as ``steps`` consecutive groups of ``width``."""

    first: int
    steps: int
    width: int


@dataclass(frozen=True)
class _SoftRows:
    """Rows of one side of the soft state bounds: rhs = bound - F_rows x_k.

    ``data_rows`` are the rows of :attr:`CondensedQP.data` that give the rhs; ``g_rows`` the
    matching rows of G (predicted state = F_rows x_k + g_rows U).
    """

    rows: slice
    f_rows: np.ndarray
    g_rows: np.ndarray
    bound: np.ndarray
    upper: bool
    data_rows: slice


@dataclass
class CondensedQP:
    """Matrices and per-step vector updates of the condensed MPC QP (see the module docstring).

    ``P`` (dense, symmetric) and ``C`` (dense) are fixed; :meth:`vectors` fills ``q``, ``l``, ``u``
    in place for a measured state and reference. ``data`` (rows, nx + nu + Np*nx) and
    ``data_offset`` map ``v = [x_k; u_{k-1}; Xref]`` to q's input block (first ``n_u`` rows) and
    the soft-bound right-hand sides (``soft[i].data_rows``).
    """

    P: np.ndarray
    C: np.ndarray
    q: np.ndarray
    l: np.ndarray  # OSQP's names: l <= C z <= u
    u: np.ndarray
    n_u: int
    n_s: int
    var_blocks: list[RowBlock]
    row_blocks: list[RowBlock]
    lin_x: np.ndarray
    lin_ref: np.ndarray
    soft: list[_SoftRows]
    nu: int
    bounds_vary: bool  # l, u depend on x_k (soft bounds) or on u_{k-1} (rate bounds)
    nx: int
    horizon: int
    data: np.ndarray
    data_offset: np.ndarray

    @property
    def n_v(self) -> int:
        """Length of ``v = [x_k; u_{k-1}; Xref]``."""
        return self.nx + self.nu + self.horizon * self.nx

    def vectors(
        self, x: np.ndarray, ref: np.ndarray, first_low: np.ndarray, first_up: np.ndarray
    ) -> None:
        """Update q, l, u in place for state ``x`` (nx,), flattened reference ``ref`` (Np*nx,)
        and the box ``[first_low, first_up]`` (nu,) of the first move."""
        self.q[: self.n_u] = self.lin_x @ x - self.lin_ref @ ref
        self.l[: self.nu] = first_low
        self.u[: self.nu] = first_up
        for side in self.soft:
            rhs = side.bound - side.f_rows @ x
            if side.upper:
                self.u[side.rows] = rhs
            else:
                self.l[side.rows] = rhs


def build_condensed_qp(
    F: np.ndarray,
    G: np.ndarray,
    q_diag: np.ndarray,
    r_diag: np.ndarray,
    u_min: np.ndarray,
    u_max: np.ndarray,
    du_max: np.ndarray | None,
    x_min: np.ndarray | None,
    x_max: np.ndarray | None,
    soft_weight: float,
    soft_weight_quad: float,
) -> CondensedQP:
    """Assemble the condensed QP for prediction matrices ``F`` (Np*nx, nx), ``G`` (Np*nx, Np*nu)."""
    nx = F.shape[1]
    nu = r_diag.size
    n = G.shape[1] // nu
    gtq = G.T * np.tile(q_diag, n)  # (n*nu, n*nx)
    hess = gtq @ G
    hess = 0.5 * (hess + hess.T)
    hess.flat[:: hess.shape[0] + 1] += np.tile(r_diag, n)

    lo = np.isfinite(x_min) if x_min is not None else np.zeros(nx, bool)
    hi = np.isfinite(x_max) if x_max is not None else np.zeros(nx, bool)
    comps = np.flatnonzero(lo | hi)
    ns = comps.size
    n_u, n_s = n * nu, n * ns
    nz = n_u + n_s
    nv = nx + nu + n * nx

    P = np.zeros((nz, nz))
    P[:n_u, :n_u] = 2.0 * hess
    if n_s:
        P.flat[n_u * (nz + 1) :: nz + 1] = 2.0 * soft_weight_quad
    q = np.zeros(nz)
    q[n_u:] = soft_weight
    lin_x = 2.0 * (gtq @ F)
    lin_ref = 2.0 * gtq

    # rows: input box, rate differences, soft upper, soft lower, slack >= 0
    n_rate = (n - 1) * nu if du_max is not None and n > 1 else 0
    sides = [
        (True, np.flatnonzero(hi), x_max),
        (False, np.flatnonzero(lo), x_min),
    ]
    sides = [(up, sel, bnd) for up, sel, bnd in sides if sel.size and bnd is not None]
    m = n_u + n_rate + sum(n * sel.size for _, sel, _ in sides) + n_s
    C = np.zeros((m, nz))
    low = np.empty(m)
    upp = np.empty(m)
    blocks: list[RowBlock] = []
    C[:n_u, :n_u] = np.eye(n_u)
    low[:n_u] = np.tile(u_min, n)
    upp[:n_u] = np.tile(u_max, n)
    blocks.append(RowBlock(0, n, nu))
    row = n_u
    if n_rate:
        idx = np.arange(n_rate)
        C[row + idx, idx + nu] = 1.0
        C[row + idx, idx] = -1.0
        low[row : row + n_rate] = np.tile(-du_max, n - 1)
        upp[row : row + n_rate] = np.tile(du_max, n - 1)
        blocks.append(RowBlock(row, n - 1, nu))
        row += n_rate

    n_data = n_u + sum(n * sel.size for _, sel, _ in sides)
    data = np.zeros((n_data, nv))
    data[:n_u, :nx] = lin_x
    data[:n_u, nx + nu :] = -lin_ref
    offset = np.zeros(n_data)
    drow = n_u
    soft: list[_SoftRows] = []
    for upper, sel, bound in sides:
        pos = np.searchsorted(comps, sel)  # slack index of each selected component
        srow = (np.arange(n)[:, None] * ns + pos[None, :]).ravel()
        xrow = (np.arange(n)[:, None] * nx + sel[None, :]).ravel()
        k = xrow.size
        g_rows = G[xrow]
        C[row : row + k, :n_u] = g_rows
        C[row + np.arange(k), n_u + srow] = -1.0 if upper else 1.0
        low[row : row + k] = -np.inf
        upp[row : row + k] = np.inf
        blocks.append(RowBlock(row, n, sel.size))
        f_rows = F[xrow]
        btile = np.tile(bound[sel], n)
        data[drow : drow + k, :nx] = -f_rows
        offset[drow : drow + k] = btile
        soft.append(
            _SoftRows(slice(row, row + k), f_rows, g_rows, btile, upper, slice(drow, drow + k))
        )
        row += k
        drow += k
    if ns:
        C[row + np.arange(n_s), n_u + np.arange(n_s)] = 1.0
        low[row:] = 0.0
        upp[row:] = np.inf
        blocks.append(RowBlock(row, n, ns))

    var_blocks = [RowBlock(0, n, nu)] + ([RowBlock(n_u, n, ns)] if ns else [])
    return CondensedQP(
        P=P,
        C=C,
        q=q,
        l=low,
        u=upp,
        n_u=n_u,
        n_s=n_s,
        var_blocks=var_blocks,
        row_blocks=blocks,
        lin_x=lin_x,
        lin_ref=lin_ref,
        soft=soft,
        nu=nu,
        bounds_vary=du_max is not None or bool(soft),
        nx=nx,
        horizon=n,
        data=data,
        data_offset=offset,
    )


@dataclass(frozen=True)
class Shortcut:
    """The unconstrained minimiser and the constraint checks as one matrix on ``v``.

    ``check @ v`` (rows, n_v): the first ``n_u`` rows are ``U* = -(P_UU)^-1 q_U`` (the plan), and
    every row must satisfy ``(check @ v)[i] <= bound[i]`` for ``(U*, S = 0)`` to be feasible.
    ``bound_free`` is ``bound`` with the first-move rate rows disabled (no previous input known).
    The caller must make sure ``v`` is finite (a NaN fails every row, but an infinity may not).
    """

    check: np.ndarray
    bound: np.ndarray
    bound_free: np.ndarray
    n_u: int


def build_shortcut(
    qp: CondensedQP,
    h_inv: np.ndarray,
    u_min: np.ndarray,
    u_max: np.ndarray,
    du_max: np.ndarray | None,
) -> Shortcut:
    """Rows of the exact unconstrained shortcut, for ``h_inv = (P_UU)^-1`` (n_u, n_u).

    Why it is exact: at ``z = (U*, 0)`` with multipliers ``y = 0`` on every row except ``S >= 0``,
    where ``y = -rho1 <= 0``, stationarity holds (``P_UU U* + q_U = 0`` and ``rho1 + y_S = 0``) and
    the multipliers have the signs of an active lower bound; if ``(U*, 0)`` is also feasible (all
    rows here hold) it is a KKT point of the convex QP, hence its unique solution (P > 0).
    """
    nx, nu, n, n_u = qp.nx, qp.nu, qp.horizon, qp.n_u
    K = -(h_inv @ qp.data[:n_u])  # (n_u, n_v): U* = K v
    mats = [K]
    bounds = [np.tile(u_max, n)]
    free_rows: list[np.ndarray] = []  # row offsets of the first-move rate rows
    count = n_u

    def add(mat: np.ndarray, bnd: np.ndarray, first_move: bool = False) -> None:
        nonlocal count
        keep = np.isfinite(bnd)
        if not keep.any():
            return
        mats.append(mat[keep])
        bounds.append(bnd[keep])
        if first_move:
            free_rows.append(np.arange(count, count + int(keep.sum())))
        count += int(keep.sum())

    low = -np.tile(u_min, n)
    add(-K, low)
    if du_max is not None:
        if n > 1:
            diff = K[nu:] - K[:-nu]
            du = np.tile(du_max, n - 1)
            add(diff, du)
            add(-diff, du)
        first = K[:nu].copy()
        first[:, nx : nx + nu] -= np.eye(nu)  # u_k - u_{k-1}
        add(first, du_max, True)
        add(-first, du_max, True)
    for side in qp.soft:
        pred = side.g_rows @ K
        pred[:, :nx] += side.f_rows  # predicted bounded states = F_c x + G_c U*
        if side.upper:
            add(pred, side.bound)
        else:
            add(-pred, -side.bound)
    check = np.ascontiguousarray(np.vstack(mats))
    bound = np.concatenate(bounds)
    bound_free = bound.copy()
    for rows in free_rows:
        bound_free[rows] = np.inf
    return Shortcut(check=check, bound=bound, bound_free=bound_free, n_u=n_u)


def spd_inverse(mat: np.ndarray) -> np.ndarray | None:
    """Inverse of a symmetric positive-definite matrix by Cholesky, or None if it is not one
    (``(P_UU)^-1``, shared by the shortcut and the refiner)."""
    try:
        factor = sla.cho_factor(mat, lower=True, check_finite=False)
    except np.linalg.LinAlgError:
        return None
    inv = sla.cho_solve(factor, np.eye(mat.shape[0]), check_finite=False)
    inv = 0.5 * (inv + inv.T)
    return inv if np.isfinite(inv).all() else None
