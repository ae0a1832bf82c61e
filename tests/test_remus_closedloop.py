"""The REMUS 100 in closed loop: numeric linear models, the baseline MPC on its scenarios."""

from __future__ import annotations

import pytest

from auv_mj.closedloop import PlantOptions, run_episode
from auv_mj.scenarios import preset
from auv_mj.vehicle import load

REMUS = load("remus100")


@pytest.mark.slow
@pytest.mark.parametrize("kind", ["linear", "mujoco"])
def test_the_baseline_mpc_follows_the_remus_depth_sine(kind):
    """The scenario comment's claim: the 2 m, 50 s depth sine at 1.5 m/s is one REMUS follows
    (mean depth error below a tenth of the amplitude, no divergence)."""
    sc = preset("remus_depth")
    ep = run_episode(sc, plant=PlantOptions(kind=kind, asset=REMUS), weights="W3")
    assert not ep.diverged, ep.reason
    m = ep.loops["diving"].metrics
    assert m.iae / sc.duration < 0.2


@pytest.mark.slow
def test_the_baseline_mpc_turns_remus():
    ep = run_episode(preset("remus_heading"), plant=PlantOptions(kind="mujoco", asset=REMUS),
                     weights="W1")
    assert not ep.diverged, ep.reason
    m = ep.loops["steering"].metrics
    assert m.ov < 5.0 and m.iae < 30.0  # % and deg s for a 10 deg step over 30 s


@pytest.mark.parametrize("family", [
    {"family": "weight_buoyancy", "spread": 0.02, "samples": 2},
    {"family": "coefficients", "spread": 0.1, "samples": 2},
    {"family": "fin_servo", "spread": 1.0, "samples": 2},
])
def test_perturbation_families_the_remus_model_cannot_take_are_clear_errors(family):
    from auv_mj.errors import InputError
    from auv_mj.perturbations.families import parse_family
    from auv_mj.perturbations.sampling import sample_family

    base = PlantOptions(kind="mujoco", asset=REMUS)
    with pytest.raises(InputError, match=f"family {family['family']}"):
        sample_family(parse_family(family), base, seed=1)


def test_a_remus_episode_is_recorded_without_the_nps_model(tmp_path):
    """The recording draws the NPS AUV II only: another vehicle's episode is recorded (paths,
    loops, metrics) with a warning event instead of a 3-D model with the wrong fins."""
    from auv_mj.record import read_recording, record_episodes

    episode = run_episode(preset("remus_heading"), plant=PlantOptions(kind="mujoco", asset=REMUS))
    assert episode.actuators.shape[1] == 3
    data = read_recording(record_episodes(tmp_path / "remus.rrd", [episode], names=["remus"]))
    root = "episodes/remus"
    assert data.temporal[f"{root}/steering/output"].num_rows == len(episode.t)
    events = data.temporal[f"{root}/events"]
    levels = [row[0] for row in events.column("TextLog:level").to_pylist()]
    texts = [row[0] for row in events.column("TextLog:text").to_pylist()]
    assert "WARN" in levels
    assert any("no 3-D vehicle model for this vehicle's actuators" in x for x in texts)
    assert not any(e.startswith(f"{root}/scene/vehicle") for e in data.static)
