"""The MuJoCo plant against an independent ODE integration of the same equations.

``reference_model.py`` shares no code with the plant: full 6x6 mass matrix, the reference's
X_h..N_h with their rigid-body terms, restoring from weight and buoyancy, scipy DOP853 at 1e-10.
Tolerances (issue 2): positions within 0.5% of the distance travelled, angles within 0.2 deg,
velocities within 1%.
"""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest
import reference_model as ref

from auv_mj.plant.mujoco_plant import MujocoPlant, trim_state
from auv_mj.vehicle.constants import NPS_AUV_II

RPM_DESIGN = NPS_AUV_II.rpm_for_speed(1.8288)
D = math.radians
TS = 0.1

MANOEUVRES = {
    "rudder_step": (1.8288, 1500.0, lambda t: [D(10), 0, 0, 0, RPM_DESIGN]),
    "stern_plane_step": (1.8288, 1500.0, lambda t: [0, D(5), 0, 0, RPM_DESIGN]),
    "combined_sinusoids": (1.8288, 1500.0, lambda t: [
        D(15) * math.sin(2 * math.pi * t / 20), D(8) * math.sin(2 * math.pi * t / 15 + 1),
        D(10) * math.sin(2 * math.pi * t / 12), D(-6) * math.sin(2 * math.pi * t / 9), RPM_DESIGN]),
    "propeller_change_with_rudder": (1.8288, 1500.0, lambda t: [
        D(-8), 0, 0, 0, RPM_DESIGN if t < 5 else 1000.0]),
    "paper_speed_5mps": (5.0, 4500.0, lambda t: [D(5), D(-3), 0, 0, NPS_AUV_II.rpm_for_speed(5.0)]),
}


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def run_plant(command, u0, rpm_limit, t_end, timestep):
    params = dataclasses.replace(NPS_AUV_II, rpm_limit=rpm_limit)
    plant = MujocoPlant(params, timestep=timestep)
    nu, eta, acts = trim_state(params, u0, depth=20.0)
    plant.reset(nu, eta, acts)
    n = int(round(t_end / TS))
    out = np.empty((n + 1, 17))
    out[0] = plant.state().as_array()[0]
    sub = int(round(TS / timestep))
    for k in range(n):
        c = command(k * TS)
        plant.set_command(c[:4], c[4])
        plant.step(sub)
        out[k + 1] = plant.state().as_array()[0]
    return out, plant.warning_counts()


def errors(x_plant, x_ref):
    dist = np.sum(np.linalg.norm(np.diff(x_ref[:, 6:9], axis=0), axis=1))
    pos = np.abs(x_plant[:, 6:9] - x_ref[:, 6:9]).max() / dist
    ang = np.rad2deg(np.abs(_wrap(x_plant[:, 9:12] - x_ref[:, 9:12])).max())
    speed = np.abs(x_ref[:, 0]).max()
    vel = np.abs(x_plant[:, 0:3] - x_ref[:, 0:3]).max() / speed
    rates = np.abs(x_plant[:, 3:6] - x_ref[:, 3:6]).max() / max(np.abs(x_ref[:, 3:6]).max(), 1e-3)
    return pos, ang, vel, rates


@pytest.mark.parametrize("name", sorted(MANOEUVRES))
def test_plant_matches_independent_ode(name):
    u0, rpm_limit, command = MANOEUVRES[name]
    params = dataclasses.replace(NPS_AUV_II, rpm_limit=rpm_limit)
    nu, eta, acts = trim_state(params, u0, depth=20.0)
    t_ref, x_ref = ref.simulate(np.concatenate([nu, eta, acts]), command, 40.0, ts=TS,
                                rpm_limit=rpm_limit)
    x_plant, warnings = run_plant(command, u0, rpm_limit, 40.0, timestep=0.05)
    assert not warnings
    pos, ang, vel, rates = errors(x_plant, x_ref)
    assert pos < 0.005, f"position error {pos:.2e} of the distance travelled"
    assert ang < 0.2, f"angle error {ang:.2e} deg"
    assert vel < 0.01, f"velocity error {vel:.2e}"
    assert rates < 0.01, f"angular-rate error {rates:.2e}"
    # the manoeuvre really manoeuvres (not a trivially straight run)
    assert np.abs(x_ref[:, 3:6]).max() > 1e-3


def test_plant_is_far_tighter_than_the_tolerance_at_the_default_step():
    """Measured margins (quoted in the README): at 0.05 s the errors are ~1e-4 of the tolerances."""
    u0, rpm_limit, command = MANOEUVRES["combined_sinusoids"]
    nu, eta, acts = trim_state(NPS_AUV_II, u0, depth=20.0)
    _, x_ref = ref.simulate(np.concatenate([nu, eta, acts]), command, 40.0, ts=TS)
    x_plant, _ = run_plant(command, u0, rpm_limit, 40.0, timestep=0.05)
    pos, ang, vel, _ = errors(x_plant, x_ref)
    assert pos < 1e-5 and ang < 1e-2 and vel < 1e-4
