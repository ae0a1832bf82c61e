"""End-to-end: ``--vehicle NAME|PATH`` on simulate, linearize, evaluate and baselines."""

from __future__ import annotations

import csv
import json
import shutil

import numpy as np
import pytest
import yaml

from auv_mj.vehicle import load

SHIPPED = "experiments/inputs/turn_and_dive.csv"


def _read(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


@pytest.fixture()
def my_vehicle(tmp_path):
    """A copy of the NPS AUV II folder with twice the yaw damping Nr and a design speed of 1.5."""
    folder = tmp_path / "myauv"
    shutil.copytree(load("npsauv2").folder, folder)
    (folder / "npsauv2.yaml").rename(folder / "myauv.yaml")
    file = folder / "myauv.yaml"
    data = yaml.safe_load(file.read_text())
    data["name"] = "myauv"
    data["design_speed"] = 1.5
    data["parameters"]["coefficients"]["Nr"] *= 2.0
    file.write_text(yaml.safe_dump(data, sort_keys=False))
    return folder


def test_simulate_named_vehicle_is_the_default_and_a_folder_is_its_own(cli, tmp_path, my_vehicle):
    outs = {}
    for label, extra in (("default", []), ("named", ["--vehicle", "npsauv2"]),
                         ("mine", ["--vehicle", str(my_vehicle)])):
        outs[label] = tmp_path / f"{label}.csv"
        res = cli("simulate", "--inputs", SHIPPED, "--out", str(outs[label]), *extra)
        assert res.returncode == 0, res.stderr
    assert outs["default"].read_text() == outs["named"].read_text()
    header, mine = _read(outs["mine"])
    _, nominal = _read(outs["default"])
    assert mine[0, header.index("u")] == pytest.approx(1.5)  # --u0 defaults to its design speed
    r = header.index("r")
    assert np.max(np.abs(mine[:, r])) < np.max(np.abs(nominal[:, r]))  # more yaw damping


def test_linearize_takes_the_vehicle(cli, my_vehicle):
    def model(*extra):
        res = cli("linearize", "--plane", "steering", "--u0", "1.8288", "--json", *extra)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout)

    nominal, mine = model(), model("--vehicle", str(my_vehicle))
    assert model("--vehicle", "npsauv2") == nominal
    # A[1][1] = dr/dr: only the yaw damping term changed
    assert mine["A"][1][1] < nominal["A"][1][1] < 0.0
    numeric = model("--vehicle", str(my_vehicle), "--method", "numeric")["A"]
    numeric_nominal = model("--method", "numeric")["A"]
    assert numeric[1][1] < numeric_nominal[1][1] < 0.0  # the numeric path runs the vehicle too


def test_evaluate_takes_the_vehicle(cli, my_vehicle):
    def summary(*extra):
        res = cli("evaluate", "--scenario", "heading_design", "--plant", "mujoco", "--duration",
                  "20", "--json", *extra)
        assert res.returncode == 0, res.stderr
        return json.loads(res.stdout)

    nominal = summary()
    assert summary("--vehicle", "npsauv2")["fitness"] == nominal["fitness"]
    assert summary("--vehicle", str(my_vehicle))["fitness"] != nominal["fitness"]


def test_a_bad_vehicle_is_one_line_and_exit_2(cli, tmp_path):
    for command in (["simulate", "--inputs", SHIPPED, "--out", str(tmp_path / "o.csv")],
                    ["linearize", "--plane", "diving", "--u0", "2"],
                    ["evaluate", "--scenario", "heading"], ["baselines"]):
        res = cli(*command, "--vehicle", "no_such_auv")
        assert res.returncode == 2, (command, res.stderr)
        assert res.stderr.count("\n") == 1 and "no_such_auv" in res.stderr


def test_bench_plants_of_a_vehicle_and_its_naive_reference(my_vehicle):
    """``bench --vehicle``: the plants carry the vehicle, and the naive reference (the independent
    per-call Python forces) reproduces the real episode on it too."""
    import dataclasses

    from auv_mj.bench.common import LINEAR, MUJOCO, bench_plants
    from auv_mj.bench.naive import naive_episode
    from auv_mj.closedloop import baseline_controller, run_episode
    from auv_mj.scenarios import preset

    assert bench_plants(None) == (MUJOCO, LINEAR)
    vehicle = load(my_vehicle)
    mujoco_plant, linear_plant = bench_plants(vehicle)
    assert mujoco_plant.asset == linear_plant.asset == vehicle
    assert mujoco_plant.params.coeff("Nr") == vehicle.params.coeff("Nr")
    assert mujoco_plant.rpm_limit == vehicle.rpm_limit_for(5.0) == 4500.0  # its file's rpm_limits
    sc = dataclasses.replace(preset("heading"), duration=3.0)
    real = run_episode(sc, baseline_controller(sc), plant=mujoco_plant)
    nominal = run_episode(sc, baseline_controller(sc), plant=MUJOCO)
    naive = naive_episode(sc, baseline_controller(sc), plant=mujoco_plant)
    np.testing.assert_allclose(naive.pose, real.pose, rtol=1e-6, atol=1e-9)
    assert not np.allclose(real.pose, nominal.pose)


def test_bench_takes_the_vehicle_flag(cli):
    res = cli("bench", "--quick", "--vehicle", "no_such_auv")
    assert res.returncode == 2 and "no_such_auv" in res.stderr


def test_bench_has_a_naive_reference_per_model_kind_and_refuses_a_kind_without():
    """One naive registration per model kind (both shipped kinds); a vehicle of a kind without
    one is refused before anything runs, naming the kinds."""
    import dataclasses

    from auv_mj.bench import NAIVE_MODEL_KINDS, run
    from auv_mj.errors import InputError
    from auv_mj.vehicle.models import MODELS

    assert set(NAIVE_MODEL_KINDS) == set(MODELS) == {"healey_lienard", "remus100"}
    other = dataclasses.replace(load("remus100"), model="other_kind")
    with pytest.raises(InputError, match=r"naive reference implements the healey_lienard, "
                                         r"remus100 model only; this vehicle's model is 'other_kind'"):
        run(quick=True, vehicle=other)
