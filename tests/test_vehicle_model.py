"""The vehicle constants and the MJCF agree with the reference."""

from __future__ import annotations

import mujoco
import numpy as np

from auv_mj.plant.model import SCENE_XML, VEHICLE_XML, build_batch, rigid_mass_matrices
from auv_mj.vehicle.constants import (
    ADDED_MASS_COEFFICIENTS, COEFFICIENTS, CONTROL_COEFFICIENTS, DAMPING_COEFFICIENTS, NPS_AUV_II,
)
from auv_mj.vehicle.frames import FLIP6

# reference section 3: the numeric total M
REFERENCE_M = np.array([
    [6023.30, 0, 0, 0, 332.049, 0],
    [0, 9639.90, 0, -380.575, 0, -485.265],
    [0, 0, 23755.3, 0, 2749.83, 0],
    [0, -380.575, 0, 4181.25, 13.58, 86.4506],
    [332.049, 0, 2749.83, 13.58, 50022.3, 13.58],
    [0, -485.265, 0, 86.4506, 13.58, 20874.1],
])


def test_total_mass_matrix_matches_reference():
    np.testing.assert_allclose(NPS_AUV_II.mass_matrix(), REFERENCE_M, rtol=2e-5, atol=1e-3)


def test_mass_and_steady_speed_constants():
    assert abs(NPS_AUV_II.mass - 5443.425) < 1e-3
    assert abs(NPS_AUV_II.rpm_for_speed(1.8288) - 1455.3) < 0.1
    assert abs(NPS_AUV_II.rpm_for_speed(5.0) - 3978.9) < 0.1


def test_coefficient_groups_partition_the_table():
    groups = [set(ADDED_MASS_COEFFICIENTS), set(DAMPING_COEFFICIENTS), set(CONTROL_COEFFICIENTS)]
    assert set().union(*groups) == set(COEFFICIENTS)
    assert sum(len(g) for g in groups) == len(COEFFICIENTS)
    assert "Yvdot" in groups[0] and "Yv" in groups[1] and "Ydr" in groups[2] and "Zqn" in groups[2]


def test_mjcf_literal_inertial_matches_the_constants():
    """The numbers written in npsauv2.xml are the reference's (the builder also writes them)."""
    model = mujoco.MjModel.from_xml_path(str(VEHICLE_XML))
    hull = model.body("hull")
    assert abs(hull.mass[0] - NPS_AUV_II.mass) < 1e-9
    np.testing.assert_allclose(hull.ipos, [0, 0, -0.061])
    built, layout = build_batch([NPS_AUV_II])
    m_literal = rigid_mass_matrices(model, _single_layout(model))
    m_built = rigid_mass_matrices(built, layout)
    np.testing.assert_allclose(m_literal, m_built, atol=1e-9)
    # the rigid-body matrix MuJoCo integrates is the reference's M_RB (converted FRD -> FLU)
    m_ref = NPS_AUV_II.rigid_mass_matrix() * np.outer(FLIP6, FLIP6)
    np.testing.assert_allclose(m_built[0], m_ref, atol=1e-8)
    assert model.ngeom > 5 and all(model.geom_contype == 0) and all(model.geom_conaffinity == 0)
    assert model.nu == 5


def _single_layout(model):
    from auv_mj.plant.model import BatchLayout
    body = np.array([model.body("hull").id])
    return BatchLayout(body=body, qpos=np.array([0]), dof=np.array([0]), act=np.array([0]),
                       ctrl=np.array([0]))


def test_scene_loads_with_the_vehicle():
    model = mujoco.MjModel.from_xml_path(str(SCENE_XML))
    assert model.body("hull").id > 0
    assert model.nkey == 1
    data = mujoco.MjData(model)
    mujoco.mj_resetDataKeyframe(model, data, 0)
    mujoco.mj_forward(model, data)
    assert abs(data.qpos[2] + 20.0) < 1e-12
