"""Gaussian-process Bayesian optimisation (``gp``) on scikit-learn, with log expected improvement.

Model: scikit-learn's ``GaussianProcessRegressor`` on the internal box scaled to [0, 1]^dim, kernel
``C * Matern(nu=5/2, one length scale per dimension (ARD)) + White`` (noise), ``normalize_y``.
Hyperparameters maximise the marginal likelihood (scikit-learn's L-BFGS-B), warm-started from the
previous fit, whenever the data has grown by ``refit_growth`` (1.2) since the last fit;
``n_restarts`` extra random restarts while at most ``restart_until`` points are known.
The fitness is modelled after the monotone transform ``log(1 + (f - f_min) / s)`` (``s`` the median
distance of the finite values above f_min), which keeps the minimiser and tames penalised or
diverging rollouts; non-finite fitness is replaced by the worst finite value (all non-finite:
the next batch is uniform random).

Acquisition: log expected improvement (Ament et al. 2023, numerically stable far below the
incumbent), maximised over vectorised candidates: ``n_candidates`` uniform points plus as many
Gaussian perturbations (sd 0.05 of the box) of the best point, then refinement rounds that perturb
the ``n_starts`` best candidates with the sd of ``refine_sd`` (0.02, then 0.005). (L-BFGS-B on
log-EI with finite differences was tried first: scikit-learn's per-call overhead made it the
largest part of the optimiser's time.) An integer dimension (the MPC horizon) is
handled by snapping every candidate to the internal value of its integer before scoring, so the
model only ever sees integers.

Batches: iteration 0 is a Latin-hypercube sample of ``pop`` points (x0 replaces its first point);
every later iteration proposes ``pop`` points by the *kriging believer* heuristic: after choosing a
point its posterior mean is added as a fantasy observation (hyperparameters fixed) and the next
point maximises log-EI under the updated model. A proposal that repeats a known point is replaced
by the best-scoring candidate away from the data. Evaluations: ``pop`` initially, ``pop`` per
iteration. All random numbers come from the run's Generator (scikit-learn gets integer seeds).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Any, ClassVar

import numpy as np
from scipy.special import erfcx, log_ndtr
from threadpoolctl import threadpool_limits

from auv_mj.optim.algorithm import ITERATION_END, Algorithm, Batch, register

_LOG_SQRT_2PI = 0.5 * math.log(2.0 * math.pi)


def log_h(z: np.ndarray) -> np.ndarray:
    """log(z Phi(z) + phi(z)), the log of the expected improvement of a unit normal, stably."""
    z = np.asarray(z, dtype=float)
    out = np.empty_like(z)
    hi = z > -1.0
    zh = z[hi]
    out[hi] = np.log(zh * np.exp(log_ndtr(zh)) + np.exp(-0.5 * zh**2 - _LOG_SQRT_2PI))
    zl = z[~hi]
    # h(z) = phi(z) (1 + z Phi(z)/phi(z)), and Phi(z)/phi(z) = sqrt(pi/2) erfcx(-z/sqrt(2))
    ratio = math.sqrt(math.pi / 2.0) * erfcx(-zl / math.sqrt(2.0))
    out[~hi] = -0.5 * zl**2 - _LOG_SQRT_2PI + np.log1p(np.maximum(zl * ratio, -1.0 + 1e-300))
    return out


@dataclass(frozen=True)
class GPOptions:
    """n_candidates: uniform candidates scored per proposal (and as many local ones, and as many
    in each refinement round).
    n_starts: the best candidates each refinement round perturbs.
    refine_sd: the perturbation sd (unit box) of the refinement rounds, one entry per round.
    n_restarts: extra random restarts of the hyperparameter fit while at most ``restart_until``
    points are known (later fits start from the previous hyperparameters only).
    refit_growth: the hyperparameters are refitted once the data has grown by this factor since
    the last fit (in between, the GP is conditioned on the new data with them fixed)."""

    n_candidates: int = 1024
    n_starts: int = 4
    refine_sd: tuple[float, ...] = (0.02, 0.005)
    n_restarts: int = 1
    restart_until: int = 40
    refit_growth: float = 1.2

    def __post_init__(self) -> None:
        if self.n_candidates < 1 or self.n_starts < 1 or self.n_restarts < 0:
            raise ValueError("options 'n_candidates', 'n_starts' >= 1 and 'n_restarts' >= 0")
        if not all(isinstance(v, (int, float)) and v > 0 for v in self.refine_sd):
            raise ValueError("option 'refine_sd' must be positive numbers")


@register("gp")
class GP(Algorithm):
    """GP-EI Bayesian optimisation with kriging-believer batches; see the module docstring."""

    budget_independent: ClassVar[bool] = True

    Options: ClassVar[type] = GPOptions

    # ---- coordinates: unit cube of the internal box, integers snapped --------------------------
    def _to_z(self, U: np.ndarray) -> np.ndarray:
        return self._clip(self.lower + U * (self.upper - self.lower))

    def _to_u(self, Z: np.ndarray) -> np.ndarray:
        return (Z - self.lower) / (self.upper - self.lower)

    def _snap(self, U: np.ndarray) -> np.ndarray:
        """Unit points with each integer dimension moved to the internal value of its integer."""
        ints = self.space.integrality
        U = np.clip(U, 0.0, 1.0)
        if not ints.any():
            return U
        Z = self._to_z(U)
        Z[:, ints] = self.space.to_internal(self.space.to_user(Z))[:, ints]
        out = U.copy()
        out[:, ints] = self._to_u(Z)[:, ints]
        return out

    def _latin_hypercube(self, n: int) -> np.ndarray:
        perms = np.argsort(self.rng.random((self.dim, n)), axis=1).T
        return (perms + self.rng.random((n, self.dim))) / n

    # ---- model ----------------------------------------------------------------------------------
    @staticmethod
    def _transform(F: np.ndarray) -> np.ndarray | None:
        fin = np.isfinite(F)
        if not fin.any():
            return None
        y = np.where(fin, F, F[fin].max())
        lo = y.min()
        above = y[y > lo] - lo
        s = float(np.median(above)) if above.size else 1.0
        return np.log1p((y - lo) / (s if s > 0 else 1.0))

    def _fit(self, U: np.ndarray, y: np.ndarray, kernel: Any, restarts: int) -> Any:
        from sklearn.gaussian_process import GaussianProcessRegressor

        gp = GaussianProcessRegressor(
            kernel=kernel,
            normalize_y=True,
            n_restarts_optimizer=restarts,
            random_state=int(self.rng.integers(2**31)),
        )
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")  # ConvergenceWarning at a length-scale bound
            return gp.fit(U, y)

    def _initial_kernel(self) -> Any:
        from sklearn.gaussian_process.kernels import ConstantKernel, Matern, WhiteKernel

        return ConstantKernel(1.0, (1e-3, 1e3)) * Matern(
            length_scale=np.full(self.dim, 0.3), length_scale_bounds=(1e-2, 1e2), nu=2.5
        ) + WhiteKernel(1e-4, (1e-8, 1e-1))

    @staticmethod
    def _log_ei(gp: Any, U: np.ndarray, best: float) -> np.ndarray:
        mu, sd = gp.predict(U, return_std=True)
        sd = np.maximum(sd, 1e-9)
        return np.log(sd) + log_h((best - mu) / sd)

    def _propose(self, gp: Any, U_data: np.ndarray, best: float, u_best: np.ndarray) -> np.ndarray:
        """The unit point maximising log-EI among vectorised candidates, refined twice locally."""
        n = self.options.n_candidates
        local = u_best + 0.05 * self.rng.standard_normal((n, self.dim))
        P = self._snap(np.vstack([self.rng.random((n, self.dim)), local]))
        S = self._log_ei(gp, P, best)
        for sd in self.options.refine_sd:
            top = P[np.argsort(-S, kind="stable")[: self.options.n_starts]]
            near = np.repeat(top, n // top.shape[0], axis=0)
            near = self._snap(near + sd * self.rng.standard_normal(near.shape))
            P, S = np.vstack([P, near]), np.concatenate([S, self._log_ei(gp, near, best)])
        for i in np.argsort(-S, kind="stable")[:64]:  # the best one away from known points
            if np.isfinite(S[i]) and np.abs(U_data - P[i]).max(axis=1).min() > 1e-9:
                return P[i]
        return self.rng.random(self.dim)

    def _batch(self, U: np.ndarray, F: np.ndarray) -> np.ndarray:
        """``pop`` new unit points by kriging believer; the fitted kernel is kept as warm start."""
        y = self._transform(F)
        if y is None:
            return self._snap(self.rng.random((self.pop_size, self.dim)))
        o = self.options
        n = U.shape[0]
        if n >= o.refit_growth * self._n_fitted:
            restarts = o.n_restarts if n <= o.restart_until else 0
            gp = self._fit(U, y, self._kernel, restarts)
            self._kernel, self._n_fitted = gp.kernel_, n
        else:
            gp = self._fit_fixed(U, y, self._kernel)
        out = np.empty((self.pop_size, self.dim))
        Ua, ya = U, y
        for j in range(self.pop_size):
            best_i = int(np.argmin(ya))
            u = self._propose(gp, Ua, float(ya[best_i]), Ua[best_i])
            out[j] = u
            if j + 1 < self.pop_size:
                mu = float(gp.predict(u[None, :])[0])
                Ua, ya = np.vstack([Ua, u]), np.append(ya, mu)
                gp = self._fit_fixed(Ua, ya, self._kernel)
        return out

    def _fit_fixed(self, U: np.ndarray, y: np.ndarray, kernel: Any) -> Any:
        from sklearn.gaussian_process import GaussianProcessRegressor

        return GaussianProcessRegressor(kernel=kernel, normalize_y=True, optimizer=None).fit(U, y)

    def _run(self) -> Batch:
        self._kernel = self._initial_kernel()
        self._n_fitted = 0  # points known at the last hyperparameter fit
        U0 = self._snap(self._latin_hypercube(self.pop_size))
        if self.x0 is not None:
            U0[0] = self._to_u(self.x0)
        Z = self._to_z(U0)
        F = yield Z
        self._fitness = F
        U_all, F_all = self._to_u(Z), F.copy()
        yield ITERATION_END
        for _ in range(self.max_iter):
            with threadpool_limits(1):  # small matrices: threaded BLAS only adds contention
                Z = self._to_z(self._batch(U_all, F_all))
            F = yield Z
            self._fitness = F
            U_all, F_all = np.vstack([U_all, self._to_u(Z)]), np.concatenate([F_all, F])
            yield ITERATION_END
