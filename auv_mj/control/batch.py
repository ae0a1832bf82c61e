"""A population of MPCs of one loop stepped by one compiled call per control sample.

:class:`MPCBatch` takes the :class:`~auv_mj.control.mpc.MPC` of every controller of a population
for one loop (same states and inputs; gains and horizons may differ) and replaces the per-controller
``MPC.solve`` calls of a closed loop by :meth:`MPCBatch.step`: one numba call
(:func:`_step_kernel`) that, for every active controller, assembles ``v = [x_k; u_{k-1}; Xref]``
from the measured states and the shared reference table, tries the exact unconstrained shortcut
(:func:`auv_mj.control.condensed.build_shortcut`) and otherwise solves the box QP with the
compiled, KKT-certified active-set solver (:mod:`auv_mj.control.boxqp`), warm-started from the
controller's previous active set shifted one step along the horizon. The solutions are the QP's
unique minimisers, as those of ``MPC.solve`` are (to rounding error).

Only controllers whose QP is a box QP take the compiled route (:meth:`MPC.box_qp` is not None:
no rate or state bounds, shortcut and active-set path enabled); the others, and any step the
compiled solver cannot certify or whose data is not finite, are solved by the controller's own
``MPC.solve`` (OSQP with the refinement, the failure policy), with the batch's plan and previous
input handed over first (:meth:`MPC.adopt`) and read back after.

Counters: each compiled step counts as a solve of the controller, as a shortcut
(``n_shortcut``) or as an active-set step (``n_warm_active``); :meth:`MPCBatch.flush` adds them
to the controllers (so ``n_shortcut + n_warm_active + n_osqp + n_fallbacks == n_solves`` holds).
"""

from __future__ import annotations

from collections.abc import Sequence

import numba
import numpy as np

from auv_mj.control.boxqp import SOLVED, solve_box_qp
from auv_mj.control.mpc import MPC

__all__ = ["MPCBatch"]

#: Per-controller outcome of a compiled step.
STEP_SHORTCUT, STEP_ACTIVE_SET, STEP_PYTHON = 0, 1, 2


@numba.njit(cache=True)
def _step_kernel(k, xm, ref, todo, u_prev, horizon, nu, k_flat, d_flat, m_off, h_flat, h_off,
                 lo_flat, hi_flat, x_off, plan_flat, state_flat, has_guess, u_out, status, iters, v, g, xs, st,
                 rtol):
    """One control sample of every controller ``i`` with ``todo[i]`` (see the module docstring).

    ``xm`` (N, nx) measured states, ``ref`` (T, nx) reference table (row j: x_ref(t_j)),
    ``u_prev`` (N, nu) in/out, per controller the horizon, the maps ``K`` (shortcut, U* = K v) and
    ``D`` (g = D v) stored row-major at ``m_off[i]``, the Hessian ``P_UU`` at ``h_off[i]``, the
    bounds, plan and active set at ``x_off[i]``; ``v``, ``g``, ``xs``, ``st`` are scratch.
    ``status[i]``: STEP_SHORTCUT, STEP_ACTIVE_SET, or STEP_PYTHON (the caller solves it).
    """
    n_ctrl, nx = xm.shape
    for i in range(n_ctrl):
        if not todo[i]:
            continue
        h = horizon[i]
        nz = h * nu
        nv = nx + nu + h * nx
        finite = True
        for a in range(nx):
            v[a] = xm[i, a]
        for a in range(nu):
            v[nx + a] = u_prev[i, a]
        for j in range(h):
            for a in range(nx):
                v[nx + nu + j * nx + a] = ref[k + 1 + j, a]
        for a in range(nv):
            if not np.isfinite(v[a]):
                finite = False
        if not finite:
            status[i] = STEP_PYTHON
            continue
        off, xo = m_off[i], x_off[i]
        lo = lo_flat[xo:xo + nz]
        hi = hi_flat[xo:xo + nz]
        plan = plan_flat[xo:xo + nz]
        state = state_flat[xo:xo + nz]
        inside = True
        for r in range(nz):  # U* = K v, and the box check of the shortcut
            s = 0.0
            base = off + r * nv
            for c in range(nv):
                s += k_flat[base + c] * v[c]
            xs[r] = s
            if not (s <= hi[r] and -s <= -lo[r]):
                inside = False
        iters[i] = 0
        if inside:
            for r in range(nz):
                plan[r] = xs[r]
                state[r] = 0
            for a in range(nu):
                u_out[i, a] = xs[a]
                u_prev[i, a] = xs[a]
            has_guess[i] = False
            status[i] = STEP_SHORTCUT
            continue
        for r in range(nz):  # g = D v
            s = 0.0
            base = off + r * nv
            for c in range(nv):
                s += d_flat[base + c] * v[c]
            g[r] = s
        if has_guess[i]:  # the previous active set, shifted one step along the horizon
            for r in range(nz):
                st[r] = state[r + nu] if r + nu < nz else state[r]
        else:
            for r in range(nz):
                st[r] = 0
        hmat = h_flat[h_off[i]:h_off[i] + nz * nz].reshape((nz, nz))
        st_code, n_it = solve_box_qp(hmat, g[:nz], lo, hi, st[:nz], xs[:nz], rtol)
        iters[i] = n_it
        if st_code != SOLVED:
            status[i] = STEP_PYTHON
            continue
        for r in range(nz):
            plan[r] = xs[r]
            state[r] = st[r]
        for a in range(nu):
            u = min(max(xs[a], lo[a]), hi[a])
            u_out[i, a] = u
            u_prev[i, a] = u
        has_guess[i] = True
        status[i] = STEP_ACTIVE_SET


