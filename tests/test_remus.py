"""REMUS 100 (``remus100`` kind): the MuJoCo plant against an independent integration of MSS
``remus100.m`` (``reference_remus.py``, no auv_mj code), the vehicle files, the trim, the CLI.

Tolerances as for the NPS AUV II (tests/test_plant_reference.py): positions within 0.5 % of the
distance travelled, angles within 0.2 deg, velocities within 1 %.
"""

from __future__ import annotations

import csv
import dataclasses
import math
import re
import shutil

import mujoco
import numpy as np
import pytest
import reference_remus as ref
import yaml

from auv_mj.plant.mujoco_plant import MujocoPlant, trim_state
from auv_mj.vehicle import load

D = math.radians
TS = 0.1
U0 = 1.5
VEHICLE = load("remus100")
RPM0 = VEHICLE.params.rpm_for_speed(U0)

MANOEUVRES = {
    "rudder_step": ((0.0, 0.0, 0.0), lambda t: [D(10), 0.0, RPM0]),
    "stern_plane_step": ((0.0, 0.0, 0.0), lambda t: [0.0, D(5), RPM0]),
    "combined_sinusoids": ((0.0, 0.0, 0.0), lambda t: [
        D(15) * math.sin(2 * math.pi * t / 20), D(8) * math.sin(2 * math.pi * t / 15 + 1),
        RPM0 + 200.0 * math.sin(2 * math.pi * t / 25)]),
    "rpm_change_with_rudder": ((0.0, 0.0, 0.0), lambda t: [
        D(-8), 0.0, RPM0 if t < 5 else 700.0]),
    "current_3d_with_fins": ((0.3, -0.2, 0.05), lambda t: [D(6), D(-4) if t > 10 else 0.0, RPM0]),
}


def _wrap(a):
    return (a + np.pi) % (2 * np.pi) - np.pi


def run_plant(command, t_end, current=(0.0, 0.0, 0.0), timestep=0.05, vehicle=VEHICLE):
    plant = MujocoPlant(vehicle=vehicle, timestep=timestep, current_ned=current)
    nu, eta, _ = trim_state(vehicle.params, U0, depth=20.0, vehicle=vehicle)
    plant.reset(nu, eta, command(0.0))
    n = int(round(t_end / TS))
    out = np.empty((n + 1, 15))
    out[0] = plant.state().as_array()[0]
    sub = int(round(TS / timestep))
    for k in range(n):
        c = command(k * TS)
        plant.set_command(c[:2], c[2])
        plant.step(sub)
        out[k + 1] = plant.state().as_array()[0]
    warnings = plant.warning_counts()
    plant.close()
    return out, warnings


def errors(x_plant, x_ref):
    dist = np.sum(np.linalg.norm(np.diff(x_ref[:, 6:9], axis=0), axis=1))
    pos = np.abs(x_plant[:, 6:9] - x_ref[:, 6:9]).max() / dist
    ang = np.rad2deg(np.abs(_wrap(x_plant[:, 9:12] - x_ref[:, 9:12])).max())
    vel = np.abs(x_plant[:, 0:3] - x_ref[:, 0:3]).max() / np.abs(x_ref[:, 0]).max()
    rates = np.abs(x_plant[:, 3:6] - x_ref[:, 3:6]).max() / max(np.abs(x_ref[:, 3:6]).max(), 1e-3)
    return pos, ang, vel, rates


def _x0():
    return np.array([U0, 0, 0, 0, 0, 0, 0, 0, 20.0, 0, 0, 0])


@pytest.mark.slow
@pytest.mark.parametrize("name", sorted(MANOEUVRES))
def test_plant_matches_independent_remus100(name):
    current, command = MANOEUVRES[name]
    _, x_ref = ref.simulate(_x0(), command, 40.0, ts=TS, current_ned=current)
    x_plant, warnings = run_plant(command, 40.0, current)
    assert not warnings
    pos, ang, vel, rates = errors(x_plant, x_ref)
    assert pos < 0.005, f"position error {pos:.2e} of the distance travelled"
    assert ang < 0.2, f"angle error {ang:.2e} deg"
    assert vel < 0.01, f"velocity error {vel:.2e}"
    assert rates < 0.01, f"angular-rate error {rates:.2e}"
    np.testing.assert_allclose(x_plant[:, 12:], x_ref[:, 12:], atol=1e-12)
    assert np.abs(x_ref[:, 3:6]).max() > 1e-3  # it really manoeuvres


