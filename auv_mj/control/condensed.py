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
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

__all__ = ["CondensedQP", "RowBlock", "build_condensed_qp"]


@dataclass(frozen=True)
class RowBlock:
    """A block of rows (or of variables) laid out as ``steps`` consecutive groups of ``width``."""

    first: int
    steps: int
    width: int


@dataclass(frozen=True)
class _SoftRows:
    """Rows of one side of the soft state bounds: rhs = bound - F_rows x_k."""

    rows: slice
    f_rows: np.ndarray
    bound: np.ndarray
    upper: bool


@dataclass
class CondensedQP:
    """Matrices and per-step vector updates of the condensed MPC QP (see the module docstring).

    ``P`` (dense, symmetric) and ``C`` (dense) are fixed; :meth:`vectors` fills ``q``, ``l``, ``u``
    in place for a measured state and reference.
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
    hess = gtq @ G + np.diag(np.tile(r_diag, n))
    hess = 0.5 * (hess + hess.T)

    lo = np.isfinite(x_min) if x_min is not None else np.zeros(nx, bool)
    hi = np.isfinite(x_max) if x_max is not None else np.zeros(nx, bool)
    comps = np.flatnonzero(lo | hi)
    ns = comps.size
    n_u, n_s = n * nu, n * ns
    nz = n_u + n_s

    P = np.zeros((nz, nz))
    P[:n_u, :n_u] = 2.0 * hess
    P[n_u:, n_u:] = 2.0 * soft_weight_quad * np.eye(n_s)
    q = np.zeros(nz)
    q[n_u:] = soft_weight

    mats: list[np.ndarray] = []
    lows: list[np.ndarray] = []
    ups: list[np.ndarray] = []
    blocks: list[RowBlock] = []

    def add(mat: np.ndarray, low: np.ndarray, up: np.ndarray, steps: int, width: int) -> slice:
        first = sum(m.shape[0] for m in mats)
        mats.append(mat)
        lows.append(low)
        ups.append(up)
        blocks.append(RowBlock(first, steps, width))
        return slice(first, first + mat.shape[0])

    eye_u = np.eye(n_u, nz)
    add(eye_u, np.tile(u_min, n), np.tile(u_max, n), n, nu)
    if du_max is not None and n > 1:
        add(eye_u[nu:] - eye_u[:-nu], np.tile(-du_max, n - 1), np.tile(du_max, n - 1), n - 1, nu)

    soft: list[_SoftRows] = []
    for upper, mask, bound in ((True, hi, x_max), (False, lo, x_min)):
        sel = np.flatnonzero(mask)
        if sel.size == 0 or bound is None:
            continue
        pos = np.searchsorted(comps, sel)  # slack index of each selected component
        srow = (np.arange(n)[:, None] * ns + pos[None, :]).ravel()
        xrow = (np.arange(n)[:, None] * nx + sel[None, :]).ravel()
        mat = np.zeros((xrow.size, nz))
        mat[:, :n_u] = G[xrow]
        mat[np.arange(xrow.size), n_u + srow] = -1.0 if upper else 1.0
        inf = np.full(xrow.size, np.inf)
        rows = add(mat, -inf, inf, n, sel.size)
        soft.append(_SoftRows(rows, F[xrow].copy(), np.tile(bound[sel], n), upper))
    if ns:
        slack = np.zeros((n_s, nz))
        slack[:, n_u:] = np.eye(n_s)
        add(slack, np.zeros(n_s), np.full(n_s, np.inf), n, ns)

    var_blocks = [RowBlock(0, n, nu)] + ([RowBlock(n_u, n, ns)] if ns else [])
    return CondensedQP(
        P=P,
        C=np.vstack(mats),
        q=q,
        l=np.concatenate(lows),
        u=np.concatenate(ups),
        n_u=n_u,
        n_s=n_s,
        var_blocks=var_blocks,
        row_blocks=blocks,
        lin_x=2.0 * (gtq @ F),
        lin_ref=2.0 * gtq,
        soft=soft,
        nu=nu,
        bounds_vary=du_max is not None or bool(soft),
    )