class MPCBatch:
    """The MPCs of one loop of a population, stepped together (see the module docstring).

    ``mpcs``: one :class:`MPC` per controller, all with the same numbers of states and inputs.
    The controllers stay usable on their own; while they are stepped here, their plan, previous
    input and counters are kept by the batch (handed to and from a controller only on steps it
    solves itself) until :meth:`flush`.
    """

    def __init__(self, mpcs: Sequence[MPC], rtol: float = 1e-9) -> None:
        self.mpcs = list(mpcs)
        if not self.mpcs:
            raise ValueError("an MPCBatch needs at least one controller")
        self.nx, self.nu = self.mpcs[0].nx, self.mpcs[0].nu
        if any((m.nx, m.nu) != (self.nx, self.nu) for m in self.mpcs):
            raise ValueError("the controllers of an MPCBatch must have the same nx and nu")
        self.rtol = float(rtol)
        n, nu = len(self.mpcs), self.nu
        data = [m.box_qp() for m in self.mpcs]
        self.compiled = np.array([d is not None for d in data], dtype=bool)
        self.horizon = np.array([m.horizon for m in self.mpcs], dtype=np.int64)
        nz = np.where(self.compiled, self.horizon * nu, 0)
        nv = np.where(self.compiled, self.nx + nu + self.horizon * self.nx, 0)
        self._x_off = np.concatenate([[0], np.cumsum(nz)[:-1]]).astype(np.int64)
        self._m_off = np.concatenate([[0], np.cumsum(nz * nv)[:-1]]).astype(np.int64)
        self._h_off = np.concatenate([[0], np.cumsum(nz * nz)[:-1]]).astype(np.int64)
        self._k_flat = np.zeros(int((nz * nv).sum()))
        self._d_flat = np.zeros_like(self._k_flat)
        self._h_flat = np.zeros(int((nz * nz).sum()))
        total = int(nz.sum())
        self._lo = np.zeros(total)
        self._hi = np.zeros(total)
        for i, d in enumerate(data):
            if d is None:
                continue
            a, b = self._m_off[i], self._m_off[i] + d.K.size
            self._k_flat[a:b] = d.K.ravel()
            self._d_flat[a:b] = d.D.ravel()
            self._h_flat[self._h_off[i]:self._h_off[i] + d.H.size] = d.H.ravel()
            xo = self._x_off[i]
            self._lo[xo:xo + nz[i]] = d.lo
            self._hi[xo:xo + nz[i]] = d.hi
        self._plan = np.zeros(total)
        self._state = np.zeros(total, dtype=np.int8)
        self._has_guess = np.zeros(n, dtype=bool)
        self._has_plan = np.zeros(n, dtype=bool)
        self._plan_age = np.zeros(n, dtype=np.int64)
        self.u_prev = np.zeros((n, nu))
        self._u = np.zeros((n, nu))
        self._status = np.zeros(n, dtype=np.int64)
        self.iters = np.zeros(n, dtype=np.int64)
        width = int(max(nz.max(initial=0), 1))
        self._scratch = (np.zeros(int(max(nv.max(initial=0), 1))), np.zeros(width),
                         np.zeros(width), np.zeros(width, dtype=np.int8))
        self.n_shortcut = np.zeros(n, dtype=np.int64)
        self.n_active_set = np.zeros(n, dtype=np.int64)

    def reset(self, u_prev: np.ndarray | None = None) -> None:
        """Start a new episode: every controller reset with ``u_prev`` (nu,) (see
        :meth:`MPC.reset`; the compiled route needs a previous input: None means zero)."""
        u0 = np.zeros(self.nu) if u_prev is None else np.asarray(u_prev, dtype=float)
        for i, m in enumerate(self.mpcs):
            m.reset(u_prev=u0)
            self.u_prev[i] = m.u_prev
        self._plan[:] = 0.0
        self._state[:] = 0
        self._has_guess[:] = False
        self._has_plan[:] = False
        self._plan_age[:] = 0
        self.n_shortcut[:] = 0
        self.n_active_set[:] = 0

    def step(self, k: int, xm: np.ndarray, ref: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Inputs (N, nu) of every active controller at sample ``k``: ``xm`` (N, nx) measured
        states, ``ref`` (T, nx) the reference table (the preview of controller i is
        ``ref[k+1 : k+1+Np_i]``), ``active`` (N,) bool. Rows of inactive controllers are zero."""
        xm = np.ascontiguousarray(xm, dtype=float)
        todo = active & self.compiled
        u = self._u
        u[:] = 0.0
        v, g, xs, st = self._scratch
        _step_kernel(k, xm, ref, todo, self.u_prev, self.horizon, self.nu, self._k_flat,
                     self._d_flat, self._m_off, self._h_flat, self._h_off, self._lo, self._hi,
                     self._x_off, self._plan, self._state, self._has_guess, u, self._status,
                     self.iters, v, g, xs, st, self.rtol)
        status = self._status
        done = todo & (status != STEP_PYTHON)
        self._has_plan |= done
        self._plan_age[done] = 0
        self.n_shortcut += todo & (status == STEP_SHORTCUT)
        self.n_active_set += todo & (status == STEP_ACTIVE_SET)
        for i in np.flatnonzero(active & ~self.compiled):
            m = self.mpcs[i]
            u[i] = m.solve(xm[i], ref[k + 1:k + 1 + m.horizon])
        for i in np.flatnonzero(todo & (status == STEP_PYTHON)):
            u[i] = self._solve_in_python(i, k, xm[i], ref)
        return u

    def plan(self, i: int) -> np.ndarray | None:
        """Copy of the plan (Np_i, nu) of controller ``i``'s last successful step, or None."""
        if not self.compiled[i]:
            return self.mpcs[i].plan
        if not self._has_plan[i]:
            return None
        xo, n = self._x_off[i], int(self.horizon[i]) * self.nu
        return self._plan[xo:xo + n].reshape(-1, self.nu).copy()

    def _solve_in_python(self, i: int, k: int, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """The controller's own solve (OSQP, refinement, failure policy) on the batch's state."""
        m = self.mpcs[i]
        h, nu = m.horizon, self.nu
        xo = self._x_off[i]
        plan = self._plan[xo:xo + h * nu]
        m.adopt(self.u_prev[i], plan.reshape(h, nu) if self._has_plan[i] else None,
                int(self._plan_age[i]))
        u = m.solve(x, ref[k + 1:k + 1 + h])
        self.u_prev[i] = m.u_prev
        self._plan_age[i] = m.plan_age
        new = m.plan
        self._has_plan[i] = new is not None
        self._has_guess[i] = new is not None and not m.last_fallback
        if new is not None:
            plan[:] = new.ravel()
            lo, hi = self._lo[xo:xo + h * nu], self._hi[xo:xo + h * nu]
            tol = 1e-9 * (1.0 + np.abs(plan))
            state = self._state[xo:xo + h * nu]
            state[:] = 0
            state[np.abs(plan - lo) <= tol] = -1
            state[np.abs(plan - hi) <= tol] = 1
        return u

    def flush(self) -> None:
        """Add the compiled steps to the controllers' counters (``n_solves``, ``n_shortcut``,
        ``n_warm_active``) and zero them here."""
        for i, m in enumerate(self.mpcs):
            m.count_external(int(self.n_shortcut[i]), int(self.n_active_set[i]))
        self.n_shortcut[:] = 0
        self.n_active_set[:] = 0
