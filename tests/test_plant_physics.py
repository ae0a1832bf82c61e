"""Physics checks of the MuJoCo plant: steady speed, equilibrium, restoring, limits, current, batch."""

from __future__ import annotations

import dataclasses
import math

import numpy as np
import pytest

from auv_mj.plant.mujoco_plant import MujocoPlant, trim_state
from auv_mj.vehicle.constants import NPS_AUV_II

U0 = 1.8288


def run(plant, seconds, fins=None, rpm=None, record=False):
    """Step a plant in 0.1 s control steps; optionally return the states of each step."""
    if fins is not None or rpm is not None:
        plant.set_command(fins, rpm)
    sub = int(round(0.1 / plant.timestep))
    states = []
    for _ in range(int(round(seconds / 0.1))):
        plant.step(sub)
        if record:
            states.append(plant.state().as_array())
    return np.array(states) if record else None


@pytest.mark.parametrize("rpm", [800.0, 1200.0, 1500.0])
def test_steady_speed_is_proportional_to_rpm(rpm):
    plant = MujocoPlant(NPS_AUV_II)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    plant.reset(nu, eta, acts)
    run(plant, 300.0, fins=np.zeros(4), rpm=rpm)
    u = plant.state().nu[0, 0]
    assert abs(u - 1.2566e-3 * rpm) / (1.2566e-3 * rpm) < 0.005
    assert not plant.warning_counts()


def test_trim_holds_depth_and_heading():
    plant = MujocoPlant(NPS_AUV_II)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    plant.reset(nu, eta, acts)
    run(plant, 60.0, fins=np.zeros(4), rpm=acts[4])
    s = plant.state()
    assert abs(s.eta[0, 2] - 20.0) < 0.01  # depth drift < 1 cm
    assert abs(s.eta[0, 1]) < 0.01  # no lateral drift
    assert abs(s.eta[0, 0] - U0 * 60.0) < 0.01
    assert np.abs(s.eta[0, 3:]).max() < 1e-6
    assert not plant.warning_counts()


def test_roll_and_pitch_return_to_level():
    plant = MujocoPlant(NPS_AUV_II)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    eta = eta.copy()
    eta[3], eta[4] = math.radians(15.0), math.radians(-8.0)
    nu = nu.copy()
    nu[3] = 0.1  # and a roll rate kick
    plant.reset(nu, eta, acts)
    states = run(plant, 150.0, fins=np.zeros(4), rpm=acts[4], record=True)
    phi, theta = states[:, 0, 9], states[:, 0, 10]
    # roll is well damped (seconds); the slowest pitch mode at 1.83 m/s has a ~20 s time constant
    assert np.abs(phi[-1000:]).max() < math.radians(0.01)
    assert np.abs(theta[-100:]).max() < math.radians(0.05)
    assert np.abs(phi).max() > math.radians(10)  # it was disturbed
    assert not plant.warning_counts()


def test_actuators_never_exceed_their_limits():
    params = NPS_AUV_II
    plant = MujocoPlant(params)
    nu, eta, acts = trim_state(params, U0, depth=20.0)
    plant.reset(nu, eta, acts)
    over = np.array([math.radians(40), -math.radians(35), math.radians(90), -1.0])
    states = run(plant, 5.0, fins=over, rpm=3000.0, record=True)
    fins, rpm = states[:, 0, 12:16], states[:, 0, 16]
    assert np.abs(fins).max() <= params.fin_limit_rad + 1e-12
    assert rpm.max() <= params.rpm_limit + 1e-9
    np.testing.assert_allclose(np.abs(fins[-1]), params.fin_limit_rad, rtol=1e-3)
    assert abs(rpm[-1] - params.rpm_limit) < 1.0
    # first-order lag: after one time constant 63% of the step
    plant.reset(nu, eta, acts)
    plant.set_command([0.1, 0, 0, 0], acts[4])
    plant.step(int(round(0.1 / plant.timestep)))
    assert abs(plant.state().actuators[0, 0] - 0.1 * (1 - math.exp(-1))) < 1e-4


