"""One OSQP 1.x workspace driven with the least Python per call (used by :mod:`auv_mj.control.mpc`).

``osqp.OSQP.setup`` spends 130-180 us in Python (sparse-format checks and conversions) around a
5-40 us C setup, and ``update``/``solve`` 5-10 us per call (bound clamping, a namespace of every
info field). The extension object behind the wrapper takes the same calls directly, so
:class:`OsqpSession` uses it when this osqp build has it (``direct``); settings the wrapper
translates rather than passes through, or another osqp layout, use the public wrapper API instead
(same answers). Matrices are given dense (their non-zeros are passed in CSC form).
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import osqp
import scipy.sparse as sp

__all__ = ["INACCURATE", "OSQP_INFTY", "SOLVED", "OsqpSession", "csc_parts"]

SOLVED = osqp.SolverStatus.OSQP_SOLVED
INACCURATE = osqp.SolverStatus.OSQP_SOLVED_INACCURATE
#: OSQP's infinity; the wrapper clamps bounds to it, callers of :class:`OsqpSession` do it once.
OSQP_INFTY = 1e30

#: Settings the osqp wrapper translates rather than passes through (then its setup is used).
_WRAPPER_ONLY_SETTINGS = frozenset({"polish", "warm_start", "solver_type", "cg_preconditioner"})


def csc_parts(dense: np.ndarray, itype: type = np.int32) -> tuple[np.ndarray, ...]:
    """CSC arrays (data, row indices, column pointers) of the non-zeros of a dense matrix."""
    cols, rows = np.nonzero(dense.T)  # column-major order: sorted by column, then row
    indptr = np.zeros(dense.shape[1] + 1, dtype=itype)
    np.cumsum(np.bincount(cols, minlength=dense.shape[1]), out=indptr[1:])
    return dense[rows, cols], rows.astype(itype), indptr


class _CscView:
    """The attributes of a scipy CSC matrix that OSQP's extension reads (shape, data, ...)."""

    def __init__(self, dense: np.ndarray, itype: type) -> None:
        self.shape = dense.shape
        self.data, self.indices, self.indptr = csc_parts(dense, itype)
        self.nnz = self.data.size


class _Result:
    """What :meth:`OsqpSession.solve` returns: the fields of ``osqp.OSQP.solve``'s result used
    here (``x``, ``y``, ``info.status``, ``info.status_val``, ``info.iter``)."""

    __slots__ = ("info", "x", "y")

    def __init__(self, x: np.ndarray, y: np.ndarray, info: Any) -> None:
        self.x, self.y, self.info = x, y, info


class OsqpSession:
    """An OSQP 1.x workspace for ``min 1/2 z'Pz + q'z  s.t.  low <= C z <= up``.

    ``P_upper`` is the upper triangle of P (dense), ``C`` dense; bounds must already be clamped to
    :data:`OSQP_INFTY`. ``direct`` tells whether the extension object is driven directly (else the
    public ``osqp.OSQP`` API is used). Setup errors (e.g. an unknown setting) are raised as osqp
    raises them.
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
            P_csc = sp.csc_matrix(csc_parts(P_upper, np.int64), shape=P_upper.shape)
            C_csc = sp.csc_matrix(csc_parts(C, np.int64), shape=C.shape)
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
        """Replace q (and l, u if given) of the problem."""
        if self._ext is None:
            self.wrapper.update(
                **{k: v for k, v in (("q", q), ("l", l), ("u", u)) if v is not None}
            )
        else:
            self._ext.update_data_vec(q=q, l=l, u=u)

    def warm_start(self, x: np.ndarray, y: np.ndarray) -> None:
        """Start the next solve from the primal ``x`` and dual ``y``."""
        if self._ext is None:
            self.wrapper.warm_start(x=x, y=y)
        else:
            self._ext.warm_start(x, y)

    def solve(self, raise_error: bool = False) -> Any:
        """Solve; the result has ``x``, ``y``, ``info.status``, ``info.status_val``, ``info.iter``."""
        ext = self._ext
        if ext is None:
            return self.wrapper.solve(raise_error=raise_error)
        ext.solve()
        sol = ext.solution
        return _Result(sol.x, sol.y, ext.info)
