"""``vehicle:`` in experiment and robustness configs: parsed once, part of the hash unless default."""

from __future__ import annotations

import json
import shutil
import textwrap

import pytest
import yaml

from auv_mj.errors import InputError
from auv_mj.experiment.config import load_config, resolved_dict
from auv_mj.robustness.config import build_study_config, load_study_config
from auv_mj.study.store import config_hash
from auv_mj.vehicle import load
from experiment.conftest import TINY  # noqa: E402  (tests/ is on sys.path, see conftest)
from test_study import STUDY  # noqa: E402  (the tiny robustness study of the study-layer tests)


@pytest.fixture()
def my_vehicle(tmp_path):
    folder = tmp_path / "myauv"
    shutil.copytree(load("npsauv2").folder, folder)
    (folder / "npsauv2.yaml").rename(folder / "myauv.yaml")
    return folder


def _set_nr(folder, factor):
    file = folder / "myauv.yaml"
    data = yaml.safe_load(file.read_text())
    data["name"] = "myauv"
    data["parameters"]["coefficients"]["Nr"] = -1.6e-2 * factor
    file.write_text(yaml.safe_dump(data, sort_keys=False))


def _experiment(tmp_path, vehicle_line):
    path = tmp_path / "c.yaml"
    path.write_text(vehicle_line + textwrap.dedent(TINY))
    (cfg,) = load_config(path)
    return cfg


def test_experiment_vehicle_key(tmp_path, my_vehicle):
    _set_nr(my_vehicle, 2.0)
    plain = _experiment(tmp_path, "")
    named = _experiment(tmp_path, "vehicle: npsauv2\n")
    mine = _experiment(tmp_path, f"vehicle: {my_vehicle}\n")
    assert plain.plant.asset is None and named.plant.asset is None
    assert config_hash(resolved_dict(named)) == config_hash(resolved_dict(plain))
    assert "vehicle" not in resolved_dict(plain)
    assert mine.plant.asset.name == "myauv"
    assert mine.plant.params.coeff("Nr") == pytest.approx(-3.2e-2)
    resolved = resolved_dict(mine)
    assert resolved["vehicle"] == {"source": str(my_vehicle / "myauv.yaml"),
                                   "fingerprint": mine.plant.asset.fingerprint()}
    h_mine = config_hash(resolved)
    assert h_mine != config_hash(resolved_dict(plain))
    _set_nr(my_vehicle, 3.0)  # the same path, other numbers: another hash
    assert config_hash(resolved_dict(_experiment(tmp_path, f"vehicle: {my_vehicle}\n"))) != h_mine


def test_a_bad_vehicle_in_a_config_names_file_and_line(tmp_path):
    with pytest.raises(InputError, match=r"c\.yaml:1: vehicle: .*no_such_auv"):
        _experiment(tmp_path, "vehicle: no_such_auv\n")


def test_robustness_vehicle_key_round_trips_and_refuses_a_changed_vehicle(tmp_path, my_vehicle):
    _set_nr(my_vehicle, 2.0)
    path = tmp_path / "s.yaml"
    path.write_text(f"vehicle: {my_vehicle}\n" + STUDY)
    cfg = load_study_config(path)
    assert cfg.plant.asset.name == "myauv"
    rebuilt = build_study_config(json.loads(json.dumps(cfg.data)), "resolved")
    assert rebuilt.plant.asset == cfg.plant.asset and rebuilt.data == cfg.data
    plain = tmp_path / "p.yaml"
    plain.write_text(STUDY)
    assert "vehicle" not in load_study_config(plain).data
    _set_nr(my_vehicle, 3.0)
    with pytest.raises(InputError, match="changed since this config was resolved"):
        build_study_config(json.loads(json.dumps(cfg.data)), "resolved")