def test_raised_propeller_limit_allows_the_paper_speed():
    params = dataclasses.replace(NPS_AUV_II, rpm_limit=4500.0)
    plant = MujocoPlant(params)
    nu, eta, acts = trim_state(params, 5.0, depth=20.0)
    plant.reset(nu, eta, acts)
    run(plant, 20.0, fins=np.zeros(4), rpm=acts[4])
    assert abs(plant.state().nu[0, 0] - 5.0) < 1e-6


def test_vehicle_drifts_with_a_constant_current():
    current = np.array([0.3, -0.4, 0.0])  # NED, m/s
    plant = MujocoPlant(NPS_AUV_II, current_ned=current)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    nu = nu.copy()
    nu[:3] += current  # heading 0: body axes = NED axes; relative velocity is the trim
    plant.reset(nu, eta, acts)
    run(plant, 60.0, fins=np.zeros(4), rpm=acts[4])
    s = plant.state()
    np.testing.assert_allclose(s.eta[0, :3], [60 * (U0 + 0.3), 60 * -0.4, 20.0], atol=0.01)
    assert np.abs(s.eta[0, 3:]).max() < 1e-6
    # and from rest relative to the ground, the vehicle is carried with the current
    plant.reset(*trim_state(NPS_AUV_II, U0, depth=20.0))
    run(plant, 200.0, fins=np.zeros(4), rpm=acts[4])
    s = plant.state()
    rot = plant.rotations_ned()[0]
    v_ground = rot @ s.nu[0, :3]
    rel = v_ground - current
    assert abs(np.linalg.norm(rel) - U0) < 0.02


def test_batch_equals_individual_runs():
    """Vehicles in one model are independent: a batch reproduces single-vehicle runs."""
    commands = np.array([[0.1, 0, 0, 0], [0, 0.1, 0, 0], [-0.05, 0.05, 0.02, -0.02]])
    batch = MujocoPlant(NPS_AUV_II, n_vehicles=3)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    batch.reset(nu, eta, acts)
    run(batch, 10.0, fins=commands, rpm=acts[4])
    for i in range(3):
        single = MujocoPlant(NPS_AUV_II)
        single.reset(nu, eta, acts)
        run(single, 10.0, fins=commands[i], rpm=acts[4])
        np.testing.assert_allclose(batch.state().as_array()[i], single.state().as_array()[0],
                                   rtol=1e-10, atol=1e-10)


def test_per_vehicle_parameters_in_one_batch():
    """A vehicle 200 N heavy sinks from rest with a = dW (M^-1)_33, the others stay put."""
    heavy = dataclasses.replace(NPS_AUV_II, buoyancy=NPS_AUV_II.weight - 200.0)
    batch = MujocoPlant([NPS_AUV_II, heavy, NPS_AUV_II])
    eta = np.array([0, 0, 20.0, 0, 0, 0])
    batch.reset(np.zeros(6), eta, np.zeros(5))
    run(batch, 0.5)
    depth = batch.state().eta[:, 2]
    accel = 200.0 * np.linalg.inv(NPS_AUV_II.mass_matrix())[2, 2]  # heave couples to pitch
    assert abs(depth[0] - 20.0) < 1e-9 and abs(depth[2] - 20.0) < 1e-9
    assert depth[1] - 20.0 == pytest.approx(0.5 * accel * 0.5**2, rel=1e-3)


def test_frozen_vehicle_does_not_disturb_the_others():
    batch = MujocoPlant(NPS_AUV_II, n_vehicles=2)
    nu, eta, acts = trim_state(NPS_AUV_II, U0, depth=20.0)
    batch.reset(nu, eta, acts)
    batch.data.qvel[batch.layout.dof[1]] = np.nan  # vehicle 1 "diverges"
    batch.freeze([1])
    run(batch, 5.0, fins=np.zeros(4), rpm=acts[4])
    s = batch.state()
    assert np.all(np.isfinite(s.as_array()))
    assert abs(s.eta[0, 0] - 5 * U0) < 1e-6
    assert not batch.active[1]
