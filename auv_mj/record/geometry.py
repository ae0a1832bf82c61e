"""Display geometry of the NPS AUV II, read from the vehicle MJCF and expressed in FRD.

The MJCF (``assets/npsauv2/npsauv2.xml``, body frame FLU) carries the display geometry: a hull
capsule, each control surface as a box in a body frame at its hinge line, and a propeller (hub
cylinder and three blades). :func:`vehicle_geometry` compiles the file alone (not the fused batch
model, which merges the static fin bodies into the hull) and converts every position and rotation
to FRD with ``S = diag(1, -1, -1)`` (``p_FRD = S p_FLU``, ``R_FRD = S R_FLU S``).

Hinge axes and signs (FRD; see ``assets/npsauv2/README.md``: positive rudder turns to port,
positive stern plane pitches the nose down; the coefficients agree: ``Y_dr > 0``, ``Z_ds < 0``,
``Z_db < 0`` with ``M_db > 0``):

* rudders (``delta_r``): rotation by +delta about +z_FRD, so the trailing edge (aft of the hinge)
  moves to port (-y) for delta > 0;
* stern planes (``delta_s``) and bow planes (``delta_bp``, ``delta_bs``): rotation by +delta about
  +y_FRD, so the trailing edge moves down (+z) for delta > 0;
* propeller: spins about +x_FRD with the shaft speed ``n_rpm`` (display only).

The geometry is illustrative (the reference gives no fin positions or sizes); see the asset README.
"""

from __future__ import annotations

import dataclasses
import functools
from pathlib import Path

import mujoco
import numpy as np

from auv_mj.plant.model import ACTUATORS, HULL_BODY, VEHICLE_XML
from auv_mj.vehicle.frames import FLIP

#: Control surface body -> (actuator column in ``EpisodeResult.actuators``, hinge axis FRD).
SURFACES: dict[str, tuple[int, tuple[float, float, float]]] = {
    "rudder_upper": (0, (0.0, 0.0, 1.0)),
    "rudder_lower": (0, (0.0, 0.0, 1.0)),
    "stern_plane_port": (1, (0.0, 1.0, 0.0)),
    "stern_plane_starboard": (1, (0.0, 1.0, 0.0)),
    "bow_plane_port": (2, (0.0, 1.0, 0.0)),
    "bow_plane_starboard": (3, (0.0, 1.0, 0.0)),
}
PROPELLER_BODY = "propeller"
PROPELLER_COLUMN = ACTUATORS.index("propeller")
PROPELLER_AXIS = (1.0, 0.0, 0.0)


@dataclasses.dataclass(frozen=True)
class Box:
    """A box in its parent frame (FRD): centre, half sizes, rotation (quaternion x, y, z, w)."""

    name: str
    center: np.ndarray
    half_size: np.ndarray
    quat_xyzw: np.ndarray
    rgba: np.ndarray  # 4 x uint8


@dataclasses.dataclass(frozen=True)
class Cylinder:
    """A cylinder centred at ``center`` whose axis is the frame's ``rotation`` of +z."""

    name: str
    center: np.ndarray
    radius: float
    length: float
    quat_xyzw: np.ndarray
    rgba: np.ndarray


@dataclasses.dataclass(frozen=True)
class Hull:
    """The hull capsule in the body frame FRD: cap centres ``start`` -> ``end``, ``radius``."""

    start: np.ndarray
    end: np.ndarray
    radius: float
    rgba: np.ndarray

    @property
    def length(self) -> float:
        """Length between the cap centres (m); overall length is ``length + 2 radius``."""
        return float(np.linalg.norm(self.end - self.start))


@dataclasses.dataclass(frozen=True)
class ControlSurface:
    """A control surface: hinge point (FRD, body frame), hinge axis, and its boxes in the hinge
    frame; it turns by the angle in column ``column`` of ``EpisodeResult.actuators``."""

    name: str
    column: int
    hinge: np.ndarray
    axis: np.ndarray
    boxes: tuple[Box, ...]

    @property
    def actuator(self) -> str:
        return ACTUATORS[self.column]


@dataclasses.dataclass(frozen=True)
class Propeller:
    """The propeller: hub position (FRD), spin axis, hub cylinders and blade boxes in its frame."""

    position: np.ndarray
    axis: np.ndarray
    cylinders: tuple[Cylinder, ...]
    boxes: tuple[Box, ...]


@dataclasses.dataclass(frozen=True)
class VehicleGeometry:
    """Everything a recording draws of the vehicle, in the body frame FRD (origin CO)."""

    hull: Hull
    surfaces: tuple[ControlSurface, ...]
    propeller: Propeller

    @property
    def length_overall(self) -> float:
        return self.hull.length + 2.0 * self.hull.radius


