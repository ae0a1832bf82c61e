"""The naive reference of ``auv-mj bench``: the same closed-loop episode, written the plain way.

This is a slower implementation of *the same thing* as :func:`auv_mj.closedloop.run_episode` on the
MuJoCo plant, not a different model (``tests/test_bench.py`` checks that it reproduces the real
episode's trajectory). It differs from the real code only where the real code is engineered:

* **forces**: a per-call Python function run from MuJoCo's control callback at every integrator
  stage (through the plant's own dispatcher, in place of the numba hook, so that the episode steps
  exactly as :meth:`MujocoPlant.step` does; each is also a plain ``mujoco.set_mjcb_control``
  callback), one vehicle, instead of the numba kernel over a batch. One per hydrodynamic model
  kind, registered with :func:`register_naive` (:data:`NAIVE_FORCES`): ``healey_lienard``:
  :class:`NaiveForces` computes the forces of
  :func:`auv_mj.vehicle.hydrodynamics.hydrodynamic_force` as plain scalar Python (floats, a dict of
  coefficients, lists for the 6x6 matrices), with the added mass solved together with the dynamics
  exactly as :mod:`auv_mj.plant.kernel` does; ``remus100``:
  :class:`auv_mj.bench.naive_remus.NaiveRemusForces`, the equations of MSS ``remus100.m`` that
  :mod:`auv_mj.plant.remus_kernel` compiles;
* **MPC**: every step condenses the QP from scratch (powers of A, the Toeplitz matrix G, the Hessian
  and the linear term) and builds a new OSQP problem (``osqp.OSQP()`` + ``setup``), solves it cold
  with the real MPC's OSQP settings, and refines OSQP's iterate to the exact solution on its active
  set with a KKT check (the real MPC also returns the exact QP solution: its unconstrained shortcut
  or its refined OSQP iterate); instead of a persistent workspace, cached prediction matrices and the
  exact unconstrained shortcut.

Everything else is shared with the real plant: the MJCF batch model (one vehicle), its reset and
its state read-out (:class:`auv_mj.plant.mujoco_plant.MujocoPlant`, whose numba hook is detached),
the linear model of the MPC, the reference preview and the heading unwrapping of the adapter.
Supported options: the input box only (no rate bounds, soft state bounds, feedback noise or input
delay), a constant current; no health checks.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping

import mujoco
import numpy as np
import osqp
import scipy.sparse as sp

from auv_mj.bench.common import MUJOCO
from auv_mj.closedloop.options import (
    Controller,
    MPCOptions,
    PlantOptions,
    baseline_controller,
)
from auv_mj.control.mpc import DEFAULT_OSQP_SETTINGS
from auv_mj.closedloop.episode import mpc_model
from auv_mj.plant.model import rigid_mass_matrices
from auv_mj.plant.mujoco_plant import FORCE_HOOKS, MujocoPlant, trim_state
from auv_mj.scenarios import Scenario
from auv_mj.vehicle.constants import COEFFICIENTS, VehicleParams
from auv_mj.vehicle.frames import FLIP, FLIP6
from auv_mj.vehicle.hydrodynamics import Const, constant_row, strip_stations

__all__ = ["NAIVE_FORCES", "NaiveForces", "NaiveMPC", "NaiveTrace", "naive_episode",
           "register_naive"]

#: The naive force callback class of each hydrodynamic model kind: ``cls(plant, params,
#: current_ned)`` is a MuJoCo control callback ``(model, data)`` with a ``calls`` counter.
NAIVE_FORCES: dict[str, type] = {}


def register_naive(kind: str) -> Callable[[type], type]:
    """Class decorator: the naive force callback of the model kind ``kind``."""

    def wrap(cls: type) -> type:
        if kind in NAIVE_FORCES:
            raise ValueError(f"naive forces for {kind!r} are registered twice")
        NAIVE_FORCES[kind] = cls
        return cls

    return wrap


# ---- forces: plain scalar Python in MuJoCo's control callback ------------------------------------
def naive_hydrodynamic_force(u: float, v: float, w: float, p: float, q: float, r: float,
                             dr: float, ds: float, dbp: float, dbs: float, n_rpm: float,
                             c: Mapping[str, float], k: list[float], stations: list[float]
                             ) -> list[float]:
    """[X, Y, Z, K, M, N] (FRD, at CO) of :func:`auv_mj.vehicle.hydrodynamics.hydrodynamic_force`
    for relative velocities ``u..r``, actual fins ``dr..dbs`` (rad) and shaft speed (rpm)."""
    r2, r3, r4, r5 = k[Const.R2], k[Const.R3], k[Const.R4], k[Const.R5]
    x_h = (r2 * (c["Xvv"] * v * v + c["Xww"] * w * w)
           + r3 * (c["Xvr"] * v * r + c["Xwq"] * w * q + c["Xvp"] * v * p)
           + r4 * (c["Xqq"] * q * q + c["Xrr"] * r * r + c["Xpr"] * p * r + c["Xpp"] * p * p))
    y_h = (r2 * (c["Yv"] * u * v + c["Yvw"] * v * w)
           + r3 * (c["Yp"] * u * p + c["Yr"] * u * r + c["Yvq"] * v * q
                   + c["Ywp"] * w * p + c["Ywr"] * w * r)
           + r4 * (c["Ypq"] * p * q + c["Yqr"] * q * r))
    z_h = (r2 * (c["Zw"] * w * u + c["Zvv"] * v * v)
           + r3 * (c["Zq"] * u * q + c["Zvp"] * v * p + c["Zvr"] * v * r)
           + r4 * (c["Zpp"] * p * p + c["Zpr"] * p * r + c["Zrr"] * r * r))
    k_h = (r3 * (c["Kv"] * u * v + c["Kvw"] * v * w)
           + r4 * (c["Kp"] * u * p + c["Kr"] * u * r + c["Kvq"] * v * q
                   + c["Kwp"] * w * p + c["Kwr"] * w * r)
           + r5 * (c["Kpq"] * p * q + c["Kqr"] * q * r))
    m_h = (r3 * (c["Muw"] * u * w + c["Mvv"] * v * v)
           + r4 * (c["Muq"] * u * q + c["Mvp"] * v * p + c["Mvr"] * v * r)
           + r5 * (c["Mpp"] * p * p + c["Mpr"] * p * r + c["Mrr"] * r * r))
    n_h = (r3 * (c["Nv"] * u * v + c["Nvw"] * v * w)
           + r4 * (c["Np"] * u * p + c["Nr"] * u * r + c["Nvq"] * v * q
                   + c["Nwp"] * w * p + c["Nwr"] * w * r)
           + r5 * (c["Npq"] * p * q + c["Nqr"] * q * r))

    # propeller: Xprop and eps
    n_p = n_rpm * (2.0 * math.pi / 60.0)
    sign_u = -1.0 if u < 0.0 else 1.0
    u_g = sign_u * max(abs(u), k[Const.U_GUARD])
    prop = k[Const.PROP_RATIO] * n_p / u_g
    prop_sq = abs(prop) * prop
    x_prop = k[Const.CD0] * (prop_sq - 1.0)
    ct = k[Const.CT_GAIN] * prop_sq
    sign_n = (n_p > 0.0) - (n_p < 0.0)
    eps = -1.0 + sign_n * sign_u * (math.sqrt(abs(ct) + 1.0) - 1.0) / k[Const.EPS_DEN]

    uu = u * u
    tau1 = (r3 * (c["Xrdr"] * u * r * dr
                  + (c["Xqds"] * ds + c["Xqdb2"] * dbp + c["Xqdb2"] * dbs) * u * q)
            + r2 * (c["Xvdr"] * u * v * dr
                    + (c["Xwds"] * ds + c["Xwdb2"] * dbs + c["Xwdb2"] * dbp) * u * w
                    + (c["Xdsds"] * ds * ds + c["Xdrdr"] * dr * dr) * uu)
            + r3 * c["Xqdsn"] * u * q * ds * eps
            + r2 * (c["Xwdsn"] * u * w * ds + c["Xdsdsn"] * uu * ds * ds) * eps
            + r2 * uu * x_prop)
    tau2 = r2 * c["Ydr"] * uu * dr
    tau3 = (r2 * uu * (c["Zds"] * ds + c["Zdb2"] * dbs + c["Zdb2"] * dbp)
            + r3 * c["Zqn"] * u * q * eps
            + r2 * (c["Zwn"] * u * w + c["Zdsn"] * uu * ds) * eps)
    tau4 = (r4 * c["Kpn"] * u * p * eps + r3 * uu * u * c["Kprop"]
            + r3 * uu * (c["Kdb2"] * dbp + c["Kdb2"] * dbs))
    tau5 = (r4 * c["Mqn"] * u * q * eps
            + r3 * (c["Mwn"] * w * u + c["Mdsn"] * uu * ds) * eps
            + r3 * uu * (c["Mds"] * ds + c["Mdb2"] * dbp + c["Mdb2"] * dbs))
    tau6 = r3 * uu * c["Nprop"] + r3 * uu * c["Ndr"] * dr

    # cross-flow drag, strip theory
    cy = cz = cm = cn = 0.0
    for x in stations:
        vy = v + x * r
        wz = w - x * q
        ucf = math.sqrt(vy * vy + wz * wz) + 1e-6
        g = (k[Const.CDY_H] * vy * vy + k[Const.CDZ_B] * wz * wz) / ucf
        cy += g * vy
        cz += g * wz
        cm += g * (w + x * q) * x
        cn += g * vy * x
    h = k[Const.HALF_RHO_DX]
    return [x_h + tau1, y_h + tau2 - h * cy, z_h + tau3 - h * cz, k_h + tau4,
            m_h + tau5 - h * cm, n_h + tau6 - h * cn]


def _matvec(m: list[list[float]], x: list[float]) -> list[float]:
    return [sum(m[a][b] * x[b] for b in range(6)) for a in range(6)]


@register_naive("healey_lienard")
class NaiveForces:
    """MuJoCo control callback ``(model, data)`` for one vehicle of a MuJoCo plant: hydrodynamics,
    buoyancy at the CB and the implicit added mass (as :func:`auv_mj.plant.kernel.
    apply_vehicle_forces`), in plain Python."""

    def __init__(self, plant: MujocoPlant, params: VehicleParams,
                 current_ned: tuple[float, float, float] = (0.0, 0.0, 0.0)):
        if plant.n_vehicles != 1:
            raise ValueError("the naive force callback drives one vehicle")
        layout = plant.layout
        self.body, self.dof, self.act = int(layout.body[0]), int(layout.dof[0]), int(layout.act[0])
        self.c = {name: params.coeff(name) for name in COEFFICIENTS}
        self.k = [float(x) for x in constant_row(params)]
        self.stations = [float(x) for x in strip_stations(params)]
        m_rb = rigid_mass_matrices(plant.model, layout)[0]
        m_a = params.added_mass_matrix() * np.outer(FLIP6, FLIP6)
        self.m_rb, self.m_a = m_rb.tolist(), m_a.tolist()
        self.m_inv = np.linalg.inv(m_rb + m_a).tolist()
        self.buoyancy = float(params.buoyancy)
        self.r_b = (FLIP * np.asarray(params.r_b, dtype=float)).tolist()
        self.current = (np.asarray(current_ned, dtype=float) * FLIP).tolist()  # NWU
        self.calls = 0

    def __call__(self, model: mujoco.MjModel, data: mujoco.MjData) -> None:
        self.calls += 1
        d0, a0 = self.dof, self.act
        rot = data.xmat[self.body].tolist()  # row-major R_world_body (NWU <- FLU)
        vw0, vw1, vw2, om0, om1, om2 = data.qvel[d0:d0 + 6].tolist()
        bias = data.qfrc_bias[d0:d0 + 6].tolist()
        dr, ds, dbp, dbs, n_rpm = data.act[a0:a0 + 5].tolist()
        # body-frame (FLU) velocity and current
        vb0 = rot[0] * vw0 + rot[3] * vw1 + rot[6] * vw2
        vb1 = rot[1] * vw0 + rot[4] * vw1 + rot[7] * vw2
        vb2 = rot[2] * vw0 + rot[5] * vw1 + rot[8] * vw2
        cw0, cw1, cw2 = self.current
        vc0 = rot[0] * cw0 + rot[3] * cw1 + rot[6] * cw2
        vc1 = rot[1] * cw0 + rot[4] * cw1 + rot[7] * cw2
        vc2 = rot[2] * cw0 + rot[5] * cw1 + rot[8] * cw2
        # hydrodynamics in FRD on the velocity relative to the water
        f = naive_hydrodynamic_force(vb0 - vc0, -(vb1 - vc1), -(vb2 - vc2), om0, -om1, -om2,
                                     dr, ds, dbp, dbs, n_rpm, self.c, self.k, self.stations)
        # back to FLU, plus buoyancy (world +z) at the CB
        bf = self.buoyancy
        fb0, fb1, fb2 = bf * rot[6], bf * rot[7], bf * rot[8]
        rb0, rb1, rb2 = self.r_b
        tau = [f[0] + fb0, -f[1] + fb1, -f[2] + fb2,
               f[3] + (rb1 * fb2 - rb2 * fb1),
               -f[4] + (rb2 * fb0 - rb0 * fb2),
               -f[5] + (rb0 * fb1 - rb1 * fb0)]
        # body-frame bias b = T qfrc_bias - M_RB c, c = [-omega x v_b, 0]
        cvec = [-(om1 * vb2 - om2 * vb1), -(om2 * vb0 - om0 * vb2), -(om0 * vb1 - om1 * vb0),
                0.0, 0.0, 0.0]
        mc = _matvec(self.m_rb, cvec)
        b_body = [rot[0] * bias[0] + rot[3] * bias[1] + rot[6] * bias[2],
                  rot[1] * bias[0] + rot[4] * bias[1] + rot[7] * bias[2],
                  rot[2] * bias[0] + rot[5] * bias[1] + rot[8] * bias[2],
                  bias[3], bias[4], bias[5]]
        # current: nu_r_dot = nu_dot + a_c, a_c = [omega x v_c, 0]
        a_c = [om1 * vc2 - om2 * vc1, om2 * vc0 - om0 * vc2, om0 * vc1 - om1 * vc0, 0.0, 0.0, 0.0]
        ma_c = _matvec(self.m_a, a_c)
        rhs = [tau[a] - (b_body[a] - mc[a]) - ma_c[a] for a in range(6)]
        nud = _matvec(self.m_inv, rhs)
        nud = [nud[a] + a_c[a] for a in range(6)]
        ma_nud = _matvec(self.m_a, nud)
        wr = [tau[a] - ma_nud[a] for a in range(6)]
        # generalised force: world-frame force, body-frame moment
        data.qfrc_applied[d0:d0 + 6] = [
            rot[0] * wr[0] + rot[1] * wr[1] + rot[2] * wr[2],
            rot[3] * wr[0] + rot[4] * wr[1] + rot[5] * wr[2],
            rot[6] * wr[0] + rot[7] * wr[1] + rot[8] * wr[2],
            wr[3], wr[4], wr[5]]


class _CallbackHook:
    """What the plant's callback dispatcher calls (no arguments) for one plant's MjData."""

    __slots__ = ("__weakref__", "data", "forces", "model")

    def __init__(self, forces: NaiveForces, model: mujoco.MjModel, data: mujoco.MjData):
        self.forces, self.model, self.data = forces, model, data

    def __call__(self) -> None:
        self.forces(self.model, self.data)


# ---- MPC: the QP condensed and set up from scratch every step ------------------------------------
class NaiveMPC:
    """The MPC of :class:`auv_mj.control.mpc.MPC` (input box only), rebuilt every step.

    :meth:`solve` condenses the QP (``X = F x + G U``; ``P = 2 (G'QG + R)``,
    ``q = 2 G'Q (F x - Xref)``), sets up a fresh OSQP problem with the real MPC's settings, solves it
    from zero and refines the iterate to the exact minimiser on its active set (kept only if it passes
    the KKT sign and feasibility checks). On an OSQP failure it holds the previous input.
    """

    def __init__(self, ad: np.ndarray, bd: np.ndarray, q: tuple[float, ...], r: tuple[float, ...],
                 horizon: int, u_min: float, u_max: float,
                 settings: Mapping[str, object] | None = None):
        self.ad = np.asarray(ad, dtype=float)
        self.bd = np.asarray(bd, dtype=float).reshape(self.ad.shape[0], -1)
        if self.bd.shape[1] != 1:
            raise ValueError("the naive MPC has one input")
        self.q = np.asarray(q, dtype=float)
        self.r = float(np.asarray(r, dtype=float).reshape(-1)[0])
        self.horizon = int(horizon)
        self.u_min, self.u_max = float(u_min), float(u_max)
        self.settings = {**DEFAULT_OSQP_SETTINGS, **(settings or {})}
        self.u_prev = 0.0
        self.n_solves = 0
        self.n_refined = 0
        self.n_failed = 0

    def condense(self) -> tuple[np.ndarray, np.ndarray]:
        """(F, G) of the horizon, built from scratch."""
        a, b, n = self.ad, self.bd, self.horizon
        nx = a.shape[0]
        powers = [np.eye(nx)]
        for _ in range(n):
            powers.append(a @ powers[-1])
        F = np.vstack(powers[1:])
        G = np.zeros((n * nx, n))
        for j in range(n):
            for i in range(j + 1):
                G[j * nx:(j + 1) * nx, i] = (powers[j - i] @ b)[:, 0]
        return F, G

    def solve(self, x: np.ndarray, x_ref: np.ndarray) -> float:
        """u_k for the measured state ``x`` (nx,) and the preview ``x_ref`` (Np, nx)."""
        self.n_solves += 1
        n = self.horizon
        F, G = self.condense()
        qbar = np.tile(self.q, n)
        gtq = G.T * qbar
        hess = 2.0 * (gtq @ G + self.r * np.eye(n))
        hess = 0.5 * (hess + hess.T)
        lin = 2.0 * gtq @ (F @ np.asarray(x, dtype=float) - np.asarray(x_ref, dtype=float).ravel())
        solver = osqp.OSQP()
        solver.setup(sp.csc_matrix(np.triu(hess)), lin, sp.identity(n, format="csc"),
                     np.full(n, self.u_min), np.full(n, self.u_max), **self.settings)
        res = solver.solve(raise_error=False)
        if res.info.status_val not in (osqp.SolverStatus.OSQP_SOLVED,
                                       osqp.SolverStatus.OSQP_SOLVED_INACCURATE) or res.x is None:
            self.n_failed += 1
            return self.u_prev
        z = np.asarray(res.x, dtype=float)
        refined = self._refine(hess, lin, z, np.asarray(res.y, dtype=float))
        if refined is not None:
            z = refined
            self.n_refined += 1
        self.u_prev = min(max(float(z[0]), self.u_min), self.u_max)
        return self.u_prev

    def _refine(self, hess: np.ndarray, lin: np.ndarray, z: np.ndarray, y: np.ndarray
                ) -> np.ndarray | None:
        """Exact minimiser with the bounds OSQP found active held, or None if it fails the KKT."""
        span = self.u_max - self.u_min
        tol = 1e-7 * max(1.0, span)
        ytol = 1e-9 * max(1.0, float(np.abs(lin).max(initial=0.0)))
        upper = (y > ytol) | (z >= self.u_max - tol)
        lower = ((y < -ytol) | (z <= self.u_min + tol)) & ~upper
        fixed = upper | lower
        out = np.where(upper, self.u_max, np.where(lower, self.u_min, 0.0))
        free = ~fixed
        if free.any():
            rhs = -(lin[free] + hess[np.ix_(free, fixed)] @ out[fixed])
            try:
                out[free] = np.linalg.solve(hess[np.ix_(free, free)], rhs)
            except np.linalg.LinAlgError:
                return None
        grad = hess @ out + lin  # multiplier of a held bound: -grad
        feas = 1e-9 * max(1.0, span)
        if (out[free] > self.u_max + feas).any() or (out[free] < self.u_min - feas).any():
            return None
        gtol = 1e-9 * max(1.0, float(np.abs(lin).max(initial=0.0)))
        if (grad[upper] > gtol).any() or (grad[lower] < -gtol).any():
            return None
        return out


def naive_forces(kind: str) -> type:
    """The naive force callback class of the model kind ``kind`` (:data:`NAIVE_FORCES`)."""
    try:
        return NAIVE_FORCES[kind]
    except KeyError:
        raise ValueError(f"no naive forces for the hydrodynamic model {kind!r}; "
                         f"registered: {sorted(NAIVE_FORCES)}") from None


# ---- the episode --------------------------------------------------------------------------------
@dataclasses.dataclass
class NaiveTrace:
    """What a naive episode recorded at the samples k = 0..K-1 (before each step's command)."""

    t: np.ndarray
    pose: np.ndarray  # (K, 6) NED x, y, z, phi, theta, psi (psi unwrapped)
    nu: np.ndarray  # (K, 6) FRD body velocities
    actuators: np.ndarray  # (K, n_act) actual fins (rad) and shaft speed (rpm, last)
    states: dict[str, np.ndarray]  # per plane, the MPC's states (K, nx)
    command: dict[str, np.ndarray]  # per plane, u_k (K,)
    force_calls: int
    mpc_solves: int


def naive_episode(scenario: Scenario, controller: Controller | None = None, *,
                  plant: PlantOptions = MUJOCO, mpc: MPCOptions | None = None) -> NaiveTrace:
    """One closed-loop episode on the MuJoCo plant, the naive way (see the module docstring).

    Same semantics as :func:`auv_mj.closedloop.run_episode` with ``plant.kind == "mujoco"``.
    """
    mpc = mpc or MPCOptions()
    controller = controller or baseline_controller(scenario)
    if mpc.du_max_rad is not None or mpc.state_bounds:
        raise ValueError("the naive MPC supports the input box only")
    if plant.feedback_noise or plant.input_delay_steps:
        raise ValueError("the naive episode has no feedback noise or input delay")
    params = plant.vehicle()
    rpm = params.rpm_for_speed(scenario.speed)
    if rpm > params.rpm_limit:
        raise ValueError(f"{scenario.speed} m/s needs {rpm:.0f} rpm > limit {params.rpm_limit:g}")
    substeps = round(scenario.ts / plant.timestep)
    model_speed = float(scenario.speed if mpc.model_speed is None else mpc.model_speed)
    planes = scenario.planes
    mpcs = {}
    for p in planes:
        lm = mpc_model(p, model_speed, mpc.model_method, scenario.ts, plant.asset)
        g = controller.gains[p]
        mpcs[p] = NaiveMPC(lm.Ad, lm.Bd, g.q, g.r, g.horizon, -mpc.fin_limit_rad,
                           mpc.fin_limit_rad, mpc.osqp)

    vehicle = MujocoPlant(params, timestep=plant.timestep, current_ned=plant.current_ned,
                          vehicle=plant.asset)
    vehicle.close()  # detach the numba kernel: the naive callback applies every force
    forces = naive_forces(vehicle.vehicle.model)(vehicle, params, plant.current_ned)
    nu0, eta0, acts0 = trim_state(params, scenario.speed, depth=scenario.depth0,
                                  heading=scenario.heading0, vehicle=vehicle.vehicle)
    acts0 = acts0.copy()
    acts0[-1] = rpm
    vehicle.reset(nu0, eta0, acts0)
    vehicle.set_command(np.zeros(vehicle.n_fins), rpm)

    k_total = scenario.n_steps
    max_h = max(m.horizon for m in mpcs.values())
    t_ref = np.arange(k_total + max_h + 1) * scenario.ts
    refs = {p: scenario.loop(p).reference_states(t_ref) for p in planes}
    pose = np.empty((k_total, 6))
    nu = np.empty((k_total, 6))
    acts = np.empty((k_total, len(acts0)))
    states = {p: np.empty((k_total, len(refs[p][0]))) for p in planes}
    command = {p: np.empty(k_total) for p in planes}
    fins = np.zeros(vehicle.n_fins)
    fin_of_plane = {p: vehicle.vehicle.fins(p)[0] for p in planes}  # the fin each loop commands
    s = vehicle.state()
    psi = float(s.eta[0, 5])
    # The plant's own control-callback dispatcher calls the naive forces at every integrator stage
    # (the numba hook is detached), so the naive episode steps exactly as MujocoPlant.step does.
    hook = _CallbackHook(forces, vehicle.model, vehicle.data)
    FORCE_HOOKS[id(vehicle.data)] = hook
    try:
        for k in range(k_total):
            pose[k, :5] = s.eta[0, :5]
            pose[k, 5] = psi
            nu[k] = s.nu[0]
            acts[k] = s.actuators[0]
            for p in planes:
                if p == "steering":
                    x = np.array([s.nu[0, 1], s.nu[0, 5], psi])
                else:
                    x = np.array([s.nu[0, 2], s.nu[0, 4], s.eta[0, 4], s.eta[0, 2]])
                h = mpcs[p].horizon
                u = mpcs[p].solve(x, refs[p][k + 1:k + 1 + h])
                states[p][k] = x
                command[p][k] = u
                fins[fin_of_plane[p]] = u
            vehicle.set_command(fins)
            vehicle.step(substeps)
            new = vehicle.state()
            psi += (float(new.eta[0, 5]) - float(s.eta[0, 5]) + math.pi) % (2 * math.pi) - math.pi
            s = new
    finally:
        vehicle.close()
    return NaiveTrace(t=scenario.times, pose=pose, nu=nu, actuators=acts, states=states,
                      command=command, force_calls=forces.calls,
                      mpc_solves=sum(x.n_solves for x in mpcs.values()))