def test_rhs_matches_the_reference_at_random_states():
    """The kernel's acceleration equals the file's at arbitrary states, currents and inputs."""
    rng = np.random.default_rng(12)
    n = 16
    nu = rng.normal(0.0, 1.0, (n, 6)) * [1.0, 0.3, 0.3, 0.3, 0.2, 0.3] + [1.5, 0, 0, 0, 0, 0]
    eta = np.concatenate([rng.normal(0, 5, (n, 3)), rng.uniform(-0.6, 0.6, (n, 2)),
                          rng.uniform(-3, 3, (n, 1))], axis=1)
    acts = np.stack([rng.uniform(-0.5, 0.5, n), rng.uniform(-0.5, 0.5, n),
                     rng.uniform(-1800, 1800, n)], axis=1)
    current = rng.normal(0, 0.3, (n, 3))
    plant = MujocoPlant(vehicle=VEHICLE, n_vehicles=n, current_ned=current)
    plant.reset(nu, eta, acts)
    got = plant.accelerations()
    plant.close()
    for i in range(n):
        vc, beta = math.hypot(*current[i, :2]), math.atan2(current[i, 1], current[i, 0])
        want = ref.remus100(np.concatenate([nu[i], eta[i]]), acts[i], vc, beta, current[i, 2])[:6]
        np.testing.assert_allclose(got[i], want, rtol=1e-9, atol=1e-9)


def test_trim_is_an_equilibrium_of_the_file():
    """rpm_for_speed: the file's own surge, heave and pitch accelerations vanish at the trim it
    gives (roll and sway do not: the propeller's roll moment rolls the vehicle to a small steady
    angle, the file's restoring moment balancing it)."""
    for speed in (0.5, 1.0, 1.5, 2.0, 2.5):
        rpm = VEHICLE.params.rpm_for_speed(speed)
        xdot = ref.remus100(np.array([speed, 0, 0, 0, 0, 0, 0, 0, 10, 0, 0, 0]), [0, 0, rpm])
        np.testing.assert_allclose(xdot[[0, 2, 4, 5]], 0.0, atol=1e-10)
        assert xdot[3] > 0.0  # the propeller's roll moment
        assert xdot[6] == pytest.approx(speed)


@pytest.mark.slow
def test_the_files_top_speed_claim():
    """remus100.m: 'the maximum speed of 2.5 m/s is obtained when the propeller runs at 1525 rpm'
    (after its calibration): the reference settles within 3 % of it."""
    x0 = np.array([2.0, 0, 0, 0, 0, 0, 0, 0, 10.0, 0, 0, 0])
    _, x = ref.simulate(x0, lambda t: [0.0, 0.0, 1525.0], 120.0, ts=1.0)
    assert abs(x[-1, 0] - x[-11, 0]) < 1e-3  # settled
    assert x[-1, 0] == pytest.approx(2.5, rel=0.03)
    assert VEHICLE.params.rpm_for_speed(x[-1, 0]) == pytest.approx(1525.0, rel=1e-6)


def test_commands_saturate_as_in_the_file():
    out, _ = run_plant(lambda t: [D(35), D(-30), 2000.0], 1.0)
    np.testing.assert_allclose(out[-1, 12:], [D(20), D(-20), 1525.0])


def test_vehicle_files_agree():
    v = VEHICLE
    assert v.model == "remus100" and v.actuator_names == ("rudder", "stern_planes", "propeller")
    assert v.fins("steering") == (0,) and v.fins("diving") == (1,)
    p = v.params
    assert p.mass == pytest.approx(31.9, abs=0.01)  # the file: 'the mass of the vehicle is 31.9 kg'
    spec = mujoco.MjSpec.from_file(str(v.mjcf))
    hull = spec.body("hull")
    assert hull.mass == p.mass
    np.testing.assert_array_equal(hull.fullinertia, [*p.principal_inertia(), 0.0, 0.0, 0.0])
    np.testing.assert_array_equal(hull.ipos, [0.0, 0.0, -p.r_g[2]])
    model = spec.compile()
    key = model.key("cruise")
    assert key.ctrl[2] == pytest.approx(p.rpm_for_speed(v.design_speed), abs=1e-4)
    assert key.qvel[0] == v.design_speed
    assert model.na == 0  # no actuator dynamics, as in the file
    mujoco.MjModel.from_xml_path(str(v.scene))


