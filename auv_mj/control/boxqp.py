"""A compiled, exact solver of small box-constrained QPs, one problem or a whole population per call.

Problem (one per controller)::

    min_U  1/2 U^T H U + g^T U     s.t.  lo <= U <= hi          (H symmetric positive definite)

the condensed MPC QP without rate or state bounds (:mod:`auv_mj.control.condensed`: ``H = P_UU``,
``g = q_U``), at most a few dozen variables. Method: a dense **primal active-set** method on the
bounds (Nocedal & Wright, Numerical Optimization, 2nd ed., algorithm 16.3), started from a guessed
working set (the previous control step's active set shifted one step along the horizon):

1. on the guessed set W (variables fixed at their bounds) the equality-constrained minimiser is
   solved for the free variables (Cholesky of ``H_FF``); variables outside their box are clipped
   and added to W, which gives a feasible start whose working set holds only active bounds;
2. iterate: the minimiser on W; if it is feasible, the multipliers of W are the gradient
   components (``>= 0`` needed at a lower bound, ``<= 0`` at an upper one) and the most wrongly
   signed one leaves W, or the point is optimal; if not, a step to the first blocking bound, which
   joins W. Each iteration decreases the cost, so no working set repeats (finite termination).

**Certificate.** The result is accepted (status :data:`SOLVED`) only if it is a KKT point of the
QP under the tolerances of :class:`auv_mj.control.refine.ActiveSetRefiner`: feasible within
``rtol (1 + max |U|)``, stationary on the free variables and with correctly signed multipliers on
the fixed ones within ``rtol (1 + max |g|)``. For a strictly convex QP that makes it the unique
minimiser to rounding error. Otherwise (iteration limit, a Hessian block not numerically positive
definite, non-finite data) the status is :data:`FAILED` and the caller solves the step another way
(OSQP with the refinement).

Layout of a population (:func:`solve_population`): every problem ``i`` has its own size ``n_i``
and its arrays are stored flat, ``H`` row-major at ``h_off[i]`` (n_i^2 values), the vectors at
``x_off[i]`` (n_i values). The active set is an int8 vector: 0 free, -1 at the lower bound, +1 at
the upper bound (input: the guess; output: the certified set).
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

__all__ = ["FAILED", "SOLVED", "BoxQP", "solve_box_qp", "solve_population"]


@dataclass(frozen=True)
class BoxQP:
    """The condensed MPC QP of a controller without rate or state bounds, as maps of
    ``v = [x_k; u_{k-1}; Xref]`` (plant units): ``H = P_UU`` (n, n), ``g = D v`` (D: (n, n_v)),
    the unconstrained minimiser ``U* = K v`` (K: (n, n_v)) and the box ``lo <= U <= hi`` (n,)."""

    H: np.ndarray
    D: np.ndarray
    K: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

#: Status of a certified solution.
SOLVED = 0
#: Status of a problem the solver could not certify (the caller falls back).
FAILED = 1


@numba.njit(cache=True)
def _free_solve(H, g, lo, hi, state, x, free, chol, rhs) -> bool:
    """Minimiser on the working set ``state``: fixed variables at their bounds, the free ones
    from ``H_FF x_F = -(g_F + H_FW x_W)`` (Cholesky in ``chol``). False if H_FF is not PD."""
    n = g.shape[0]
    nf = 0
    for i in range(n):
        if state[i] < 0:
            x[i] = lo[i]
        elif state[i] > 0:
            x[i] = hi[i]
        else:
            free[nf] = i
            nf += 1
    for a in range(nf):
        i = free[a]
        s = -g[i]
        for j in range(n):
            if state[j] != 0:
                s -= H[i, j] * x[j]
        rhs[a] = s
    # Cholesky H_FF = L L^T (lower triangle of chol)
    for a in range(nf):
        ia = free[a]
        for b in range(a + 1):
            s = H[ia, free[b]]
            for c in range(b):
                s -= chol[a, c] * chol[b, c]
            if a == b:
                if not s > 0.0:
                    return False
                chol[a, a] = np.sqrt(s)
            else:
                chol[a, b] = s / chol[b, b]
    for a in range(nf):  # L y = rhs
        s = rhs[a]
        for c in range(a):
            s -= chol[a, c] * rhs[c]
        rhs[a] = s / chol[a, a]
    for a in range(nf - 1, -1, -1):  # L^T x = y
        s = rhs[a]
        for c in range(a + 1, nf):
            s -= chol[c, a] * rhs[c]
        rhs[a] = s / chol[a, a]
    for a in range(nf):
        x[free[a]] = rhs[a]
    return True


@numba.njit(cache=True)
def _gradient(H, g, x, grad) -> None:
    n = g.shape[0]
    for i in range(n):
        s = g[i]
        for j in range(n):
            s += H[i, j] * x[j]
        grad[i] = s


@numba.njit(cache=True)
def _certified(H, g, lo, hi, state, x, grad, rtol) -> bool:
    """KKT check of ``(x, state)`` with the refiner's tolerances (see the module docstring)."""
    n = g.shape[0]
    gmax = 0.0
    xmax = 0.0
    for i in range(n):
        gmax = max(gmax, abs(g[i]))
        xmax = max(xmax, abs(x[i]))
    tol_d = rtol * (1.0 + gmax)
    tol_p = rtol * (1.0 + xmax)
    _gradient(H, g, x, grad)
    for i in range(n):
        if not (x[i] >= lo[i] - tol_p and x[i] <= hi[i] + tol_p):  # False on NaN
            return False
        gi = grad[i]
        if state[i] == 0:
            if not abs(gi) <= tol_d:
                return False
        elif state[i] < 0:
            if not gi >= -tol_d:
                return False
        elif not gi <= tol_d:
            return False
    return True


