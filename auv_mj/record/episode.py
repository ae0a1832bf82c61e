"""Log closed-loop episodes into a Rerun recording stream (columnar, at the end of a run).

Entity layout of one episode named ``NAME`` (``E = episodes/NAME``); every temporal entity is on
the ``t`` timeline (duration, s) and the ``step`` sequence (control sample k):

=====================================  ==========================================================
``episodes``                           the NED world (static ``ViewCoordinates.FRD``: x north,
                                       y east, z down)
``E/scene/vehicle``                    ``Transform3D`` NED <- FRD per sample (``ep.pose``), axes
``E/scene/vehicle/hull``               static ``Capsules3D`` (from the MJCF)
``E/scene/vehicle/<surface>``          ``Transform3D`` about the hinge axis by the fin angle and a
                                       static ``Boxes3D`` (rudder_upper/lower, stern_plane_port/
                                       starboard, bow_plane_port/starboard)
``E/scene/vehicle/propeller``          ``Transform3D`` spinning about +x (display rate, see
                                       :data:`PROPELLER_DISPLAY_SLOWDOWN`), hub and blades
``E/scene/path``                       static ``LineStrips3D``: the whole path
``E/scene/trail``                      ``LineStrips3D``: the path so far (decimated)
``E/scene/heading_reference``          ``Arrows3D`` from the vehicle along psi_ref (steering)
``E/scene/depth_reference``            static ``LineStrips3D`` at z_ref along the path (diving)
``E/<plane>/reference``, ``/output``   ``Scalars`` in display units (psi deg, z m)
``E/<plane>/error``                    ``Scalars`` reference - output (display units)
``E/<plane>/command``, ``/applied``    ``Scalars`` the MPC's decision and what reached the fin (deg)
``E/actuators/delta_r`` .. ``delta_bs`` ``Scalars`` actual fin angles (deg; MuJoCo plant only)
``E/actuators/n_rpm``                  ``Scalars`` actual shaft speed (rpm; MuJoCo plant only)
``E/metrics``                          static ``TextDocument`` (markdown): metrics and status
``E/metrics/<plane>/<OV|IAE|ITAE|IAVU|fitness>``, ``E/metrics/fitness``
                                       ``Scalars``, one row at the last sample
``E/events``                           ``TextLog``: start, end, divergence (level ERROR)
=====================================  ==========================================================

Linear-plant episodes have no pose: :func:`display_pose` reconstructs one for display only
(``x' = U cos psi - v sin psi``, ``y' = U sin psi + v cos psi`` with the scenario's speed U,
forward Euler; z and theta from the diving states if present, else depth0 and 0; phi = 0); their
fins turn by the applied commands (the linear model has no servo) and the propeller does not spin.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import rerun as rr
from scipy.spatial.transform import Rotation

from auv_mj.closedloop.episode import EpisodeResult
from auv_mj.errors import InputError
from auv_mj.record.geometry import (
    PROPELLER_COLUMN,
    VehicleGeometry,
    axis_angle_quats,
    vehicle_geometry,
)
from auv_mj.scenarios import PLANES, PRESETS, Scenario

ROOT = "episodes"
#: Names of the columns of ``EpisodeResult.actuators`` (fins in rad, shaft speed in rpm).
ACTUATOR_NAMES = ("delta_r", "delta_s", "delta_bp", "delta_bs", "n_rpm")
#: The propeller is drawn turning this many times slower than the shaft (10 Hz samples would
#: alias the real 25-75 rev/s into a random-looking jitter).
PROPELLER_DISPLAY_SLOWDOWN = 100.0
#: Growing trail budget: at most this many rows, each a strip of at most this many points.
TRAIL_MAX_ROWS = 200
TRAIL_MAX_POINTS = 100
METRIC_KEYS = ("OV", "IAE", "ITAE", "IAVU")

PALETTE = ((31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (127, 127, 127), (188, 189, 34), (23, 190, 207))
REFERENCE_COLOR = (90, 90, 90)


@dataclasses.dataclass(frozen=True)
class EpisodeLayout:
    """What was logged for one episode (the blueprint is built from these)."""

    name: str
    root: str  # entity path of the episode, e.g. "episodes/heading_mujoco"
    planes: tuple[str, ...]
    has_actuators: bool  # actual fins and shaft speed (MuJoCo plant)
    pose_reconstructed: bool  # True for linear-plant episodes (display reconstruction)
    diverged: bool
    color: tuple[int, int, int]
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)  # NED position at the first sample

    @property
    def vehicle(self) -> str:
        return f"{self.root}/scene/vehicle"


# ---- names ---------------------------------------------------------------------------------------
def safe_name(text: str) -> str:
    """An entity-path part made of letters, digits, ``_``, ``-`` and ``.`` only."""
    out = re.sub(r"[^A-Za-z0-9_.\-]+", "_", str(text)).strip("_")
    return out or "unnamed"


def episode_names(episodes: Sequence[EpisodeResult], names: Sequence[str] | None) -> list[str]:
    """The entity names of ``episodes``: ``names`` (sanitised) or ``<scenario>_<plant>``, made
    unique with ``_2``, ``_3``... suffixes."""
    if names is not None:
        if isinstance(names, str) or len(names) != len(episodes):
            raise InputError(f"names: expected {len(episodes)} name(s), got {names!r}")
        base = [safe_name(n) for n in names]
    else:
        base = [safe_name(f"{ep.scenario}_{ep.plant}") for ep in episodes]
    seen: dict[str, int] = {}
    out = []
    for b in base:
        n = seen.get(b, 0) + 1
        seen[b] = n
        out.append(b if n == 1 else f"{b}_{n}")
    if len(set(out)) != len(out):  # a given name collided with a generated suffix
        out = [f"{b}_{i}" for i, b in enumerate(out)]
    return out


# ---- display pose --------------------------------------------------------------------------------
def _scenario_of(ep: EpisodeResult, scenario: Scenario | None) -> Scenario | None:
    if scenario is not None:
        return scenario
    return PRESETS.get(ep.scenario)


def display_pose(ep: EpisodeResult, *, speed: float | None = None,
                 scenario: Scenario | None = None) -> np.ndarray:
    """The (K, 6) NED pose [x y z phi theta psi] to draw: ``ep.pose`` when the plant recorded one
    (MuJoCo), else a display reconstruction from the linear states (module docstring). The speed is
    ``speed``, else ``scenario.speed``, else that of the preset named ``ep.scenario``."""
    if ep.pose is not None:
        return np.asarray(ep.pose, dtype=float)
    sc = _scenario_of(ep, scenario)
    u = speed if speed is not None else (None if sc is None else sc.speed)
    if u is None:
        raise InputError(f"episode of scenario {ep.scenario!r} has no pose (linear plant) and the "
                         "scenario is not a preset: pass speed= (or scenarios=) to reconstruct one")
    t = np.asarray(ep.t, dtype=float)
    k = len(t)
    heading0 = 0.0 if sc is None else sc.heading0
    depth0 = 20.0 if sc is None else sc.depth0
    steer = ep.loops.get("steering")
    dive = ep.loops.get("diving")
    psi = steer.states[:, 2] if steer is not None else np.full(k, heading0)
    v = steer.states[:, 0] if steer is not None else np.zeros(k)
    z = dive.states[:, 3] if dive is not None else np.full(k, depth0)
    theta = dive.states[:, 2] if dive is not None else np.zeros(k)
    xdot = u * np.cos(psi) - v * np.sin(psi)
    ydot = u * np.sin(psi) + v * np.cos(psi)
    dt = np.diff(t)
    x = np.concatenate([[0.0], np.cumsum(xdot[:-1] * dt)])
    y = np.concatenate([[0.0], np.cumsum(ydot[:-1] * dt)])
    return np.column_stack([x, y, z, np.zeros(k), theta, psi])


def pose_quaternions(pose: np.ndarray) -> np.ndarray:
    """Quaternions (K, 4) x, y, z, w of R_NED_FRD from the ZYX Euler angles of ``pose``."""
    pose = np.asarray(pose, dtype=float)
    return Rotation.from_euler("ZYX", pose[:, [5, 4, 3]]).as_quat()


# ---- helpers -------------------------------------------------------------------------------------
def _indexes(t: np.ndarray, steps: np.ndarray) -> list[rr.TimeColumn]:
    return [rr.TimeColumn("t", duration=np.asarray(t, dtype=float)),
            rr.TimeColumn("step", sequence=np.asarray(steps, dtype=np.int64))]


def _series(rec: rr.RecordingStream, path: str, t: np.ndarray, steps: np.ndarray,
            values: np.ndarray, *, name: str, color: Sequence[int], width: float = 2.0) -> None:
    rec.send_columns(path, indexes=_indexes(t, steps),
                     columns=rr.Scalars.columns(scalars=np.asarray(values, dtype=float)))
    rec.log(path, rr.SeriesLines(names=name, colors=[color], widths=width), static=True)


def _shade(color: Sequence[int], f: float) -> tuple[int, int, int]:
    """Mix ``color`` with white (f > 0) or black (f < 0)."""
    c = np.asarray(color, dtype=float)
    c = c + (255.0 - c) * f if f >= 0 else c * (1.0 + f)
    return tuple(round(float(v)) for v in np.clip(c, 0, 255))  # type: ignore[return-value]


def _fmt(value: float) -> str:
    if value is None or not math.isfinite(value):
        return "inf" if value is not None and value > 0 else str(value)
    return f"{value:.6g}"


def _label(plane: str) -> str:
    return {"steering": "heading psi", "diving": "depth z"}.get(plane, plane)


# ---- one episode ---------------------------------------------------------------------------------
def _log_vehicle(rec: rr.RecordingStream, base: str, geo: VehicleGeometry, t: np.ndarray,
                 steps: np.ndarray, pose: np.ndarray, fins: np.ndarray | None,
                 rpm: np.ndarray | None) -> None:
    """The vehicle and its moving parts; ``fins`` (K, 4) rad, ``rpm`` (K,) or None."""
    idx = _indexes(t, steps)
    ok = np.all(np.isfinite(pose), axis=1)
    veh = f"{base}/vehicle"
    rec.send_columns(veh, indexes=_indexes(t[ok], steps[ok]),
                     columns=rr.Transform3D.columns(translation=pose[ok, :3],
                                                    quaternion=pose_quaternions(pose[ok])))
    rec.log(veh, rr.TransformAxes3D(1.0), static=True)
    hull = geo.hull
    aft, _ = sorted([hull.start, hull.end], key=lambda p: p[0])
    # Rerun's capsule runs from its origin along +z: rotate +z onto +x (pi/2 about +y)
    rec.log(f"{veh}/hull", rr.Capsules3D(
        lengths=[hull.length], radii=[hull.radius], translations=[aft],
        quaternions=[axis_angle_quats(np.array([0.0, 1.0, 0.0]), np.array([np.pi / 2]))[0]],
        colors=[hull.rgba], fill_mode=rr.components.FillMode.Solid), static=True)
    k = len(t)
    for s in geo.surfaces:
        path = f"{veh}/{s.name}"
        angle = np.zeros(k) if fins is None else np.nan_to_num(fins[:, s.column])
        rec.send_columns(path, indexes=idx, columns=rr.Transform3D.columns(
            translation=np.tile(s.hinge, (k, 1)), quaternion=axis_angle_quats(s.axis, angle)))
        rec.log(path, rr.Boxes3D(
            centers=[b.center for b in s.boxes], half_sizes=[b.half_size for b in s.boxes],
            quaternions=[b.quat_xyzw for b in s.boxes], colors=[b.rgba for b in s.boxes],
            fill_mode=rr.components.FillMode.Solid), static=True)
    prop = geo.propeller
    path = f"{veh}/propeller"
    if rpm is None:
        rec.log(path, rr.Transform3D(translation=prop.position), static=True)
    else:
        rev = np.concatenate([[0.0], np.cumsum(np.nan_to_num(rpm[:-1]) / 60.0 * np.diff(t))])
        phase = 2.0 * np.pi * rev / PROPELLER_DISPLAY_SLOWDOWN
        rec.send_columns(path, indexes=idx, columns=rr.Transform3D.columns(
            translation=np.tile(prop.position, (k, 1)),
            quaternion=axis_angle_quats(prop.axis, np.mod(phase, 2.0 * np.pi))))
    if prop.boxes:
        rec.log(f"{path}/blades", rr.Boxes3D(
            centers=[b.center for b in prop.boxes], half_sizes=[b.half_size for b in prop.boxes],
            quaternions=[b.quat_xyzw for b in prop.boxes], colors=[b.rgba for b in prop.boxes],
            fill_mode=rr.components.FillMode.Solid), static=True)
    if prop.cylinders:
        rec.log(f"{path}/hub", rr.Cylinders3D(
            lengths=[c.length for c in prop.cylinders], radii=[c.radius for c in prop.cylinders],
            centers=[c.center for c in prop.cylinders],
            quaternions=[c.quat_xyzw for c in prop.cylinders],
            colors=[c.rgba for c in prop.cylinders], fill_mode=rr.components.FillMode.Solid),
            static=True)


def _log_paths(rec: rr.RecordingStream, base: str, ep: EpisodeResult, t: np.ndarray,
               steps: np.ndarray, pose: np.ndarray, color: tuple[int, int, int]) -> None:
    ok = np.all(np.isfinite(pose[:, :3]), axis=1)
    pts = pose[ok, :3]
    k = len(pts)
    if k == 0:
        return
    rec.log(f"{base}/path", rr.LineStrips3D([pts], radii=0.03, colors=[_shade(color, 0.55)]),
            static=True)
    stride = max(1, math.ceil(k / TRAIL_MAX_ROWS))
    rows = sorted(set(range(0, k, stride)) | {k - 1})
    strips = []
    for r in rows:
        sub = np.unique(np.linspace(0, r, min(r + 1, TRAIL_MAX_POINTS)).round().astype(int))
        strips.append(pts[sub] if len(sub) > 1 else np.repeat(pts[sub], 2, axis=0))
    tt, ss = t[ok][rows], steps[ok][rows]
    rec.send_columns(f"{base}/trail", indexes=_indexes(tt, ss),
                     columns=rr.LineStrips3D.columns(strips=strips))
    rec.log(f"{base}/trail", rr.LineStrips3D.from_fields(radii=0.08, colors=[color]), static=True)
    dive = ep.loops.get("diving")
    if dive is not None:
        zref = np.asarray(dive.reference, dtype=float)[ok]
        ref = np.column_stack([pts[:, 0], pts[:, 1], zref])
        rec.log(f"{base}/depth_reference",
                rr.LineStrips3D([ref], radii=0.05, colors=[REFERENCE_COLOR]), static=True)
    steer = ep.loops.get("steering")
    if steer is not None:
        psi_ref = np.radians(np.asarray(steer.reference, dtype=float))[ok]
        n = 6.0  # m
        vectors = np.column_stack([n * np.cos(psi_ref), n * np.sin(psi_ref), np.zeros(k)])
        rec.send_columns(f"{base}/heading_reference", indexes=_indexes(t[ok], steps[ok]),
                         columns=rr.Arrows3D.columns(origins=pts, vectors=vectors))
        rec.log(f"{base}/heading_reference",
                rr.Arrows3D.from_fields(radii=0.04, colors=[REFERENCE_COLOR]), static=True)


def _metrics_markdown(name: str, ep: EpisodeResult, reconstructed: bool) -> str:
    lines = [f"# {name}", "",
             (f"Scenario **{ep.scenario}** on the **{ep.plant}** plant, {len(ep.t)} samples "
              f"({float(ep.t[-1]) if len(ep.t) else 0.0:.2f} s)."), ""]
    if ep.diverged:
        at = "" if ep.diverged_at is None else f" at t = {ep.diverged_at:.2f} s"
        lines += [f"**DIVERGED{at}: {ep.reason}** (penalty fitness)", ""]
    lines += ["| loop | OV | IAE | ITAE | IAVU | fitness |", "|---|---|---|---|---|---|"]
    for p, lp in ep.loops.items():
        m = lp.metrics.as_dict()
        lines.append(f"| {p} ({PLANES[p].output}, {lp.unit}) | "
                     + " | ".join(_fmt(m[k]) for k in METRIC_KEYS) + f" | {_fmt(lp.fitness)} |")
    lines += ["", f"Episode fitness: **{_fmt(ep.fitness)}**", "",
              f"MPC solves: {ep.mpc_solves}, fallbacks: {ep.mpc_fallbacks}.", ""]
    gains = ep.controller.to_dict() if hasattr(ep.controller, "to_dict") else {}
    if gains:
        lines += ["Controller:", "", "```", _compact(gains), "```", ""]
    lines.append("Units: OV in %, IAE/ITAE on psi in deg or z in m, IAVU on the fin in deg.")
    if reconstructed:
        lines += ["", ("The 3D pose is a display reconstruction from the linear-plant states "
                       "(x' = U cos psi - v sin psi, y' = U sin psi + v cos psi; z and theta from "
                       "the diving states or the scenario's initial depth).")]
    return "\n".join(lines)


def _compact(data: Any) -> str:
    import json

    return json.dumps(data, default=str, indent=1)


def log_episode(rec: rr.RecordingStream, ep: EpisodeResult, name: str, *, index: int = 0,
                speed: float | None = None, scenario: Scenario | None = None,
                geometry: VehicleGeometry | None = None) -> EpisodeLayout:
    """Log one episode under ``episodes/<name>`` (layout in the module docstring)."""
    name = safe_name(name)
    root = f"{ROOT}/{name}"
    color = PALETTE[index % len(PALETTE)]
    geo = geometry or vehicle_geometry()
    t = np.asarray(ep.t, dtype=float)
    k = len(t)
    steps = np.arange(k)
    reconstructed = ep.pose is None
    if k:
        pose = display_pose(ep, speed=speed, scenario=scenario)
        acts = None if ep.actuators is None else np.asarray(ep.actuators, dtype=float)
        if acts is not None:
            fins, rpm = acts[:, :4], acts[:, PROPELLER_COLUMN]
        else:  # linear plant: the fins are where the applied commands put them
            fins = np.zeros((k, 4))
            for p, col in (("steering", 0), ("diving", 1)):
                if p in ep.loops:
                    fins[:, col] = ep.loops[p].applied
            rpm = None
        _log_vehicle(rec, f"{root}/scene", geo, t, steps, pose, fins, rpm)
        _log_paths(rec, f"{root}/scene", ep, t, steps, pose, color)

        for p, lp in ep.loops.items():
            spec = PLANES[p]
            unit = lp.unit
            ref, out = np.asarray(lp.reference, float), np.asarray(lp.output, float)
            _series(rec, f"{root}/{p}/reference", t, steps, ref,
                    name=f"{name}: {spec.output} reference ({unit})", color=REFERENCE_COLOR,
                    width=1.5)
            _series(rec, f"{root}/{p}/output", t, steps, out,
                    name=f"{name}: {spec.output} ({unit})", color=color)
            _series(rec, f"{root}/{p}/error", t, steps, ref - out,
                    name=f"{name}: {spec.output} error ({unit})", color=color)
            _series(rec, f"{root}/{p}/command", t, steps, np.degrees(lp.command),
                    name=f"{name}: {spec.input} command (deg)", color=_shade(color, 0.5),
                    width=1.5)
            _series(rec, f"{root}/{p}/applied", t, steps, np.degrees(lp.applied),
                    name=f"{name}: {spec.input} applied (deg)", color=_shade(color, -0.35),
                    width=1.5)
        if acts is not None:
            for j, a in enumerate(ACTUATOR_NAMES):
                values = acts[:, j] if a == "n_rpm" else np.degrees(acts[:, j])
                unit = "rpm" if a == "n_rpm" else "deg"
                _series(rec, f"{root}/actuators/{a}", t, steps, values,
                        name=f"{name}: {a} actual ({unit})", color=color)

        # metrics: scalars at the last sample
        last_t, last_k = t[-1:], steps[-1:]
        for p, lp in ep.loops.items():
            m = lp.metrics.as_dict()
            for key in (*METRIC_KEYS, "fitness"):
                value = lp.fitness if key == "fitness" else m[key]
                rec.send_columns(f"{root}/metrics/{p}/{key}", indexes=_indexes(last_t, last_k),
                                 columns=rr.Scalars.columns(scalars=[float(value)]))
        rec.send_columns(f"{root}/metrics/fitness", indexes=_indexes(last_t, last_k),
                         columns=rr.Scalars.columns(scalars=[float(ep.fitness)]))
    rec.log(f"{root}/metrics", rr.TextDocument(_metrics_markdown(name, ep, reconstructed),
                                               media_type=rr.MediaType.MARKDOWN), static=True)

    # events
    texts = [f"{name}: scenario {ep.scenario} on the {ep.plant} plant"
             + (" (3D pose: display reconstruction)" if reconstructed else "")]
    levels = ["INFO"]
    ev_t, ev_k = [0.0], [0]
    end_t = float(t[-1]) if k else 0.0
    if ep.diverged:
        at = ep.diverged_at if ep.diverged_at is not None else end_t
        texts.append(f"{name}: DIVERGED at t = {at:.2f} s: {ep.reason}; penalty fitness "
                     f"{_fmt(ep.fitness)}")
        levels.append("ERROR")
        ev_t.append(float(at))
        ev_k.append(k)
    else:
        texts.append(f"{name}: finished, fitness {_fmt(ep.fitness)}")
        levels.append("INFO")
        ev_t.append(end_t)
        ev_k.append(max(k - 1, 0))
    rec.send_columns(f"{root}/events", indexes=_indexes(np.array(ev_t), np.array(ev_k)),
                     columns=rr.TextLog.columns(text=texts, level=levels))
    start = (0.0, 0.0, 0.0)
    if k and np.all(np.isfinite(pose[0, :3])):
        start = tuple(float(v) for v in pose[0, :3])
    return EpisodeLayout(name, root, tuple(ep.loops), ep.actuators is not None, reconstructed,
                         bool(ep.diverged), color, start)  # type: ignore[arg-type]


def log_episodes(rec: rr.RecordingStream, episodes: Sequence[EpisodeResult], *,
                 names: Sequence[str] | None = None, speed: float | Sequence[float] | None = None,
                 scenarios: Scenario | Sequence[Scenario | None] | Mapping[str, Scenario] | None
                 = None) -> list[EpisodeLayout]:
    """Log ``episodes`` into ``rec`` (plus the static NED world declaration); see the module
    docstring. ``speed`` / ``scenarios`` (one, one per episode, or by scenario name) are only used
    to reconstruct the display pose of linear-plant episodes of non-preset scenarios."""
    episodes = _as_list(episodes)
    labels = episode_names(episodes, names)
    speeds = _per_episode(speed, len(episodes), "speed")
    if isinstance(scenarios, Mapping):
        scs = [scenarios.get(ep.scenario) for ep in episodes]
    else:
        scs = _per_episode(scenarios, len(episodes), "scenarios")
    rec.log(ROOT, rr.ViewCoordinates.FRD, static=True)  # NED: x north, y east, z down
    geo = vehicle_geometry()
    return [log_episode(rec, ep, n, index=i, speed=speeds[i], scenario=scs[i], geometry=geo)
            for i, (ep, n) in enumerate(zip(episodes, labels))]


def _as_list(episodes: Any) -> list[EpisodeResult]:
    if isinstance(episodes, EpisodeResult):
        return [episodes]
    out = list(episodes)
    for i, ep in enumerate(out):
        if not isinstance(ep, EpisodeResult):
            raise InputError(f"episodes[{i}]: expected an EpisodeResult, got {type(ep).__name__}")
    return out


def _per_episode(value: Any, n: int, what: str) -> list[Any]:
    if value is None or isinstance(value, (int, float, Scenario)):
        return [value] * n
    values = list(value)
    if len(values) != n:
        raise InputError(f"{what}: expected one value or {n}, got {len(values)}")
    return values
