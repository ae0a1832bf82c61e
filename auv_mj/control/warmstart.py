"""Warm starts of the MPC: how OSQP is started, and the certified active-set warm path.

* :class:`WarmStart`: OSQP's start point (the previous solution as it is, shifted one step ahead,
  or zero).
* :class:`ActiveSetWarm`: before OSQP is called, the active set of the previous step's certified
  solution, shifted one step along the horizon, and the same set as it is, are tried as the
  active set of the new QP. The equality-constrained QP on a guessed set is solved in closed form
  and its solution is used only if it passes the KKT certificate of
  :class:`auv_mj.control.refine.ActiveSetRefiner` (same quantities, same tolerances): then it is
  the unique minimiser of the strictly convex QP. Otherwise the caller solves the step with OSQP.

Representation. With ``C2 = [C; -C]`` and ``lb2 = [l; -u]`` every constraint is one-sided,
``C2 z >= lb2``, and an active set is a sorted set ``J`` of those 2m rows (row i < m: lower bound
of row i; m + i: its upper bound). On ``J`` the minimiser is ``z = z_free + P^-1 C2_J' lam`` with
``lam = S^-1 (lb2_J - C2_J z_free)``, ``S = C2_J P^-1 C2_J'``, ``z_free = -P^-1 q``. It is a KKT
point of the QP iff ``lam >= 0`` (OSQP's multiplier is ``y_i = -lam`` on a lower and ``+lam`` on
an upper bound) and ``C2 z >= lb2``; and ``C2_J z = lb2_J`` (complementarity, exact by
construction up to the conditioning of S) is checked too. Tolerances as in the refiner:
``rtol (1 + max |q|)`` for the multipliers and ``rtol (1 + max |C z|)`` for the constraints.
Per active set (:class:`_Pattern`, 64 cached per controller: closed loops revisit a few) ``S^-1``
(Cholesky factor of the rows and columns of the precomputed ``C P^-1 C'``, with the refiner's
``P^-1``), ``S^-1 C2_J`` and ``P^-1 C2_J'`` are kept, built on the set's first attempt (about
15 us), so an attempt is a handful of small matrix-vector products (about 7 us). Degenerate sets
(a Schur complement that is not numerically positive definite or worse conditioned than the
refiner's threshold: dependent rows, e.g. both bounds of one row) are never accepted here; OSQP
and the refinement (with its least-squares handling of degenerate sets) solve those steps. The
certificate here is therefore the refinement's, plus the complementarity check, minus its
degenerate-set branches: never weaker.
"""

from __future__ import annotations

import enum

import numpy as np
from scipy.linalg.lapack import dpotrf as _potrf
from scipy.linalg.lapack import dpotrs as _potrs

from auv_mj.control.condensed import RowBlock
from auv_mj.control.refine import ActiveSetRefiner

__all__ = ["ActiveSetWarm", "WarmStart", "shift_blocks"]

_amax = np.maximum.reduce
_amin = np.minimum.reduce
_INF = float("inf")
#: After this many consecutive steps without a certified candidate, the warm path backs off:
#: it is not tried on the next 1, 2, 4, ... (at most BACKOFF_MAX) steps that reach it.
BACKOFF_AFTER = 2
BACKOFF_MAX = 8


class WarmStart(enum.Enum):
    """How each OSQP solve is started."""

    #: From the previous solution (primal and dual) as it is. Measured best (docs/mpc.md).
    PREVIOUS = "previous"
    #: From the previous solution shifted one step ahead (last step repeated).
    SHIFT = "shift"
    #: From zero every time (OSQP's warm_starting off).
    COLD = "cold"


def shift_blocks(v: np.ndarray, blocks: list[RowBlock]) -> np.ndarray:
    """Copy of ``v`` with each per-step block moved one step ahead (the last step repeated)."""
    out = v.copy()
    for b in blocks:
        if b.steps > 1:
            seg = v[b.first : b.first + b.steps * b.width]
            out[b.first : b.first + (b.steps - 1) * b.width] = seg[b.width :]
    return out


