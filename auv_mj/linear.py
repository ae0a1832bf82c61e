"""Decoupled linear steering and diving models of the NPS AUV II, and their discretisation.

Two ways to obtain the continuous-time model ``x_dot = A x + B delta`` about straight level flight at
surge speed ``U`` (reference section 8):

* ``analytic``: the reference's closed-form decoupled models (``prop = 1``, ``eps = 0``, ``xG = 0``);
* ``numeric``: central finite differences of the full nonlinear plant that MuJoCo integrates
  (:class:`~auv_mj.plant.mujoco_plant.MujocoPlant`: accelerations from ``mj_forward``, so every
  coupling through the full 6x6 inverse mass matrix is included), reduced to the same states.

States and input (SI, rad):

* steering: ``x = [v, r, psi]``, input ``delta_r``;
* diving: ``x = [w, q, theta, z]``, input ``delta_s``, with NED depth ``z``: ``z_dot = w - U theta``
  (nose-up pitch makes the vehicle rise). The seed paper writes ``w + u theta``; the physical sign is
  used here, the A/B structure is the paper's.

:meth:`LinearModel.discretize` gives the zero-order-hold ``x_{k+1} = Ad x_k + Bd u_k``.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable, Mapping
from types import MappingProxyType

import numpy as np
from scipy.linalg import expm

from auv_mj.errors import InputError
from auv_mj.plant.mujoco_plant import MujocoPlant, trim_state
from auv_mj.vehicle.constants import VehicleParams
from auv_mj.vehicle.frames import euler_rates
from auv_mj.vehicle.loader import Vehicle, load

STEERING_STATES = ("v", "r", "psi")
DIVING_STATES = ("w", "q", "theta", "z")


@dataclasses.dataclass(frozen=True)
class LinearModel:
    """A continuous linear model, optionally with its ZOH discretisation at sample time ``ts``."""

    plane: str
    states: tuple[str, ...]
    input: str
    speed: float
    method: str
    A: np.ndarray
    B: np.ndarray
    ts: float | None = None
    Ad: np.ndarray | None = None
    Bd: np.ndarray | None = None

    @property
    def n_states(self) -> int:
        return len(self.states)

    def discretize(self, ts: float) -> LinearModel:
        """Zero-order-hold discretisation at sample time ``ts`` (s)."""
        if not ts > 0.0:
            raise ValueError(f"sample time must be positive, got {ts}")
        ad, bd = zoh(self.A, self.B, ts)
        return dataclasses.replace(self, ts=float(ts), Ad=ad, Bd=bd)

    def to_dict(self) -> dict:
        """JSON-ready form: states, input, A, B (and Ad, Bd, ts when discretised)."""
        out = {"plane": self.plane, "method": self.method, "speed": self.speed,
               "states": list(self.states), "input": self.input,
               "A": self.A.tolist(), "B": self.B.tolist()}
        if self.Ad is not None:
            out.update(ts=self.ts, Ad=self.Ad.tolist(), Bd=self.Bd.tolist())
        return out


def zoh(a: np.ndarray, b: np.ndarray, ts: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold discretisation via the matrix exponential of [[A, B], [0, 0]] ts."""
    n, m = b.shape
    aug = np.zeros((n + m, n + m))
    aug[:n, :n], aug[:n, n:] = a, b
    e = expm(aug * ts)
    return e[:n, :n], e[:n, n:]


