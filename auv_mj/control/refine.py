"""Exact active-set refinement of an approximate QP solution (replaces OSQP's own polishing).

For the strictly convex QP ``min 1/2 z^T P z + q^T z  s.t.  l <= C z <= u`` (P positive definite),
given an approximate primal-dual pair (z, y) from OSQP (``y < 0`` on an active lower bound, ``y > 0``
on an active upper bound), :class:`ActiveSetRefiner` guesses the active set, solves the equality-
constrained QP on it exactly and accepts the result only if it is a KKT point: primal feasible and
with correctly signed multipliers. For a convex QP that is a certificate of optimality, so an accepted
result is the solution to rounding error, whatever OSQP's tolerances were.

Why not OSQP's ``polishing``: OSQP 1.1 prints "Polishing not needed ..." on the C-level stdout on
every solve with no active constraint, even with ``verbose=False``; silencing it needs a process-wide
file-descriptor redirect, which is neither cheap nor thread-safe. The refinement here is also cheap:
``P^-1`` and ``P^-1 C^T`` are computed once, so a refinement costs a few matrix-vector products plus
a solve of the size of the active set.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.optimize import nnls

__all__ = ["ActiveSetRefiner"]


class ActiveSetRefiner:
    """Refines solutions of QPs sharing P and C (only q, l, u change between solves).

    Parameters
    ----------
    P:
        Dense symmetric positive-definite Hessian (n, n).
    C:
        Dense constraint matrix (m, n).
    max_corrections:
        How many times a failed check may correct the active set (drop wrongly signed, add
        violated constraints) before giving up.
    rtol:
        Relative tolerance of the feasibility and sign checks.
    """

    def __init__(
        self, P: np.ndarray, C: np.ndarray, *, max_corrections: int = 5, rtol: float = 1e-9
    ) -> None:
        factor = sla.cho_factor(P, lower=True)
        p_inv = sla.cho_solve(factor, np.eye(P.shape[0]))
        self._p_inv = 0.5 * (p_inv + p_inv.T)
        self._P = P
        self._C = C
        self._p_inv_ct = self._p_inv @ C.T  # (n, m); C P^-1 C^T is formed per active set
        self.max_corrections = int(max_corrections)
        self.rtol = float(rtol)

    @staticmethod
    def _solve(schur: np.ndarray, rhs: np.ndarray) -> np.ndarray:
        """Multipliers of the active set; least squares (minimum norm) if it is degenerate."""
        try:
            nu = np.linalg.solve(schur, rhs)
            if np.allclose(schur @ nu, rhs, rtol=1e-10, atol=1e-12):
                return nu
        except np.linalg.LinAlgError:
            pass
        return np.linalg.lstsq(schur, rhs, rcond=None)[0]

    def refine(
        self,
        q: np.ndarray,
        low: np.ndarray,
        up: np.ndarray,
        z: np.ndarray,
        y: np.ndarray,
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Return the certified solution ``(z, y)`` near the guess, or None if none was certified."""
        C = self._C
        z_free = -(self._p_inv @ q)  # unconstrained minimiser
        cz = C @ z
        lower = cz - low < -y  # the rule OSQP's polishing uses
        upper = up - cz < y
        finite = np.concatenate([low[np.isfinite(low)], up[np.isfinite(up)]])
        tol_p = self.rtol * (1.0 + (np.abs(finite).max() if finite.size else 0.0))
        tol_d = self.rtol * (1.0 + np.abs(q).max())
        for _ in range(self.max_corrections + 1):
            act = np.flatnonzero(lower | upper)
            y_new = np.zeros_like(y)
            if act.size:
                b = np.where(lower[act], low[act], up[act])
                schur = C[act] @ self._p_inv_ct[:, act]
                nu = self._solve(schur, C[act] @ z_free - b)
                z_new = z_free - self._p_inv_ct[:, act] @ nu
                y_new[act] = nu
            else:
                z_new = z_free
            if not np.isfinite(z_new).all():
                return None
            cz = C @ z_new
            viol_low = low - cz > tol_p
            viol_up = cz - up > tol_p
            if viol_low.any() or viol_up.any():
                lower |= viol_low
                upper |= viol_up
                continue
            wrong = np.where(lower, y_new, 0.0) - np.where(upper, y_new, 0.0)  # > 0: wrong sign
            if wrong.max(initial=0.0) <= tol_d:
                return z_new, y_new
            # Degenerate active sets (more active rows than free directions) have many
            # multiplier vectors; look for a correctly signed one before dropping a constraint.
            signed = self._signed_multipliers(act, lower[act], z_new, q, tol_d)
            if signed is not None:
                y_new[:] = 0.0
                y_new[act] = signed
                return z_new, y_new
            worst = int(np.argmax(wrong))
            lower[worst] = upper[worst] = False
        return None

    def _signed_multipliers(
        self, act: np.ndarray, is_lower: np.ndarray, z: np.ndarray, q: np.ndarray, tol: float
    ) -> np.ndarray | None:
        """Multipliers of the active rows with the right signs (<= 0 lower, >= 0 upper) that
        satisfy stationarity ``P z + q + C_a^T y_a = 0``, by non-negative least squares."""
        sign = np.where(is_lower, -1.0, 1.0)
        grad = self._P @ z + q
        w, residual = nnls(self._C[act].T * sign, -grad)
        if residual > tol * (1.0 + np.abs(grad).max()):
            return None
        return sign * w