class _Pattern:
    """One active set ``J`` (sorted one-sided rows) and what solving on it needs (the matrices
    are built on the first attempt)."""

    __slots__ = ("J", "degenerate", "key", "pct", "rows", "shifted", "w", "wc", "ysign")

    def __init__(self, J: np.ndarray, key: bytes) -> None:
        self.J = J
        self.key = key
        self.shifted: bytes | None = None  # key of the set moved one step ahead (lazy)
        self.w: np.ndarray | None = None  # None: not built yet, or degenerate
        self.wc: np.ndarray | None = None
        self.pct: np.ndarray | None = None
        self.rows: np.ndarray | None = None  # row of C of each element of J
        self.ysign: np.ndarray | None = None  # OSQP's multiplier = ysign * lam
        self.degenerate = False


class ActiveSetWarm:
    """The previous step's active set, and the certified solve of the QP on it (see the module
    docstring). The QP is ``min 1/2 z'Pz + q'z  s.t.  l <= C z <= u`` of ``refiner`` with its
    constraint rows laid out per predicted step as ``row_blocks``.

    :meth:`solve` tries the candidates, :meth:`remember` records the active set of a solution
    certified elsewhere (OSQP + refinement), :meth:`clear` forgets it (after a shortcut step,
    which has no active input constraint, or a fallback).
    """

    def __init__(
        self, refiner: ActiveSetRefiner, row_blocks: list[RowBlock], cache_size: int = 64
    ) -> None:
        C = refiner.C
        self._m = m = C.shape[0]
        self._blocks = row_blocks
        self._C2 = np.vstack([C, -C])
        self._neg_p_inv = -refiner.p_inv
        pct = refiner.p_inv_ct  # P^-1 C' (n, m)
        self._pct2 = np.hstack([pct, -pct])  # P^-1 C2' (n, 2m)
        self._schur = C @ pct  # C P^-1 C' (m, m); C2_J P^-1 C2_J' = D S[rows, rows] D
        self._degenerate_cond = refiner.DEGENERATE_COND
        self._lb2 = np.empty(2 * m)
        self._rtol = refiner.rtol
        self._cache: dict[bytes, _Pattern] = {}
        self.cache_size = int(cache_size)
        self._pat: _Pattern | None = None
        self._unshifted_first = False
        self._y: np.ndarray | None = None  # multipliers whose active set is the guess (lazy)
        self._fails = 0  # consecutive steps on which no candidate was certified
        self._skip = 0  # steps left without trying (back-off after repeated failures)

    @property
    def ready(self) -> bool:
        """Whether a previous active set is known."""
        return self._pat is not None or self._y is not None

    def clear(self) -> None:
        """Forget the previous active set (the failure history is kept)."""
        self._pat = self._y = None
        self._unshifted_first = False

    def reset(self) -> None:
        """Forget everything (a new episode)."""
        self.clear()
        self._fails = self._skip = 0

    def remember(self, y: np.ndarray) -> None:
        """Record the active set of a certified solution from its multipliers ``y`` (m,), not
        modified afterwards: ``y < 0`` active at the lower bound, ``y > 0`` at the upper one (a
        row with a zero multiplier can be dropped without changing the solution). The set is
        read off ``y`` only when a later step tries it."""
        self._pat = None
        self._y = y
        self._unshifted_first = False

    def solve(
        self, q: np.ndarray, low: np.ndarray, up: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """The certified solution ``(z, y)`` on the first candidate that passes, else None.
        Bounds may be clamped to OSQP's infinity (1e30); q, l, u must be finite.

        Candidates, in order: the previous set shifted one step and the previous set as it is
        (if different), the kind certified last time first (the shifted one after an OSQP step).
        Which one is right depends on the motion: when a saturation ends at a fixed time (a step
        response), the shifted set; when it persists at the start of the horizon (a reference
        the vehicle cannot follow), the previous set as it is.
        """
        if self._skip:
            self._skip -= 1
            return None
        prev = self._previous()
        if prev is None:
            return None
        m, lb2 = self._m, self._lb2
        lb2[:m] = low
        np.negative(up, out=lb2[m:])
        z_free = self._neg_p_inv @ q
        tol_d = self._rtol * (1.0 + _amax(np.abs(q)))
        first = prev if self._unshifted_first else self._shifted(prev)
        sol = self._attempt(first, z_free, tol_d)
        if sol is None:
            second = self._shifted(prev) if self._unshifted_first else prev
            if second is not first:
                first = second
                sol = self._attempt(first, z_free, tol_d)
        if sol is None:
            self._fails += 1
            if self._fails >= BACKOFF_AFTER:
                self._skip = min(2 ** (self._fails - BACKOFF_AFTER), BACKOFF_MAX)
            return None
        self._fails = 0
        z, lam = sol
        y = np.zeros(m)
        y[first.rows] = first.ysign * lam
        self._unshifted_first = first is prev
        self._pat = first
        return z, y

    def _attempt(
        self, pat: _Pattern, z_free: np.ndarray, tol_d: float
    ) -> tuple[np.ndarray, np.ndarray] | None:
        """``(z, lam)`` on the set ``pat`` if it is certified, else None."""
        if pat.w is None and (pat.degenerate or not self._prepare(pat)):
            return None
        lb2, J = self._lb2, pat.J
        lam = pat.w @ lb2[J]
        lam -= pat.wc @ z_free
        if not _amin(lam, initial=_INF) >= -tol_d:  # signs (False on NaN)
            return None
        z = pat.pct @ lam
        z += z_free
        cz2 = self._C2 @ z  # [C z; -C z]
        tol_p = self._rtol * (1.0 + _amax(cz2))  # = rtol (1 + max |C z|)
        slack = cz2 - lb2  # >= 0 where feasible, = 0 on J (complementarity)
        if not (_amin(slack) >= -tol_p and _amax(slack[J], initial=0.0) <= tol_p):
            return None
        return z, lam

    def candidates(self) -> list[_Pattern]:
        """The active sets :meth:`solve` would try, in its order (for inspection)."""
        prev = self._previous()
        if prev is None:
            return []
        shifted = self._shifted(prev)
        if shifted is prev:
            return [prev]
        return [prev, shifted] if self._unshifted_first else [shifted, prev]

    # ---------------------------------------------------------------- patterns
    def _previous(self) -> _Pattern | None:
        """The previous step's active set (read off the remembered multipliers if needed)."""
        if self._pat is None and self._y is not None:
            y = self._y
            J = np.concatenate([np.flatnonzero(y < 0.0), np.flatnonzero(y > 0.0) + self._m])
            self._pat = self._pattern(J.astype(np.intp, copy=False))
            self._y = None
        return self._pat

    def _shifted(self, pat: _Pattern) -> _Pattern:
        if pat.shifted is None:
            mask = np.zeros(2 * self._m, dtype=bool)
            mask[pat.J] = True
            m = self._m
            out = np.concatenate(
                [shift_blocks(mask[:m], self._blocks), shift_blocks(mask[m:], self._blocks)]
            )
            shifted = self._pattern(np.flatnonzero(out))
            pat.shifted = shifted.key
            return shifted
        found = self._cache.get(pat.shifted)
        if found is None:  # evicted: rebuild
            pat.shifted = None
            return self._shifted(pat)
        return found

    def _pattern(self, J: np.ndarray) -> _Pattern:
        """The cached pattern of the sorted one-sided rows ``J``."""
        key = J.tobytes()
        pat = self._cache.get(key)
        if pat is None:
            pat = _Pattern(J, key)
            if len(self._cache) >= self.cache_size:
                self._cache.pop(next(iter(self._cache)))
            self._cache[key] = pat
        return pat

    def _prepare(self, pat: _Pattern) -> bool:
        """Build the matrices of ``pat``; False (and marked) if the set is degenerate: a Schur
        complement that is not numerically positive definite or whose condition estimate
        exceeds the refiner's threshold (dependent rows, e.g. both bounds of one row)."""
        J = pat.J
        m = self._m
        rows = J % m
        if J.size == 0:
            n = self._C2.shape[1]
            pat.w, pat.wc, pat.pct = np.zeros((0, 0)), np.zeros((0, n)), np.zeros((n, 0))
            pat.rows, pat.ysign = rows, np.zeros(0)
            return True
        sign = np.where(J >= m, -1.0, 1.0)  # C2_J = diag(sign) C_rows
        factor, info = _potrf(self._schur[rows[:, None], rows] * np.outer(sign, sign), lower=1)
        diag = factor.diagonal()
        low = diag.min()
        if info != 0 or not (low > 0.0 and (diag.max() / low) ** 2 < self._degenerate_cond):
            pat.degenerate = True
            return False
        w = _potrs(factor, np.eye(J.size), lower=1)[0]  # S_J^-1
        pat.w, pat.wc, pat.pct = w, w @ self._C2[J], self._pct2[:, J]
        pat.rows, pat.ysign = rows, -sign
        return True