# ---- analytic models (reference section 8) -------------------------------------------------------
def analytic_steering(params: VehicleParams, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Steering A (3x3), B (3x1) from the reference's closed form."""
    c, r2, r3, r4, r5, m, u = (params.coeff, params.scale(2), params.scale(3), params.scale(4),
                               params.scale(5), params.mass, speed)
    mass = np.array([[m - r3 * c("Yvdot"), -r4 * c("Yrdot")],
                     [-r4 * c("Nvdot"), params.iz - r5 * c("Nrdot")]])
    rhs = np.array([[r2 * c("Yv") * u, (r3 * c("Yr") - m) * u],
                    [r3 * c("Nv") * u, r4 * c("Nr") * u]])
    ctrl = np.array([r2 * c("Ydr") * u**2, r3 * c("Ndr") * u**2])
    a = np.zeros((3, 3))
    a[:2, :2] = np.linalg.solve(mass, rhs)
    a[2, 1] = 1.0
    b = np.zeros((3, 1))
    b[:2, 0] = np.linalg.solve(mass, ctrl)
    return a, b


def analytic_diving(params: VehicleParams, speed: float) -> tuple[np.ndarray, np.ndarray]:
    """Diving A (4x4), B (4x1) from the reference's closed form (NED depth, z_dot = w - U theta)."""
    c, r2, r3, r4, r5, m, u = (params.coeff, params.scale(2), params.scale(3), params.scale(4),
                               params.scale(5), params.mass, speed)
    z_g = params.r_g[2]
    mass = np.array([[m - r3 * c("Zwdot"), -r4 * c("Zqdot")],
                     [-r4 * c("Mwdot"), params.iy - r5 * c("Mqdot")]])
    rhs = np.array([[r2 * c("Zw") * u, (r3 * c("Zq") + m) * u, 0.0],
                    [r3 * c("Muw") * u, r4 * c("Muq") * u, -z_g * params.weight]])
    ctrl = np.array([r2 * c("Zds") * u**2, r3 * c("Mds") * u**2])
    a = np.zeros((4, 4))
    a[:2, :3] = np.linalg.solve(mass, rhs)
    a[2, 1] = 1.0
    a[3, 0], a[3, 2] = 1.0, -speed
    b = np.zeros((4, 1))
    b[:2, 0] = np.linalg.solve(mass, ctrl)
    return a, b


# ---- numeric models: finite differences of the MuJoCo plant ---------------------------------------
# For each plane: which entries of the full state (nu 0-5, eta 6-11) the reduced states are, which
# the input is the vehicle's fin of that plane.
_FULL_INDEX = {"steering": (1, 5, 11), "diving": (2, 4, 10, 8)}


def _reduced_rates(plane: str, nu_dot: np.ndarray, nu: np.ndarray, eta: np.ndarray,
                   rot: np.ndarray) -> np.ndarray:
    """Time derivatives of the reduced states for a batch (N, n_states)."""
    euler_dot = euler_rates(eta[:, 3:], nu[:, 3:])
    pos_dot = np.einsum("nij,nj->ni", rot, nu[:, :3])
    if plane == "steering":
        return np.stack([nu_dot[:, 1], nu_dot[:, 5], euler_dot[:, 2]], axis=1)
    return np.stack([nu_dot[:, 2], nu_dot[:, 4], euler_dot[:, 1], pos_dot[:, 2]], axis=1)


def numeric_model(plane: str, params: VehicleParams, speed: float, step: float = 1e-5, *,
                  vehicle: Vehicle | None = None) -> tuple[np.ndarray, np.ndarray]:
    """A, B by central differences of the nonlinear MuJoCo plant about straight level flight.

    All ``2 (n + 1)`` perturbed states are evaluated at once, as one batch of vehicles of
    ``vehicle`` (its MJCF and force kernel; default the NPS AUV II) with the parameters ``params``.
    """
    idx = _FULL_INDEX[plane]
    n = len(idx)
    fin = (load() if vehicle is None else vehicle).fins(plane)[0]
    p = dataclasses.replace(params, rpm_limit=params.raised_rpm_limit(speed))  # trim reachable
    nu0, eta0, act0 = trim_state(p, speed, depth=20.0, vehicle=vehicle)
    full0 = np.concatenate([nu0, eta0])
    n_cases = 2 * (n + 1)
    full = np.tile(full0, (n_cases, 1))
    acts = np.tile(act0, (n_cases, 1))
    for k in range(n + 1):
        for s, sign in enumerate((1.0, -1.0)):
            row = 2 * k + s
            if k < n:
                full[row, idx[k]] += sign * step
            else:
                acts[row, fin] += sign * step
    plant = MujocoPlant(p, n_cases, vehicle=vehicle)
    plant.reset(full[:, :6], full[:, 6:], acts)
    nu_dot = plant.accelerations()
    state = plant.state()
    rates = _reduced_rates(plane, nu_dot, state.nu, state.eta, plant.rotations_ned())
    plant.close()
    jac = (rates[0::2] - rates[1::2]) / (2.0 * step)  # (n + 1, n): row k = d rates / d var k
    a = jac[:n].T.copy()
    b = jac[n:].T.copy()
    return a, b


_ANALYTIC: Mapping[str, Callable[[VehicleParams, float], tuple[np.ndarray, np.ndarray]]] = (
    MappingProxyType({"steering": analytic_steering, "diving": analytic_diving}))
_STATES = MappingProxyType({"steering": STEERING_STATES, "diving": DIVING_STATES})
_INPUTS = MappingProxyType({"steering": "delta_r", "diving": "delta_s"})
_METHODS: Mapping[str, Callable[..., tuple[np.ndarray, np.ndarray]]] = (
    MappingProxyType({
        "analytic": lambda plane, params, speed, vehicle: _ANALYTIC[plane](params, speed),
        "numeric": lambda plane, params, speed, vehicle: numeric_model(plane, params, speed,
                                                                        vehicle=vehicle),
    }))
PLANES = tuple(_STATES)
METHODS = tuple(_METHODS)


def default_method(vehicle: Vehicle | None = None) -> str:
    """``"analytic"`` where the vehicle's model kind has a closed form (default vehicle: the NPS
    AUV II, which has), ``"numeric"`` otherwise."""
    return "analytic" if vehicle is None or vehicle.kind.analytic_linear else "numeric"


def linear_model(plane: str, speed: float, *, params: VehicleParams | None = None,
                 method: str = "analytic", ts: float | None = None,
                 vehicle: Vehicle | None = None) -> LinearModel:
    """The linear ``plane`` model (``"steering"`` or ``"diving"``) at surge ``speed`` (m/s).

    ``method`` is ``"analytic"`` or ``"numeric"``; with ``ts`` (s) the ZOH discretisation is included.
    ``vehicle`` (default: the NPS AUV II) with ``params`` (default: its own). The analytic closed
    form is the ``healey_lienard`` model's (``vehicle.kind.analytic_linear``); other model kinds
    take the numeric linearisation (:func:`default_method`).
    """
    if plane not in _STATES:
        raise ValueError(f"unknown plane {plane!r}; expected one of {list(PLANES)}")
    if method not in _METHODS:
        raise ValueError(f"unknown method {method!r}; expected one of {list(METHODS)}")
    if not (np.isfinite(speed) and speed > 0.0):
        raise ValueError(f"surge speed must be positive, got {speed}")
    if params is None:
        params = load().params if vehicle is None else vehicle.params
    if method == "analytic" and default_method(vehicle) == "numeric":
        raise InputError(f"vehicle {vehicle.name}: the {vehicle.model} model has no closed-form "
                         f"linear model; use the numeric method")
    a, b = _METHODS[method](plane, params, float(speed), vehicle)
    model = LinearModel(plane=plane, states=_STATES[plane], input=_INPUTS[plane],
                        speed=float(speed), method=method, A=a, B=b)
    return model if ts is None else model.discretize(ts)
