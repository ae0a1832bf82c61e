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

:meth:`MPCBatch.rollout_linear` runs whole stretches of a closed loop on the discrete linear plant
(controller, input delay, plant, health check) in one compiled call (:func:`_linear_rollout`).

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

__all__ = ["STEP_ACTIVE_SET", "STEP_PYTHON", "STEP_SHORTCUT", "MPCBatch"]

#: Per-controller outcome of a compiled step.
STEP_SHORTCUT, STEP_ACTIVE_SET, STEP_PYTHON = 0, 1, 2


#: Columns of the per-controller integer layout and state.
_COMPILED, _HORIZON, _M_OFF, _H_OFF, _X_OFF = range(5)
_HAS_GUESS, _HAS_PLAN, _PLAN_AGE, _N_SHORTCUT, _N_ACTIVE, _ITERS = range(6)


@numba.njit(cache=True)
def _step_kernel(k, xm, ref, active, u_prev, layout, nu, k_flat, d_flat, h_flat, lo_flat, hi_flat,
                 plan_flat, state_flat, book, u_out, status, scratch, st, rtol):
    """One control sample of every controller ``i`` (see the module docstring); returns how many
    controllers the caller must solve itself (``status[i] == STEP_PYTHON``).

    ``xm`` (N, nx) measured states, ``ref`` (T, nx) reference table (row j: x_ref(t_j)),
    ``active`` (N,) bool, ``u_prev`` (N, nu) in/out. ``layout`` (N, 5) per controller: compiled
    route or not, horizon, offsets of its maps ``K`` (shortcut, U* = K v) and ``D`` (g = D v,
    row-major), of its Hessian ``P_UU`` and of its bounds, plan and active set. ``book`` (N, 6)
    in/out: has an active-set guess, has a plan, plan age, shortcut and active-set step counts,
    the last step's iterations. ``u_out`` (N, nu): the inputs (zero for inactive controllers).
    ``scratch`` (float, >= n_v + 2 n_z), ``st`` (int8, >= n_z) are work space.
    """
    n_ctrl, nx = xm.shape
    n_python = 0
    for i in range(n_ctrl):
        for a in range(nu):
            u_out[i, a] = 0.0
        if not active[i]:
            status[i] = -1
            continue
        if not layout[i, _COMPILED]:
            status[i] = STEP_PYTHON
            n_python += 1
            continue
        h = layout[i, _HORIZON]
        nz = h * nu
        nv = nx + nu + h * nx
        v = scratch[:nv]
        g = scratch[nv:nv + nz]
        xs = scratch[nv + nz:nv + 2 * nz]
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
            n_python += 1
            continue
        off, xo = layout[i, _M_OFF], layout[i, _X_OFF]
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
        book[i, _ITERS] = 0
        if inside:
            for r in range(nz):
                plan[r] = xs[r]
                state[r] = 0
            for a in range(nu):
                u_out[i, a] = xs[a]
                u_prev[i, a] = xs[a]
            book[i, _HAS_GUESS] = 0
            book[i, _HAS_PLAN] = 1
            book[i, _PLAN_AGE] = 0
            book[i, _N_SHORTCUT] += 1
            status[i] = STEP_SHORTCUT
            continue
        for r in range(nz):  # g = D v
            s = 0.0
            base = off + r * nv
            for c in range(nv):
                s += d_flat[base + c] * v[c]
            g[r] = s
        if book[i, _HAS_GUESS]:  # the previous active set, shifted one step along the horizon
            for r in range(nz):
                st[r] = state[r + nu] if r + nu < nz else state[r]
        else:
            for r in range(nz):
                st[r] = 0
        ho = layout[i, _H_OFF]
        hmat = h_flat[ho:ho + nz * nz].reshape((nz, nz))
        st_code, n_it = solve_box_qp(hmat, g, lo, hi, st[:nz], xs, rtol)
        book[i, _ITERS] = n_it
        if st_code != SOLVED:
            status[i] = STEP_PYTHON
            n_python += 1
            continue
        for r in range(nz):
            plan[r] = xs[r]
            state[r] = st[r]
        for a in range(nu):
            u = min(max(xs[a], lo[a]), hi[a])
            u_out[i, a] = u
            u_prev[i, a] = u
        book[i, _HAS_GUESS] = 1
        book[i, _HAS_PLAN] = 1
        book[i, _PLAN_AGE] = 0
        book[i, _N_ACTIVE] += 1
        status[i] = STEP_ACTIVE_SET
    return n_python