@numba.njit(cache=True)
def solve_box_qp(H, g, lo, hi, state, x, rtol=1e-9, max_iter=-1) -> tuple[int, int]:
    """Solve one box QP from the guessed active set ``state`` (updated in place to the final
    set); the minimiser is written to ``x``. Returns ``(status, iterations)``: :data:`SOLVED`
    (certified) or :data:`FAILED`. ``max_iter`` < 0: ``4 n + 10``."""
    n = g.shape[0]
    if max_iter < 0:
        max_iter = 4 * n + 10
    free = np.empty(n, np.int64)
    chol = np.empty((n, n))
    rhs = np.empty(n)
    xhat = np.empty(n)
    grad = np.empty(n)
    for i in range(n):
        if (state[i] < 0 and not lo[i] > -1e300) or (state[i] > 0 and not hi[i] < 1e300):
            state[i] = 0  # an infinite bound cannot be active
    if not _free_solve(H, g, lo, hi, state, x, free, chol, rhs):
        return FAILED, 0
    clipped = False
    for i in range(n):  # feasible start: clip, and the clipped bounds join the working set
        if not x[i] == x[i]:
            return FAILED, 0
        if x[i] < lo[i]:
            x[i] = lo[i]
            state[i] = -1
            clipped = True
        elif x[i] > hi[i]:
            x[i] = hi[i]
            state[i] = 1
            clipped = True
    it = 0
    at_minimiser = not clipped  # x is the minimiser on the current working set
    while it < max_iter:
        it += 1
        if not at_minimiser:
            if not _free_solve(H, g, lo, hi, state, xhat, free, chol, rhs):
                return FAILED, it
            alpha = 1.0
            block = -1
            for i in range(n):
                if state[i] != 0:
                    continue
                p = xhat[i] - x[i]
                if p < 0.0 and xhat[i] < lo[i]:
                    a = (lo[i] - x[i]) / p
                    if a < alpha:
                        alpha, block = a, i
                elif p > 0.0 and xhat[i] > hi[i]:
                    a = (hi[i] - x[i]) / p
                    if a < alpha:
                        alpha, block = a, i
            if block < 0:
                for i in range(n):
                    x[i] = xhat[i]
                at_minimiser = True
            else:
                for i in range(n):
                    if state[i] == 0:
                        x[i] += alpha * (xhat[i] - x[i])
                if xhat[block] < lo[block]:
                    x[block], state[block] = lo[block], -1
                else:
                    x[block], state[block] = hi[block], 1
                continue
        # x minimises on the working set: multipliers of the fixed variables
        _gradient(H, g, x, grad)
        worst, worst_val = -1, 0.0
        for i in range(n):
            if state[i] < 0 and -grad[i] > worst_val:
                worst, worst_val = i, -grad[i]
            elif state[i] > 0 and grad[i] > worst_val:
                worst, worst_val = i, grad[i]
        gmax = 0.0
        for i in range(n):
            gmax = max(gmax, abs(g[i]))
        if worst < 0 or worst_val <= rtol * (1.0 + gmax):
            break
        state[worst] = 0
        at_minimiser = False
    else:
        return FAILED, it
    if _certified(H, g, lo, hi, state, x, grad, rtol):
        return SOLVED, it
    return FAILED, it


@numba.njit(cache=True)
def solve_population(h_flat, h_off, g_flat, lo_flat, hi_flat, x_off, sizes, state_flat, x_flat,
                     todo, status, iters, rtol=1e-9) -> None:
    """Solve every problem ``i`` with ``todo[i]`` (flat layout: see the module docstring);
    ``status[i]``, ``iters[i]`` as :func:`solve_box_qp` returns them."""
    for i in range(sizes.shape[0]):
        if not todo[i]:
            continue
        n = sizes[i]
        a, b = x_off[i], x_off[i] + n
        H = h_flat[h_off[i]:h_off[i] + n * n].reshape((n, n))
        st, it = solve_box_qp(H, g_flat[a:b], lo_flat[a:b], hi_flat[a:b], state_flat[a:b],
                              x_flat[a:b], rtol)
        status[i] = st
        iters[i] = it
