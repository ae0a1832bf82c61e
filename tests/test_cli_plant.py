"""End-to-end: ``auv-mj simulate`` and ``auv-mj linearize`` through the command line."""

from __future__ import annotations

import csv
import json

import numpy as np
import pytest

from auv_mj.openloop import OUTPUT_COLUMNS

SHIPPED = "experiments/inputs/turn_and_dive.csv"


def _read(path):
    with open(path) as fh:
        rows = list(csv.reader(fh))
    return rows[0], np.array(rows[1:], dtype=float)


def test_simulate_shipped_inputs(cli, tmp_path):
    out = tmp_path / "out.csv"
    res = cli("simulate", "--inputs", SHIPPED, "--out", str(out))
    assert res.returncode == 0, res.stderr
    header, data = _read(out)
    _, inputs = _read(SHIPPED)
    assert tuple(header) == OUTPUT_COLUMNS
    assert data.shape == (len(inputs), len(OUTPUT_COLUMNS))
    np.testing.assert_allclose(data[:, 0], inputs[:, 0])
    first = dict(zip(header, data[0]))
    assert first["u"] == pytest.approx(1.8288) and first["z"] == pytest.approx(20.0)
    assert first["n_rpm"] == pytest.approx(1455.3128, abs=1e-3)
    assert first["x"] == first["psi"] == first["delta_r"] == 0.0
    assert data[-1, header.index("psi")] < -0.5  # positive rudder turns to port


def test_simulate_options(cli, tmp_path):
    inp = tmp_path / "in.csv"
    inp.write_text("t,delta_r,delta_s,delta_bp,delta_bs,n_rpm\n0,0,0,0,0,3978.87\n10,0,0,0,0,3978.87\n")
    out = tmp_path / "out.csv"
    res = cli("simulate", "--inputs", str(inp), "--out", str(out), "--u0", "5", "--z0", "30",
              "--dt", "0.02", "--current", "0.5,0,0", "--rpm-limit", "4500")
    assert res.returncode == 0, res.stderr
    header, data = _read(out)
    row = dict(zip(header, data[-1]))
    assert row["z"] == pytest.approx(30.0, abs=0.1)  # surge transient couples into pitch (m zG)
    # the water moves at 0.5 m/s north; the vehicle starts at 5 m/s over ground and settles at
    # 5 m/s through the water
    assert 50.0 < row["x"] < 55.0
    res = cli("simulate", "--inputs", str(inp), "--out", str(out), "--u0", "5")
    assert res.returncode == 2 and "rpm" in res.stderr


@pytest.mark.parametrize("content, message", [
    ("t,delta_r,delta_s,delta_bp,n_rpm\n0,0,0,0,1400\n", "missing column"),
    ("t,delta_r,delta_s,delta_bp,delta_bs,n_rpm\n0,0,0,0,0,1400\n0,0,0,0,0,1400\n", "does not increase"),
    ("t,delta_r,delta_s,delta_bp,delta_bs,n_rpm\n0,0,0,0,0,1400\n1,nan,0,0,0,1400\n", "finite"),
    ("t,delta_r,delta_s,delta_bp,delta_bs,n_rpm\n0,0,x,0,0,1400\n", "not a number"),
    ("", "empty"),
    ("t,delta_r,delta_s,delta_bp,delta_bs,n_rpm\n", "no data rows"),
])
def test_simulate_rejects_malformed_inputs(cli, tmp_path, content, message):
    inp = tmp_path / "bad.csv"
    inp.write_text(content)
    res = cli("simulate", "--inputs", str(inp), "--out", str(tmp_path / "o.csv"))
    assert res.returncode == 2
    lines = res.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], res.stderr


def test_simulate_rejects_bad_flags(cli, tmp_path):
    res = cli("simulate", "--inputs", SHIPPED, "--out", str(tmp_path / "o.csv"), "--current", "1,2")
    assert res.returncode == 2 and "--current" in res.stderr
    res = cli("simulate", "--inputs", str(tmp_path / "missing.csv"), "--out", "o.csv")
    assert res.returncode == 2 and "cannot read" in res.stderr


def test_linearize_json(cli):
    res = cli("linearize", "--plane", "steering", "--u0", "1.8288", "--json")
    assert res.returncode == 0, res.stderr
    doc = json.loads(res.stdout)
    assert doc["states"] == ["v", "r", "psi"] and doc["input"] == "delta_r"
    assert doc["A"][0][0] == pytest.approx(-0.275924, rel=1e-4)
    assert "Ad" not in doc
    res = cli("linearize", "--plane", "diving", "--u0", "5", "--ts", "0.1", "--method", "numeric",
              "--json")
    doc = json.loads(res.stdout)
    assert np.array(doc["Ad"]).shape == (4, 4) and np.array(doc["Bd"]).shape == (4, 1)
    assert doc["ts"] == 0.1
    res = cli("linearize", "--plane", "diving", "--u0", "-1", "--json")
    assert res.returncode == 2
