"""The QP path of :class:`auv_mj.control.mpc.MPC`: a step the shortcut did not answer.

:class:`QPPath` is a mixin of :class:`~auv_mj.control.mpc.MPC` holding steps 2 and 3 of its
solution order and its failure policy (see :mod:`auv_mj.control.mpc`): the certified active-set
warm path, OSQP with the active-set refinement of its iterate, the acceptance of a solution (the
plan, the next warm start and the next active-set guess) and the safe input. It works on the
state the controller sets up (``_qp``, ``_v``, the OSQP vectors ``_qv``, ``_lv``, ``_uv``,
``_solver``, the plan, the warm start and the counters) and has no state of its own.
"""

from __future__ import annotations

import numpy as np

from auv_mj.control.osqp_workspace import INACCURATE, SOLVED
from auv_mj.control.refine import ActiveSetRefiner
from auv_mj.control.warmstart import ActiveSetWarm, WarmStart, shift_blocks

__all__ = ["WARM_ACTIVE_STATUS", "QPPath"]

#: ``last_status`` of a step answered by the certified active-set warm path.
WARM_ACTIVE_STATUS = "solved (active set)"


class QPPath:
    """The warm path, OSQP, acceptance and fallback of :class:`~auv_mj.control.mpc.MPC` (a mixin;
    see the module docstring)."""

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
            if self.active_set_warm:
                self._warm = ActiveSetWarm(self._refiner_obj, qp.row_blocks)
        return self._refiner_obj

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
            return shift_blocks(z, qp.var_blocks), shift_blocks(y, qp.row_blocks)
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
        """A step the shortcut did not answer: the certified warm path, else OSQP."""
        try:
            self._update_vectors()
        except Exception as exc:  # noqa: BLE001 - the policy is to never raise here
            self.n_osqp_calls += 1  # (counted as a failed OSQP solve, as it always was)
            return self._fallback(f"exception: {exc!r}")
        warm = self._warm
        if warm is not None and warm.ready:
            try:
                sol = warm.solve(self._qv, self._lv, self._uv)
            except Exception:  # noqa: BLE001 - e.g. a LinAlgError: leave the step to OSQP
                sol = None
            if sol is not None:
                self.n_warm_active += 1
                self.last_iter = 0
                self.last_status = WARM_ACTIVE_STATUS
                return self._accept(sol[0], sol[1], None)
        return self._solve_osqp()

    def _solve_osqp(self) -> np.ndarray:
        qp = self._qp
        solver = self._solver
        self.n_osqp_calls += 1
        try:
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
        accepted = status == SOLVED or (self.accept_inaccurate and status == INACCURATE)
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
        self.n_inaccurate += int(accepted and status == INACCURATE)
        self.n_osqp += 1
        return self._accept(z, y if y_ok else None, refined is not None)

    def _accept(self, z: np.ndarray, y: np.ndarray | None, certified: bool | None) -> np.ndarray:
        """Make ``(z, y)`` the step's solution (and the next warm start); return u_k. Its
        active set is the next step's guess if ``certified`` (None: the warm path's own, already
        recorded), forgotten if False."""
        self._z = z
        self._y = y
        self._z_from_plan = False
        self._plan = z[: self._qp.n_u].reshape(self.horizon, self.nu)
        self._plan_age = 0
        self.last_fallback = False
        warm = self._warm
        if warm is not None and certified is not None:
            if certified:
                warm.remember(y)
            else:
                warm.clear()
        lo, hi = self._first_move_box()
        return np.minimum(np.maximum(self._plan[0], lo), hi)

    def _fallback(self, reason: str) -> np.ndarray:
        """Safe input: next input of the last plan, else the previous input, else zero (clamped)."""
        self.n_fallbacks += 1
        self.last_fallback = True
        self.last_status = reason
        self._plan_age += 1
        if self._warm is not None:
            self._warm.clear()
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
