"""The ``offset_free_mpc`` family: the paper's MPC on a disturbance-augmented model.

Disturbance model: a constant **input** disturbance ``d`` (rad, fin-equivalent),
``x_{k+1} = A x_k + B (u_k + d_k)``, ``d_{k+1} = d_k``. Why input and not output: the loop's output
(heading psi, depth z) is the integral of another state, so ``A - I`` has a zero column there and an
output disturbance on it fails the detectability rank condition
``rank [[A - I, 0], [C, I]] = n + 1`` (Pannocchia & Rawlings 2003); an input disturbance is
detectable (B != 0), and it is what a current or a trim error is: a constant force/moment on the
vehicle, seen through the fin's channel.

Estimator: a steady-state Kalman filter on the augmented model from the loop's output alone (one
disturbance, one measured output: the number of disturbances equals the number of measured outputs,
the condition for zero offset on a mismatched plant; fed all states, the filter's least-squares
compromise left a 0.5 deg offset under a current on the MuJoCo plant), ``W = diag(1e-4 I_n, w_d)``
(process), ``V = 1`` (measurement); ``w_d`` is the tunable disturbance weight (larger: faster,
noisier estimate). The MPC solves from the filtered state. Target calculation: by linearity the steady
state reaching the reference under ``d`` is ``x_s = x_ref + M d``, ``u_s = N d`` with
``[[I - A, -B], [C, 0]] [M; N] = [B; 0]``; the MPC (the ``mpc`` family's, unchanged) solves for the
deviation ``x - M d`` with the previewed reference and the command is ``clip(u_s + du_0)``.
With ``d`` estimated exactly the output's steady-state error is zero (Maeder, Borrelli & Morari
2009).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np
import scipy.linalg

from auv_mj.closedloop.builtin_families import MPCFamily
from auv_mj.closedloop.families import Parameter, register_family
from auv_mj.closedloop.options import LoopGains, make_gains
from auv_mj.errors import InputError
from auv_mj.linear import LinearModel
from auv_mj.scenarios import PLANES

#: Process-noise weight of the plant states in the disturbance estimator (relative to V = I).
STATE_WEIGHT = 1e-4


def disturbance_filter_gain(ad: np.ndarray, bd: np.ndarray, w_d: float, output: int) -> np.ndarray:
    """Steady-state Kalman gain (n+1,) of the input-disturbance model from the measured output."""
    n = ad.shape[0]
    a = np.block([[ad, bd], [np.zeros((1, n)), np.ones((1, 1))]])
    c = np.zeros((1, n + 1))
    c[0, output] = 1.0
    w = np.diag([*([STATE_WEIGHT] * n), w_d])
    p = scipy.linalg.solve_discrete_are(a.T, c.T, w, np.eye(1))
    return (p @ c.T / (c @ p @ c.T + 1.0))[:, 0]


def target_matrices(ad: np.ndarray, bd: np.ndarray, output: int) -> tuple[np.ndarray, float]:
    """``(M, N)``: the steady-state shift of the states and of the input per unit disturbance."""
    n = ad.shape[0]
    c = np.zeros((1, n))
    c[0, output] = 1.0
    lhs = np.block([[np.eye(n) - ad, -bd], [c, np.zeros((1, 1))]])
    sol = np.linalg.solve(lhs, np.concatenate([bd[:, 0], [0.0]]))
    return sol[:n], float(sol[n])


class OffsetFreeMPC:
    """An :class:`~auv_mj.control.mpc.MPC` plus the disturbance estimator and target calculation."""

    def __init__(self, mpc: Any, ad: np.ndarray, bd: np.ndarray, gain: np.ndarray,
                 shift: np.ndarray, u_shift: float, limit: float, output: int) -> None:
        self.mpc, self.ad, self.bd, self.gain, self.output = mpc, ad, bd[:, 0], gain, output
        self.shift, self.u_shift, self.limit = shift, u_shift, limit
        self.horizon = mpc.horizon
        self.x_hat = np.zeros(ad.shape[0])
        self.d_hat = 0.0

    @property
    def n_solves(self) -> int:
        return self.mpc.n_solves

    @property
    def n_fallbacks(self) -> int:
        return self.mpc.n_fallbacks

    def reset(self, u_prev: np.ndarray) -> None:
        self.mpc.reset(u_prev=u_prev)
        self.x_hat = np.zeros(self.ad.shape[0])
        self.d_hat = 0.0
        self._started = False

    def solve(self, x: np.ndarray, ref: np.ndarray) -> np.ndarray:
        x = np.asarray(x, dtype=float)
        if not self._started:  # the first measurement initialises the state estimate
            self.x_hat, self._started = x.copy(), True
        corr = self.gain * (x[self.output] - self.x_hat[self.output])
        self.x_hat = self.x_hat + corr[:-1]
        self.d_hat = self.d_hat + float(corr[-1])
        du = self.mpc.solve(self.x_hat - self.shift * self.d_hat, ref)
        u = float(np.clip(self.u_shift * self.d_hat + du[0], -self.limit, self.limit))
        self.x_hat = self.ad @ self.x_hat + self.bd * (u + self.d_hat)
        return np.array([u])


class OffsetFreeMPCFamily(MPCFamily):
    """diag(Q), R, Np as the ``mpc`` family, plus ``w_d`` (the disturbance estimator's weight)."""

    name = "offset_free_mpc"
    W_D_BOUNDS = (1e-6, 1.0)
    W_D_BASELINE = 1e-3

    def parameters(self, plane: str) -> list[Parameter]:
        return [*super().parameters(plane), Parameter("w_d", *self.W_D_BOUNDS)]

    def baseline(self, plane: str) -> dict[str, float]:
        return {**super().baseline(plane), "w_d": self.W_D_BASELINE}

    def make(self, plane: str, values: Mapping[str, Any], where: str = "parameters") -> Any:
        rest = {k: v for k, v in values.items() if k != "w_d"}
        if "w_d" not in values:
            raise InputError(f"{where}: the offset_free_mpc {plane} loop needs w_d")
        w_d = float(values["w_d"])
        if not (np.isfinite(w_d) and w_d > 0):
            raise InputError(f"{where}: w_d must be positive and finite, got {values['w_d']!r}")
        g = super().make(plane, rest, where)
        return OffsetFreeGains(g.q, g.r, g.horizon, w_d)

    def to_vector(self, plane: str, params: Any) -> list[float]:
        return [*super().to_vector(plane, params), params.w_d]

    def from_dict(self, plane: str, data: Mapping[str, Any], where: str = "parameters") -> Any:
        if not isinstance(data, Mapping) or set(data) != {"q", "r", "horizon", "w_d"}:
            raise InputError(f"{where}: needs exactly the keys q, r, horizon, w_d")
        return self.make(plane, {**self.vector_dict(plane, make_gains(
            plane, data["q"], data["r"], data["horizon"], where)), "w_d": data["w_d"]}, where)

    def build(self, model: LinearModel, params: Any, options: Any, plane: str) -> OffsetFreeMPC:
        mpc = super().build(model, make_gains(plane, params.q, params.r, params.horizon), options,
                            plane)
        out = PLANES[plane].output_index
        shift, u_shift = target_matrices(model.Ad, model.Bd, out)
        return OffsetFreeMPC(mpc, model.Ad, model.Bd,
                             disturbance_filter_gain(model.Ad, model.Bd, params.w_d, out), shift,
                             u_shift, options.fin_limit_rad, out)


@dataclasses.dataclass(frozen=True)
class OffsetFreeGains(LoopGains):
    """:class:`LoopGains` plus the estimator weight ``w_d``."""

    w_d: float = OffsetFreeMPCFamily.W_D_BASELINE

    def to_dict(self) -> dict[str, Any]:
        return {**super().to_dict(), "w_d": self.w_d}


OFFSET_FREE_MPC = register_family(OffsetFreeMPCFamily())