@numba.njit(cache=True)
def _linear_rollout(k0, k_total, delay, ad, bd, x, active, states, command, applied, bound, ref,
                    u_prev, layout, nu, k_flat, d_flat, h_flat, lo_flat, hi_flat, plan_flat,
                    state_flat, book, u_out, status, scratch, st, x_next, rtol):
    """Samples ``k0 ..`` of a closed loop on the discrete linear plant ``x+ = ad x + bd u``
    (single input, no feedback noise), in place: ``x`` (N, nx) plant states, ``states`` (K, N, nx),
    ``command`` and ``applied`` (K, N) as the closed loop records them (``applied[k] =
    command[k - delay]``). Returns the first sample the caller must finish itself: one with a
    controller to solve in Python (``status``), or whose next state fails the health check
    (non-finite or beyond ``bound``); its inputs are in ``u_out``, not applied. ``k_total`` if none.
    """
    n, nx = x.shape
    for k in range(k0, k_total):
        for i in range(n):
            for a in range(nx):
                states[k, i, a] = x[i, a]
        n_python = _step_kernel(k, x, ref, active, u_prev, layout, nu, k_flat, d_flat, h_flat,
                                lo_flat, hi_flat, plan_flat, state_flat, book, u_out, status,
                                scratch, st, rtol)
        if n_python:
            return k
        ok = True
        for i in range(n):
            if delay == 0:
                ua = u_out[i, 0]
            else:
                ua = command[k - delay, i] if k >= delay else 0.0
            for a in range(nx):
                s = bd[a, 0] * ua
                for b in range(nx):
                    s += ad[a, b] * x[i, b]
                x_next[i, a] = s
                if not abs(s) <= bound:
                    ok = False
        if not ok:
            return k
        for i in range(n):
            command[k, i] = u_out[i, 0]
            applied[k, i] = command[k - delay, i] if k >= delay else 0.0
            for a in range(nx):
                x[i, a] = x_next[i, a]
    return k_total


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

        def starts(sizes: np.ndarray) -> np.ndarray:
            return np.concatenate([[0], np.cumsum(sizes)[:-1]]).astype(np.int64)

        layout = np.zeros((n, 5), dtype=np.int64)
        layout[:, _COMPILED] = self.compiled
        layout[:, _HORIZON] = self.horizon
        layout[:, _M_OFF] = starts(nz * nv)
        layout[:, _H_OFF] = starts(nz * nz)
        layout[:, _X_OFF] = starts(nz)
        self._layout = layout
        self._k_flat = np.zeros(int((nz * nv).sum()))
        self._d_flat = np.zeros_like(self._k_flat)
        self._h_flat = np.zeros(int((nz * nz).sum()))
        total = int(nz.sum())
        self._lo = np.zeros(total)
        self._hi = np.zeros(total)
        for i, d in enumerate(data):
            if d is None:
                continue
            mo, ho, xo = layout[i, _M_OFF], layout[i, _H_OFF], layout[i, _X_OFF]
            self._k_flat[mo:mo + d.K.size] = d.K.ravel()
            self._d_flat[mo:mo + d.D.size] = d.D.ravel()
            self._h_flat[ho:ho + d.H.size] = d.H.ravel()
            self._lo[xo:xo + nz[i]] = d.lo
            self._hi[xo:xo + nz[i]] = d.hi
        self._plan = np.zeros(total)
        self._state = np.zeros(total, dtype=np.int8)
        self._book = np.zeros((n, 6), dtype=np.int64)
        self.u_prev = np.zeros((n, nu))
        self._u = np.zeros((n, nu))
        self._status = np.zeros(n, dtype=np.int64)
        width = int(max(nz.max(initial=0), 1))
        self._scratch = np.zeros(int(nv.max(initial=0)) + 2 * width)
        self._st = np.zeros(width, dtype=np.int8)

    @property
    def n_shortcut(self) -> np.ndarray:
        """Compiled shortcut steps per controller since the last :meth:`flush` (N,)."""
        return self._book[:, _N_SHORTCUT].copy()

    @property
    def n_active_set(self) -> np.ndarray:
        """Compiled active-set steps per controller since the last :meth:`flush` (N,)."""
        return self._book[:, _N_ACTIVE].copy()

    @property
    def last_status(self) -> np.ndarray:
        """Route of each controller's last step (N,): STEP_SHORTCUT, STEP_ACTIVE_SET,
        STEP_PYTHON (its own ``MPC.solve``), -1 (inactive)."""
        return self._status.copy()

    @property
    def iters(self) -> np.ndarray:
        """Active-set iterations of each controller's last compiled step (N,)."""
        return self._book[:, _ITERS].copy()

    def reset(self, u_prev: np.ndarray | None = None) -> None:
        """Start a new episode: every controller reset with ``u_prev`` (nu,) (see
        :meth:`MPC.reset`; the compiled route needs a previous input: None means zero)."""
        u0 = np.zeros(self.nu) if u_prev is None else np.asarray(u_prev, dtype=float)
        for i, m in enumerate(self.mpcs):
            m.reset(u_prev=u0)
            self.u_prev[i] = m.u_prev
        self._plan[:] = 0.0
        self._state[:] = 0
        self._book[:] = 0

    def step(self, k: int, xm: np.ndarray, ref: np.ndarray, active: np.ndarray) -> np.ndarray:
        """Inputs (N, nu) of every active controller at sample ``k``: ``xm`` (N, nx) measured
        states, ``ref`` (T, nx) the reference table (C-contiguous float; the preview of
        controller i is ``ref[k+1 : k+1+Np_i]``), ``active`` (N,) bool. Rows of inactive
        controllers are zero. The returned array is reused by the next step."""
        if xm.__class__ is not np.ndarray or not xm.flags.c_contiguous or xm.dtype != np.float64:
            xm = np.ascontiguousarray(xm, dtype=float)
        n_python = _step_kernel(k, xm, ref, active, self.u_prev, self._layout, self.nu,
                                self._k_flat, self._d_flat, self._h_flat, self._lo, self._hi,
                                self._plan, self._state, self._book, self._u, self._status,
                                self._scratch, self._st, self.rtol)
        if n_python:
            self._finish(k, xm, ref)
        return self._u

    def _finish(self, k: int, xm: np.ndarray, ref: np.ndarray) -> None:
        """Solve the controllers the kernel left to Python at sample ``k``."""
        u = self._u
        for i in np.flatnonzero(self._status == STEP_PYTHON):
            m = self.mpcs[i]
            if self.compiled[i]:
                u[i] = self._solve_in_python(i, k, xm[i], ref)
            else:
                u[i] = m.solve(xm[i], ref[k + 1:k + 1 + m.horizon])

    def rollout_linear(self, k: int, k_total: int, ad: np.ndarray, bd: np.ndarray, x: np.ndarray,
                       active: np.ndarray, ref: np.ndarray, states: np.ndarray,
                       command: np.ndarray, applied: np.ndarray, delay: int,
                       bound: float) -> tuple[int, np.ndarray | None]:
        """Run samples ``k ..`` of a closed loop on the discrete linear plant ``x+ = ad x + bd u``
        (one input, states ``x`` (N, nx) C-contiguous, updated in place; no feedback noise) in one
        compiled call, recording ``states`` (K, N, nx), ``command`` and ``applied`` (K, N) as the
        closed loop does. Returns ``(k_stop, u)``: ``k_stop = k_total`` when done, else the first
        sample the caller must finish (apply, health check) with the inputs ``u`` (N, nu) of
        every controller (a controller solved in Python there, or a next state failing the
        check: non-finite or beyond ``bound``)."""
        if self.nu != 1:
            raise ValueError("rollout_linear needs single-input controllers")
        x_next = np.empty_like(x)
        k_stop = _linear_rollout(k, k_total, delay, ad, bd, x, active, states, command, applied,
                                 bound, ref, self.u_prev, self._layout, self.nu, self._k_flat,
                                 self._d_flat, self._h_flat, self._lo, self._hi, self._plan,
                                 self._state, self._book, self._u, self._status, self._scratch,
                                 self._st, x_next, self.rtol)
        if k_stop >= k_total:
            return k_total, None
        self._finish(k_stop, x, ref)
        return k_stop, self._u

    def plan(self, i: int) -> np.ndarray | None:
        """Copy of the plan (Np_i, nu) of controller ``i``'s last successful step, or None."""
        if not self.compiled[i]:
            return self.mpcs[i].plan
        if not self._book[i, _HAS_PLAN]:
            return None
        xo, n = self._layout[i, _X_OFF], int(self.horizon[i]) * self.nu
        return self._plan[xo:xo + n].reshape(-1, self.nu).copy()

    def _solve_in_python(self, i: int, k: int, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
        """The controller's own solve (OSQP, refinement, failure policy) on the batch's state."""
        m = self.mpcs[i]
        h, nu = m.horizon, self.nu
        xo = self._layout[i, _X_OFF]
        book = self._book[i]
        plan = self._plan[xo:xo + h * nu]
        m.adopt(self.u_prev[i], plan.reshape(h, nu) if book[_HAS_PLAN] else None,
                int(book[_PLAN_AGE]))
        u = m.solve(x, ref[k + 1:k + 1 + h])
        self.u_prev[i] = m.u_prev
        book[_PLAN_AGE] = m.plan_age
        new = m.plan
        book[_HAS_PLAN] = new is not None
        book[_HAS_GUESS] = new is not None and not m.last_fallback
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
            m.count_external(int(self._book[i, _N_SHORTCUT]), int(self._book[i, _N_ACTIVE]))
        self._book[:, _N_SHORTCUT] = 0
        self._book[:, _N_ACTIVE] = 0