def test_an_optional_servo_lag(tmp_path):
    folder = tmp_path / "laggy"
    shutil.copytree(VEHICLE.folder, folder)
    (folder / "remus100.yaml").rename(folder / "laggy.yaml")
    file = folder / "laggy.yaml"
    data = yaml.safe_load(file.read_text())
    data["parameters"]["fin_time_constant"] = 0.1
    data["parameters"]["prop_time_constant"] = 0.1
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    laggy = load(folder)
    plant = MujocoPlant(vehicle=laggy, timestep=0.01)
    assert plant.lagged
    nu, eta, acts = trim_state(laggy.params, U0, depth=20.0, vehicle=laggy)
    plant.reset(nu, eta, acts)
    plant.set_command([D(10), 0.0], acts[2])
    plant.step(10)  # one time constant
    assert plant.state().actuators[0, 0] == pytest.approx(D(10) * (1 - math.exp(-1)), rel=1e-3)
    plant.close()
    data["parameters"]["prop_time_constant"] = 0.0
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    from auv_mj.errors import InputError
    with pytest.raises(InputError, match="both"):
        load(folder)


def _read(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_cli_simulate_remus(cli, tmp_path):
    """End to end: the CLI's output equals the independent integration of the same inputs."""
    inp = tmp_path / "in.csv"
    times = np.arange(0.0, 20.01, 0.5)
    with inp.open("w") as fh:
        fh.write("t,delta_r,delta_s,n_rpm\n")
        for t in times:
            fh.write(f"{t},{0.1 if t >= 2 else 0.0},{-0.05 if t >= 8 else 0.0},1100\n")
    out = tmp_path / "out.csv"
    res = cli("simulate", "--vehicle", "remus100", "--inputs", str(inp), "--out", str(out),
              "--u0", "1.2", "--z0", "15", "--current", "0.2,0.1,0.02")
    assert res.returncode == 0, res.stderr
    header, data = _read(out)
    assert header == ["t", "u", "v", "w", "p", "q", "r", "x", "y", "z", "phi", "theta", "psi",
                      "delta_r", "delta_s", "n_rpm"]
    assert data.shape == (len(times), 16)
    assert data[0, 1] == 1.2 and data[0, 9] == 15.0 and data[0, -1] == 1100.0

    def command(t):
        k = min(int(np.searchsorted(times, t + 1e-9, side="right")) - 1, len(times) - 1)
        return [0.1 if times[k] >= 2 else 0.0, -0.05 if times[k] >= 8 else 0.0, 1100.0]

    x0 = np.array([1.2, 0, 0, 0, 0, 0, 0, 0, 15.0, 0, 0, 0])
    _, x_ref = ref.simulate(x0, command, 20.0, ts=0.5, current_ned=(0.2, 0.1, 0.02))
    pos, ang, vel, _ = errors(data[:, 1:], x_ref)
    assert pos < 0.005 and ang < 0.2 and vel < 0.01


@pytest.mark.parametrize("content, message", [
    ("t,delta_r,delta_s\n0,0,0\n", "missing column(s) n_rpm"),
    ("t,delta_r,delta_s,n_rpm\n0,0,0,1000\n0,0,0,1000\n", "does not increase"),
    ("t,delta_r,delta_s,n_rpm\n0,0,0,inf\n", "finite"),
])
def test_cli_simulate_remus_bad_csv(cli, tmp_path, content, message):
    inp = tmp_path / "in.csv"
    inp.write_text(content)
    res = cli("simulate", "--vehicle", "remus100", "--inputs", str(inp), "--out",
              str(tmp_path / "out.csv"))
    assert res.returncode == 2
    lines = [ln for ln in res.stderr.splitlines() if ln.strip()]
    assert len(lines) == 1 and re.search(re.escape(message), lines[0]), res.stderr


def test_numeric_linear_models_of_remus():
    """The numeric linearisation runs on REMUS and matches finite differences of the reference."""
    from auv_mj.linear import linear_model

    lm = linear_model("steering", U0, method="numeric", vehicle=VEHICLE)
    x0 = np.array([U0, 0, 0, 0, 0, 0, 0, 0, 20.0, 0, 0, 0])
    h = 1e-5  # the step of the numeric linearisation (|v| v makes the bias step-dependent)

    def f(x, dr):
        return ref.remus100(x, [dr, 0.0, RPM0])

    cols = []
    for j in (1, 5, 11):
        xp, xm = x0.copy(), x0.copy()
        xp[j] += h
        xm[j] -= h
        cols.append((f(xp, 0.0) - f(xm, 0.0))[[1, 5, 11]] / (2 * h))
    a_ref = np.stack(cols, axis=1)
    b_ref = (f(x0, h) - f(x0, -h))[[1, 5, 11]] / (2 * h)
    np.testing.assert_allclose(lm.A, a_ref, rtol=1e-4, atol=1e-6)
    np.testing.assert_allclose(lm.B[:, 0], b_ref, rtol=1e-4, atol=1e-6)
    assert dataclasses.is_dataclass(lm)