def _quat_wxyz_to_mat(q: np.ndarray) -> np.ndarray:
    m = np.zeros(9)
    mujoco.mju_quat2Mat(m, np.asarray(q, dtype=float))
    return m.reshape(3, 3)


def _mat_to_quat_xyzw(r: np.ndarray) -> np.ndarray:
    q = np.zeros(4)
    mujoco.mju_mat2Quat(q, np.asarray(r, dtype=float).reshape(9))
    return np.array([q[1], q[2], q[3], q[0]])


def _frd_rotation(q_wxyz: np.ndarray) -> np.ndarray:
    """Quaternion (x, y, z, w) in FRD of a rotation given in FLU as MuJoCo's (w, x, y, z)."""
    r = _quat_wxyz_to_mat(q_wxyz)
    return _mat_to_quat_xyzw(r * np.outer(FLIP, FLIP))


def _rgba(model: mujoco.MjModel, geom: int) -> np.ndarray:
    mat = model.geom_matid[geom]
    rgba = model.mat_rgba[mat] if mat >= 0 else model.geom_rgba[geom]
    return np.round(np.clip(rgba, 0.0, 1.0) * 255).astype(np.uint8)


def _body_geoms(model: mujoco.MjModel, body: int) -> list[int]:
    return [g for g in range(model.ngeom) if model.geom_bodyid[g] == body]


def _box(model: mujoco.MjModel, g: int) -> Box:
    return Box(model.geom(g).name, FLIP * model.geom_pos[g], model.geom_size[g].copy(),
               _frd_rotation(model.geom_quat[g]), _rgba(model, g))


def _require(model: mujoco.MjModel, name: str) -> int:
    body = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_BODY, name)
    if body < 0:
        raise ValueError(f"vehicle MJCF has no body {name!r}")
    return body


@functools.lru_cache(maxsize=4)
def vehicle_geometry(xml_path: str | Path = VEHICLE_XML) -> VehicleGeometry:
    """The display geometry of the vehicle MJCF at ``xml_path``, in FRD (cached)."""
    spec = mujoco.MjSpec.from_file(str(xml_path))
    model = spec.compile()
    hull_body = _require(model, HULL_BODY)
    hull_geom = next((g for g in _body_geoms(model, hull_body)
                      if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CAPSULE), None)
    if hull_geom is None:
        raise ValueError("vehicle MJCF: the hull body has no capsule geom")
    radius, half = model.geom_size[hull_geom][:2]
    axis = FLIP * _quat_wxyz_to_mat(model.geom_quat[hull_geom])[:, 2]  # capsule axis = geom z
    centre = FLIP * model.geom_pos[hull_geom]
    hull = Hull(centre - half * axis, centre + half * axis, float(radius), _rgba(model, hull_geom))

    surfaces = []
    for name, (column, hinge_axis) in SURFACES.items():
        body = _require(model, name)
        if model.body_parentid[body] != hull_body or not np.allclose(model.body_quat[body], [1, 0, 0, 0]):
            raise ValueError(f"vehicle MJCF: {name} must be an unrotated child body of the hull")
        boxes = tuple(_box(model, g) for g in _body_geoms(model, body)
                      if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX)
        surfaces.append(ControlSurface(name, column, FLIP * model.body_pos[body],
                                       np.array(hinge_axis), boxes))

    body = _require(model, PROPELLER_BODY)
    cylinders, boxes = [], []
    for g in _body_geoms(model, body):
        if model.geom_type[g] == mujoco.mjtGeom.mjGEOM_BOX:
            boxes.append(_box(model, g))
        elif model.geom_type[g] == mujoco.mjtGeom.mjGEOM_CYLINDER:
            cylinders.append(Cylinder(model.geom(g).name, FLIP * model.geom_pos[g],
                                      float(model.geom_size[g][0]), 2.0 * float(model.geom_size[g][1]),
                                      _frd_rotation(model.geom_quat[g]), _rgba(model, g)))
    propeller = Propeller(FLIP * model.body_pos[body], np.array(PROPELLER_AXIS), tuple(cylinders),
                          tuple(boxes))
    return VehicleGeometry(hull, tuple(surfaces), propeller)


def axis_angle_quats(axis: np.ndarray, angles: np.ndarray) -> np.ndarray:
    """Quaternions (K, 4) x, y, z, w of rotations by ``angles`` (rad) about the unit ``axis``."""
    a = np.asarray(angles, dtype=float)[:, None] * 0.5
    axis = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
    return np.hstack([np.sin(a) * axis, np.cos(a)])
