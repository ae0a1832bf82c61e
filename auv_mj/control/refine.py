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
``P^-1`` and ``P^-1 C^T`` are computed once (or ``P^-1`` is given by the caller, who may already have
factorised P), and the Cholesky factor of each active set's Schur complement ``C_a P^-1 C_a^T`` is
cached (closed loops revisit the same few active sets), so a refinement costs a few matrix-vector
products and triangular solves.
"""

from __future__ import annotations

import numpy as np
import scipy.linalg as sla
from scipy.linalg.lapack import dpotrf as _potrf
from scipy.linalg.lapack import dpotrs as _potrs
from scipy.optimize import nnls

__all__ = ["ActiveSetRefiner"]

_amax = np.maximum.reduce  # ndarray.max without its Python wrapper


class ActiveSetRefiner:
    """Refines solutions of QPs sharing P and C (only q, l, u change between solves).

    Parameters
    ----------
    P:
        Dense symmetric positive-definite Hessian (n, n).
    C:
        Dense constraint matrix (m, n).
    p_inv:
        ``P^-1`` if the caller has it (else it is computed by a Cholesky factorisation).
    max_corrections:
        How many times a failed check may correct the active set (drop wrongly signed, add
        violated constraints) before giving up.
    rtol:
        Relative tolerance of the feasibility and sign checks.
    cache_size:
        How many active sets keep their Schur-complement inverse (oldest dropped first).
    """

    #: Active sets whose Schur complement is not positive definite or has a condition number
    #: estimate (squared ratio of its Cholesky factor's extreme diagonal entries) above this are
    #: treated as degenerate (least squares / non-negative least squares).
    DEGENERATE_COND = 1e10

    def __init__(
        self,
        P: np.ndarray,
        C: np.ndarray,
        *,
        p_inv: np.ndarray | None = None,
        max_corrections: int = 5,
        rtol: float = 1e-9,
        cache_size: int = 64,
    ) -> None:
        if p_inv is None:
            factor = sla.cho_factor(P, lower=True)
            p_inv = sla.cho_solve(factor, np.eye(P.shape[0]))
            p_inv = 0.5 * (p_inv + p_inv.T)
        self._p_inv = p_inv
        self._P = P
        self._C = C
        self._p_inv_ct = p_inv @ C.T  # (n, m); C_a P^-1 C_a^T is formed once per active set
        self.max_corrections = int(max_corrections)
        self.rtol = float(rtol)
        self.cache_size = int(cache_size)
        self._cache: dict[bytes, tuple[np.ndarray, np.ndarray] | None] = {}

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

    def _factor(self, act: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray] | None:
        """``(P^-1 C_a^T, C_a, L)`` of the active rows ``act``, with ``L`` the Cholesky factor
        of the Schur complement ``S = C_a P^-1 C_a^T`` (cached per active set), or None if the
        rows are degenerate (S not numerically positive definite)."""
        key = act.tobytes()
        try:
            return self._cache[key]
        except KeyError:
            pass
        pct = self._p_inv_ct[:, act]
        c_act = self._C[act]
        factor, info = _potrf(c_act @ pct, lower=1)
        entry = None
        if info == 0:
            diag = np.diagonal(factor)
            low = diag.min()
            if low > 0.0 and (diag.max() / low) ** 2 < self.DEGENERATE_COND:
                entry = (pct, c_act, factor)
        if len(self._cache) >= self.cache_size:
            self._cache.pop(next(iter(self._cache)))
        self._cache[key] = entry
        return entry

    @property
    def p_inv(self) -> np.ndarray:
        """``P^-1`` (read-only use)."""
        return self._p_inv

    @property
    def p_inv_ct(self) -> np.ndarray:
        """``P^-1 C^T`` (read-only use)."""
        return self._p_inv_ct

    @property
    def C(self) -> np.ndarray:
        """The constraint matrix (read-only use)."""
        return self._C

    def refine(
        self,
        q: np.ndarray,
        low: np.ndarray,
        up: np.ndarray,
        z: np.ndarray,
        y: np.ndarray,
        z_free: np.ndarray | None = None,
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """Return the certified solution ``(z, y)`` near the guess, or None if none was certified.

        ``z_free = -P^-1 q`` (the unconstrained minimiser) may be passed if the caller has it.
        Bounds may be infinite or clamped to a large finite value (OSQP's 1e30).
        """
        C = self._C
        z_free = -(self._p_inv @ q) if z_free is None else np.array(z_free, dtype=float)
        guess = C @ z
        guess += y
        lower = guess < low  # the rule OSQP's polishing uses: C z - l < -y
        upper = guess > up  # u - C z < y
        tol_d = self.rtol * (1.0 + _amax(np.abs(q), initial=0.0))
        for _ in range(self.max_corrections + 1):
            act = np.nonzero(lower | upper)[0]
            is_lower = lower[act]
            if act.size:
                b = np.where(lower, low, up)[act]  # the active bound of each active row
                entry = self._factor(act)
                if entry is not None:
                    pct, c_act, factor = entry
                    nu = _potrs(factor, c_act @ z_free - b, lower=1)[0]
                else:
                    pct, c_act = self._p_inv_ct[:, act], C[act]
                    nu = self._solve(c_act @ pct, c_act @ z_free - b)
                z_new = z_free - pct @ nu
                if not z_new.dot(z_new) < np.inf:  # non-finite (no warning on inf or NaN)
                    return None
            else:
                nu = np.zeros(0)
                z_new = z_free
            cz = C @ z_new
            tol_p = self.rtol * (1.0 + _amax(np.abs(cz), initial=0.0))  # relative to |C z|
            viol_low = cz < low - tol_p
            viol_up = cz > up + tol_p
            if np.count_nonzero(viol_low) or np.count_nonzero(viol_up):
                lower |= viol_low
                upper |= viol_up
                continue
            # > 0: wrong sign (y <= 0 on a lower bound, >= 0 on an upper one; any on l = u)
            wrong = np.where(is_lower, nu, 0.0) - np.where(upper[act], nu, 0.0)
            if _amax(wrong, initial=0.0) <= tol_d:
                y_new = np.zeros(y.size)
                y_new[act] = nu
                return z_new, y_new
            # Degenerate active sets (more active rows than free directions) have many
            # multiplier vectors; look for a correctly signed one before dropping a constraint.
            signed = self._signed_multipliers(act, is_lower, z_new, q, tol_d)
            if signed is not None:
                y_new = np.zeros(y.size)
                y_new[act] = signed
                return z_new, y_new
            worst = int(act[np.argmax(wrong)])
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
