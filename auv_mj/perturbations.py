"""Perturbed plants: Monte Carlo families of mismatched vehicles, their batched evaluation, and the
robust-fitness section of the experiment configs.

The MPC always keeps its nominal linear model; a perturbation changes only the plant it drives, so
every family below measures the effect of a model mismatch.

Families (``spread`` is the one size knob; every draw is uniform unless said otherwise):

==================  ==========================================================================
``coefficients``    hydrodynamic coefficients times ``1 + spread * U(-1, 1)``; ``group``
                    ``all`` (default), ``added_mass`` (the ``*dot`` terms), ``damping`` (the
                    velocity terms and, with ``crossflow: true``, the default, the cross-flow drag
                    coefficients ``cdy``, ``cdz``) or ``control`` (fin and propeller terms);
                    ``mode`` ``per_coefficient`` (default: an independent factor for every
                    coefficient) or ``per_group`` (one factor per group). ``spread`` < 1.
``weight_buoyancy`` buoyancy (``vary: buoyancy``, default), weight (``weight``) or both
                    (``both``, independent draws) times ``1 + spread * U(-1, 1)``; the
                    vehicle is no longer neutral. ``spread`` < 1.
``cg_offset``       the CG moved by ``spread * U(-1, 1)`` m along each of ``axes`` (default
                    ``[x, y, z]``, body FRD); the inertia about the CB is kept.
``current``         a constant horizontal ocean current of speed ``spread * U(0, 1)`` m/s and a
                    direction U(0, 360) deg (added to the plant's own current).
``sensor_noise``    Gaussian noise on every fed-back state with ``spread`` times the standard
                    deviations ``std`` (default :data:`DEFAULT_NOISE_STD`); each sample is a
                    different, seeded noise sequence (the same for every controller).
``fin_servo``       the fin servo's time constant times ``1 + spread * U(0, 1)`` (slower only).
``input_delay``     an input delay of U{1..spread} control samples (``spread`` an integer).
``speed``           the vehicle runs at ``(1 + spread * U(-1, 1))`` times the scenario's speed
                    while the MPC's model keeps the nominal speed; the propeller limit is raised
                    when the sampled speed needs it (the propeller is not what this family tests).
``combined``        several of the above at once: ``members`` is a list of family entries (their
                    ``samples`` are ignored; the combined entry's count rules).
==================  ==========================================================================

Seeding and common random numbers: sample ``i`` of the family labelled ``name`` is drawn from
``SeedSequence([seed, crc32(name), i])`` alone, so it depends neither on the other families of a
set, nor on the order or the place (process, worker) it is drawn in; every controller is evaluated
on the very same samples.

Evaluation: :func:`evaluate_pairs` runs any list of (controller, plant sample) pairs; pairs whose
samples share the scenario and plant options (everything but the vehicle parameters) run as one
MuJoCo batch with one :class:`VehicleParams` per vehicle. Samples of the ``current``,
``sensor_noise``, ``input_delay`` and ``speed`` families differ in those options, so each of them
is its own batch (of all controllers) - the closed-loop layer takes one current, one noise seed
and one delay per batch.
"""

from __future__ import annotations

import dataclasses
import math
import zlib
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any

import numpy as np

from auv_mj.closedloop import Controller, EpisodeResult, MPCOptions, PlantOptions, run_episodes
from auv_mj.errors import InputError
from auv_mj.scenarios import PLANES, Scenario
from auv_mj.vehicle.constants import COEFFICIENTS, VehicleParams, coefficient_groups

__all__ = [
    "DEFAULT_NOISE_STD",
    "FAMILIES",
    "FamilySpec",
    "PlantSample",
    "RobustStatistic",
    "describe_sample",
    "evaluate_pairs",
    "evaluate_plant_set",
    "fin_saturation",
    "linear_sample",
    "nominal_sample",
    "parse_families",
    "parse_family",
    "parse_robust_fitness",
    "plant_set_summary",
    "robust_plant_set",
    "run_on_plant_set",
    "sample_family",
    "sample_plants",
]

#: Default standard deviations of the feedback noise (SI: m/s, rad/s, rad, m), per plane and state:
#: a DVL-class velocity (0.02 m/s), a gyro (0.2 deg/s), an AHRS (heading 0.5 deg, pitch 0.2 deg)
#: and a pressure depth sensor (5 cm).
DEFAULT_NOISE_STD: Mapping[str, tuple[float, ...]] = MappingProxyType({
    "steering": (0.02, math.radians(0.2), math.radians(0.5)),
    "diving": (0.02, math.radians(0.2), math.radians(0.2), 0.05),
})

DEFAULT_MPC = MPCOptions()
COEFFICIENT_GROUPS = ("all", "added_mass", "damping", "control")
_AXES = ("x", "y", "z")


# ---- family specs ---------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class FamilySpec:
    """One validated family entry: label, family, number of samples, spread, family options."""

    name: str
    family: str
    samples: int
    spread: float
    options: Mapping[str, Any]
    members: tuple[FamilySpec, ...] = ()

    def to_dict(self) -> dict[str, Any]:
        """Plain data (round-trips through :func:`parse_family`)."""
        out: dict[str, Any] = {"name": self.name, "family": self.family, "samples": self.samples}
        if self.family == "combined":
            out["members"] = [m.to_dict() for m in self.members]
            for m in out["members"]:
                m.pop("samples", None)
                m.pop("name", None)
        else:
            out["spread"] = self.spread
        out.update({k: _plain(v) for k, v in self.options.items()})
        return out


@dataclasses.dataclass(frozen=True)
class _Family:
    description: str
    options: Mapping[str, Any]  # option -> default
    spread_max: float | None  # exclusive upper bound of the spread (None: none)
    integer: bool = False
    mujoco_only: bool = True  # perturbs what only the MuJoCo plant has (vehicle, water)


FAMILIES: Mapping[str, _Family] = MappingProxyType({
    "coefficients": _Family("hydrodynamic coefficients x (1 + spread U(-1, 1))",
                            {"group": "all", "mode": "per_coefficient", "crossflow": True}, 1.0),
    "weight_buoyancy": _Family("buoyancy and/or weight x (1 + spread U(-1, 1))",
                               {"vary": "buoyancy"}, 1.0),
    "cg_offset": _Family("CG moved by spread U(-1, 1) m per axis", {"axes": list(_AXES)}, None),
    "current": _Family("constant current of speed spread U(0, 1) m/s, random direction", {}, None),
    "sensor_noise": _Family("feedback noise of spread x the standard deviations", {"std": None},
                            None, mujoco_only=False),
    "fin_servo": _Family("fin servo time constant x (1 + spread U(0, 1))", {}, None),
    "input_delay": _Family("input delay of U{1..spread} samples", {}, None, integer=True,
                           mujoco_only=False),
    "speed": _Family("surge speed x (1 + spread U(-1, 1)), MPC model at the nominal speed", {},
                     1.0, mujoco_only=False),
    "combined": _Family("several families at once (members)", {}, None),
})


def _plain(value: Any) -> Any:
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def _num(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where}: must be a finite number, got {value!r}")
    return float(value)


def _int(value: Any, where: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def _choice(value: Any, where: str, choices: Sequence[str]) -> str:
    if not isinstance(value, str) or value not in choices:
        raise InputError(f"{where}: unknown value {value!r}; expected one of {list(choices)}")
    return value


def _default_name(family: str, options: Mapping[str, Any]) -> str:
    if family == "coefficients" and options.get("group", "all") != "all":
        return f"coefficients_{options['group']}"
    return family


def parse_family(data: Any, where: str = "family", *, member: bool = False) -> FamilySpec:
    """Validate one family entry ``{family, name?, samples, spread, <options>}``.

    Raises :class:`InputError` naming the key: unknown family or option, a negative spread, a
    spread beyond the family's range, a non-integer sample count...
    """
    if not isinstance(data, Mapping):
        raise InputError(f"{where}: must be a mapping with at least 'family' and 'spread'")
    if "family" not in data:
        raise InputError(f"{where}: missing key 'family'; expected one of {sorted(FAMILIES)}")
    family = data["family"]
    if not isinstance(family, str) or family not in FAMILIES:
        raise InputError(f"{where}.family: unknown perturbation family {family!r}; expected one "
                         f"of {sorted(FAMILIES)}")
    info = FAMILIES[family]
    allowed = {"family", "name", "samples"} | set(info.options)
    allowed |= {"members"} if family == "combined" else {"spread"}
    unknown = sorted(set(map(str, data)) - allowed)
    if unknown:
        raise InputError(f"{where}: unknown key(s) {unknown} for the {family} family; expected "
                         f"{sorted(allowed)}")
    if member:
        samples = 1
    else:
        if "samples" not in data:
            raise InputError(f"{where}: missing key 'samples' (the number of perturbed plants)")
        samples = _int(data["samples"], f"{where}.samples", 1)
    options = _family_options(family, data, where)
    members: tuple[FamilySpec, ...] = ()
    spread = 0.0
    if family == "combined":
        mlist = data.get("members")
        if not isinstance(mlist, list) or not mlist:
            raise InputError(f"{where}.members: must be a non-empty list of family entries")
        built = []
        for i, m in enumerate(mlist):
            if isinstance(m, Mapping) and m.get("family") == "combined":
                raise InputError(f"{where}.members[{i}]: a combined family cannot nest another")
            built.append(parse_family(m, f"{where}.members[{i}]", member=True))
        members = tuple(built)
    else:
        if "spread" not in data:
            raise InputError(f"{where}: missing key 'spread'")
        spread = _num(data["spread"], f"{where}.spread")
        if spread < 0:
            raise InputError(f"{where}.spread: must be >= 0, got {spread:g}")
        if info.spread_max is not None and not spread < info.spread_max:
            raise InputError(f"{where}.spread: the {family} family needs a spread below "
                             f"{info.spread_max:g} (factors must stay positive), got {spread:g}")
        if info.integer and spread != int(spread):
            raise InputError(f"{where}.spread: the {family} family needs an integer number of "
                             f"samples, got {spread:g}")
    name = data.get("name", _default_name(family, options))
    if not isinstance(name, str) or not name.strip():
        raise InputError(f"{where}.name: must be a non-empty string, got {name!r}")
    if name in ("linear", "nominal"):
        raise InputError(f"{where}.name: {name!r} is reserved for the unperturbed conditions")
    return FamilySpec(name, family, samples, spread, MappingProxyType(options), members)


def _family_options(family: str, data: Mapping[str, Any], where: str) -> dict[str, Any]:
    info = FAMILIES[family]
    opts = {k: data.get(k, v) for k, v in info.options.items()}
    if family == "coefficients":
        _choice(opts["group"], f"{where}.group", COEFFICIENT_GROUPS)
        _choice(opts["mode"], f"{where}.mode", ("per_coefficient", "per_group"))
        if not isinstance(opts["crossflow"], bool):
            raise InputError(f"{where}.crossflow: must be true or false")
    elif family == "weight_buoyancy":
        _choice(opts["vary"], f"{where}.vary", ("buoyancy", "weight", "both"))
    elif family == "cg_offset":
        axes = opts["axes"]
        if (not isinstance(axes, (list, tuple)) or not axes
                or any(a not in _AXES for a in axes) or len(set(axes)) != len(axes)):
            raise InputError(f"{where}.axes: must be a non-empty list of distinct axes from "
                             f"{list(_AXES)}, got {axes!r}")
        opts["axes"] = [a for a in _AXES if a in axes]
    elif family == "sensor_noise":
        std = opts["std"]
        if std is None:
            opts["std"] = {p: list(s) for p, s in DEFAULT_NOISE_STD.items()}
        else:
            if not isinstance(std, Mapping) or not std:
                raise InputError(f"{where}.std: must map planes to standard deviations")
            out = {}
            for plane, values in std.items():
                if plane not in PLANES:
                    raise InputError(f"{where}.std: unknown plane {plane!r}; expected one of "
                                     f"{sorted(PLANES)}")
                n = len(PLANES[plane].states)
                if not isinstance(values, (list, tuple)) or len(values) != n:
                    raise InputError(f"{where}.std.{plane}: needs {n} standard deviations "
                                     f"({', '.join(PLANES[plane].states)})")
                vals = [_num(v, f"{where}.std.{plane}") for v in values]
                if any(v < 0 for v in vals):
                    raise InputError(f"{where}.std.{plane}: standard deviations must be >= 0")
                out[plane] = vals
            opts["std"] = out
    return opts


def parse_families(data: Any, where: str = "families") -> tuple[FamilySpec, ...]:
    """A list of family entries with distinct labels."""
    if not isinstance(data, list) or not data:
        raise InputError(f"{where}: must be a non-empty list of family entries")
    out = [parse_family(d, f"{where}[{i}]") for i, d in enumerate(data)]
    seen: set[str] = set()
    for i, f in enumerate(out):
        if f.name in seen:
            raise InputError(f"{where}[{i}].name: duplicate family label {f.name!r}; give each "
                             f"entry a distinct 'name'")
        seen.add(f.name)
    return tuple(out)


# ---- samples --------------------------------------------------------------------------------------
@dataclasses.dataclass(frozen=True)
class PlantSample:
    """One plant of a set: the condition it belongs to, its index, the plant options (``params``:
    the perturbed vehicle), the scenario-speed factor and the sampled values (for the report)."""

    condition: str
    index: int
    plant: PlantOptions
    speed_factor: float = 1.0
    values: Mapping[str, Any] = dataclasses.field(default_factory=dict)

    def scenario(self, base: Scenario) -> Scenario:
        """The scenario this plant runs (the base one, at the sampled speed)."""
        if self.speed_factor == 1.0:
            return base
        return dataclasses.replace(base, speed=base.speed * self.speed_factor)


def linear_sample(base: PlantOptions) -> PlantSample:
    """The MPC's own discrete linear model as the plant (the paper's setting)."""
    return PlantSample("linear", 0, dataclasses.replace(base, kind="linear"))


def nominal_sample(base: PlantOptions, condition: str = "nominal") -> PlantSample:
    """The unperturbed plant of ``base`` (on the MuJoCo plant its propeller limit is folded into
    the vehicle, as in the perturbed samples, so that they all share one batch)."""
    if base.kind == "mujoco":
        base = dataclasses.replace(base, params=base.vehicle(), rpm_limit=None)
    return PlantSample(condition, 0, base)


@dataclasses.dataclass
class _Draft:
    vehicle: VehicleParams
    current: np.ndarray
    noise: dict[str, list[float]] | None
    noise_seed: int
    delay: int
    speed_factor: float
    values: dict[str, Any]


def _sample_rng(seed: int, name: str, index: int, member: int | None = None) -> np.random.Generator:
    entropy = [int(seed), zlib.crc32(name.encode()), int(index)]
    if member is not None:
        entropy.append(int(member) + 1)
    return np.random.default_rng(np.random.SeedSequence(entropy))


def _apply(draft: _Draft, spec: FamilySpec, rng: np.random.Generator, prefix: str = "") -> None:
    s, o, v = spec.spread, spec.options, draft.values
    fam = spec.family
    if fam == "coefficients":
        groups = ["added_mass", "damping", "control"] if o["group"] == "all" else [o["group"]]
        names = [n for g in groups for n in coefficient_groups()[g]]
        order = [n for n in COEFFICIENTS if n in set(names)]
        table = dict(draft.vehicle.coefficients)
        extra: dict[str, float] = {}
        cross = o["crossflow"] and "damping" in groups
        if o["mode"] == "per_coefficient":
            f = 1.0 + s * rng.uniform(-1.0, 1.0, len(order) + (2 if cross else 0))
            factors = dict(zip(order, f[:len(order)], strict=True))
            if cross:
                extra = {"cdy": float(f[-2]), "cdz": float(f[-1])}
        else:
            f = 1.0 + s * rng.uniform(-1.0, 1.0, len(groups))
            gf = dict(zip(groups, f, strict=True))
            factors = {n: gf[g] for g in groups for n in coefficient_groups()[g]}
            if cross:
                extra = {"cdy": float(gf["damping"]), "cdz": float(gf["damping"])}
            v[f"{prefix}group_factors"] = {g: float(x) for g, x in gf.items()}
        for n, x in factors.items():
            table[n] = table[n] * float(x)
        veh = dataclasses.replace(draft.vehicle, coefficients=MappingProxyType(table))
        if extra:
            veh = dataclasses.replace(veh, cdy=veh.cdy * extra["cdy"], cdz=veh.cdz * extra["cdz"])
        draft.vehicle = veh
        allf = np.array([*factors.values(), *extra.values()], dtype=float)
        v[f"{prefix}factors"] = {**{n: float(x) for n, x in factors.items()}, **extra}
        v[f"{prefix}max_factor_deviation"] = float(np.max(np.abs(allf - 1.0))) if allf.size else 0.0
    elif fam == "weight_buoyancy":
        veh = draft.vehicle
        which = o["vary"]
        d_b = s * rng.uniform(-1.0, 1.0) if which in ("buoyancy", "both") else 0.0
        d_w = s * rng.uniform(-1.0, 1.0) if which in ("weight", "both") else 0.0
        draft.vehicle = dataclasses.replace(veh, buoyancy=veh.buoyancy * (1.0 + d_b),
                                            weight=veh.weight * (1.0 + d_w))
        v[f"{prefix}buoyancy_minus_weight_N"] = draft.vehicle.buoyancy - draft.vehicle.weight
        v[f"{prefix}buoyancy_change"] = d_b
        v[f"{prefix}weight_change"] = d_w
    elif fam == "cg_offset":
        off = np.zeros(3)
        for ax in o["axes"]:
            off[_AXES.index(ax)] = s * rng.uniform(-1.0, 1.0)
        r_g = tuple(float(a + b) for a, b in zip(draft.vehicle.r_g, off, strict=True))
        draft.vehicle = dataclasses.replace(draft.vehicle, r_g=r_g)
        v.update({f"{prefix}cg_d{ax}_m": float(off[i]) for i, ax in enumerate(_AXES)})
    elif fam == "current":
        speed = s * rng.uniform(0.0, 1.0)
        direction = rng.uniform(0.0, 2.0 * math.pi)
        c = np.array([speed * math.cos(direction), speed * math.sin(direction), 0.0])
        draft.current = draft.current + c
        v[f"{prefix}current_speed"] = float(speed)
        v[f"{prefix}current_direction_deg"] = math.degrees(direction)
    elif fam == "sensor_noise":
        draft.noise = {p: [s * x for x in std] for p, std in o["std"].items()}
        draft.noise_seed = int(rng.integers(0, 2**31 - 1))
        v[f"{prefix}noise_level"] = s
        v[f"{prefix}noise_seed"] = draft.noise_seed
    elif fam == "fin_servo":
        factor = 1.0 + s * rng.uniform(0.0, 1.0)
        tau = draft.vehicle.fin_time_constant * factor
        draft.vehicle = dataclasses.replace(draft.vehicle, fin_time_constant=tau)
        v[f"{prefix}fin_time_constant_s"] = tau
    elif fam == "input_delay":
        d = int(rng.integers(1, int(s) + 1)) if s >= 1 else 0
        draft.delay += d
        v[f"{prefix}delay_steps"] = d
    elif fam == "speed":
        factor = 1.0 + s * rng.uniform(-1.0, 1.0)
        draft.speed_factor *= factor
        v[f"{prefix}speed_factor"] = factor
    else:  # pragma: no cover - parse_family rejects unknown families
        raise InputError(f"unknown perturbation family {fam!r}")


def sample_family(spec: FamilySpec, base: PlantOptions, seed: int) -> list[PlantSample]:
    """The ``spec.samples`` plants of one family around ``base`` (seeded, see the module doc)."""
    kinds = [m.family for m in spec.members] if spec.family == "combined" else [spec.family]
    if base.kind != "mujoco":
        bad = [f for f in kinds if FAMILIES[f].mujoco_only]
        if bad:
            raise InputError(f"family {spec.name!r}: {', '.join(sorted(set(bad)))} perturbs the "
                             f"MuJoCo vehicle or its water, so it needs the mujoco plant (plant "
                             f"kind is {base.kind!r}; the linear plant takes sensor_noise, "
                             f"input_delay and speed)")
    out = []
    for i in range(spec.samples):
        draft = _Draft(vehicle=base.vehicle() if base.kind == "mujoco" else base.params,
                       current=np.asarray(base.current_ned, dtype=float).copy(),
                       noise=None if not base.feedback_noise else
                       {p: list(s) for p, s in base.feedback_noise.items()},
                       noise_seed=base.noise_seed, delay=base.input_delay_steps,
                       speed_factor=1.0, values={})
        if spec.family == "combined":
            for j, m in enumerate(spec.members):
                _apply(draft, m, _sample_rng(seed, spec.name, i, j), prefix=f"{m.family}.")
        else:
            _apply(draft, spec, _sample_rng(seed, spec.name, i))
        plant = dataclasses.replace(
            base, params=draft.vehicle, rpm_limit=None if base.kind == "mujoco" else base.rpm_limit,
            current_ned=tuple(float(x) for x in draft.current),
            feedback_noise=draft.noise, noise_seed=draft.noise_seed if draft.noise else 0,
            input_delay_steps=int(draft.delay))
        out.append(PlantSample(spec.name, i, plant, float(draft.speed_factor),
                               MappingProxyType(draft.values)))
    return out


def sample_plants(families: Sequence[FamilySpec], base: PlantOptions, seed: int) -> list[PlantSample]:
    """Every family's samples, in order."""
    return [s for f in families for s in sample_family(f, base, seed)]


# ---- evaluation ----------------------------------------------------------------------------------
def _noise_key(noise: Mapping[str, Sequence[float]] | None) -> tuple:
    if not noise:
        return ()
    return tuple(sorted((p, tuple(float(x) for x in s)) for p, s in noise.items()))


def _prepared(scenario: Scenario, sample: PlantSample, mpc: MPCOptions
              ) -> tuple[Scenario, PlantOptions, MPCOptions]:
    """The scenario, plant and MPC options a sample runs with."""
    sc = sample.scenario(scenario)
    plant, opts = sample.plant, mpc
    if sample.speed_factor != 1.0:
        # the MPC keeps the nominal model: that is the mismatch
        opts = dataclasses.replace(mpc, model_speed=scenario.speed if mpc.model_speed is None
                                   else mpc.model_speed)
        if plant.kind == "mujoco":
            needed = plant.params.rpm_for_speed(sc.speed)
            limit = plant.rpm_limit if plant.rpm_limit is not None else plant.params.rpm_limit
            if needed > limit:
                plant = dataclasses.replace(plant, rpm_limit=float(math.ceil(needed * 1.05 / 100.0)
                                                                   * 100.0))
    return sc, plant, opts


def _group_key(sc: Scenario, plant: PlantOptions, opts: MPCOptions) -> tuple:
    fields = tuple((f.name, getattr(plant, f.name)) for f in dataclasses.fields(plant)
                   if f.name not in ("params", "feedback_noise"))
    return (sc.speed, fields, _noise_key(plant.feedback_noise), opts.model_speed)


def evaluate_pairs(scenario: Scenario, pairs: Sequence[tuple[Controller, PlantSample]], *,
                   mpc: MPCOptions = DEFAULT_MPC, weights: Any = None,
                   max_batch: int = 256) -> list[EpisodeResult]:
    """Run every (controller, plant sample) pair on ``scenario``; results in ``pairs`` order.

    Pairs whose samples share the scenario and plant options run as one batch (up to
    ``max_batch`` vehicles), each vehicle with its sample's parameters.
    """
    prepared = [_prepared(scenario, s, mpc) for _, s in pairs]
    groups: dict[tuple, list[int]] = {}
    for i, (sc, plant, opts) in enumerate(prepared):
        groups.setdefault(_group_key(sc, plant, opts), []).append(i)
    out: list[EpisodeResult | None] = [None] * len(pairs)
    for members in groups.values():
        for start in range(0, len(members), max_batch):
            idx = members[start:start + max_batch]
            sc, plant, opts = prepared[idx[0]]
            ctrls = [pairs[i][0] for i in idx]
            vehicles = ([prepared[i][1].params for i in idx] if plant.kind == "mujoco" else None)
            eps = run_episodes(sc, ctrls, plant=plant, mpc=opts, weights=weights,
                               vehicles=vehicles)
            for i, ep in zip(idx, eps, strict=True):
                out[i] = ep
    return out  # type: ignore[return-value]


def evaluate_plant_set(scenario: Scenario, controllers: Sequence[Controller],
                       plant_set: Sequence[PlantSample], *, mpc: MPCOptions = DEFAULT_MPC,
                       weights: Any = None) -> list[list[EpisodeResult]]:
    """Every controller on every plant of the set (common random numbers): ``[i_c][i_p]``."""
    pairs = [(c, s) for s in plant_set for c in controllers]
    eps = evaluate_pairs(scenario, pairs, mpc=mpc, weights=weights)
    nc = len(controllers)
    return [[eps[p * nc + c] for p in range(len(plant_set))] for c in range(nc)]


def run_on_plant_set(scenario: Scenario, controllers: Sequence[Controller],
                     plant_set: Sequence[PlantSample], *, mpc: MPCOptions = DEFAULT_MPC,
                     weights: Any = None) -> np.ndarray:
    """Fitness of every controller on every plant of the set, ``(n_controllers, n_plants)``."""
    table = evaluate_plant_set(scenario, controllers, plant_set, mpc=mpc, weights=weights)
    return np.array([[ep.fitness for ep in row] for row in table], dtype=float).reshape(
        len(controllers), len(plant_set))


def fin_saturation(ep: EpisodeResult, limit_rad: float, tol: float = 1e-3) -> dict[str, float]:
    """Per loop, the fraction of the completed samples whose fin command sits at the limit."""
    out = {}
    for plane, lp in ep.loops.items():
        u = np.asarray(lp.command, dtype=float)
        out[plane] = float(np.mean(np.abs(u) >= limit_rad * (1.0 - tol))) if u.size else 0.0
    return out


# ---- robust fitness (experiment configs) ----------------------------------------------------------
ROBUST_STATISTICS = ("mean", "median", "worst", "percentile")
_ROBUST_KEYS = {"statistic", "percentile", "seed", "include_nominal", "families"}


@dataclasses.dataclass(frozen=True)
class RobustStatistic:
    """Reduce a row of fitness values over a plant set: mean, median, worst (max) or percentile
    (``numpy.percentile``, linear interpolation)."""

    statistic: str
    percentile: float | None = None

    def __call__(self, row: Sequence[float] | np.ndarray) -> float:
        x = np.asarray(row, dtype=float)
        if x.size == 0:
            raise ValueError("no fitness values to reduce")
        if self.statistic == "mean":
            return float(np.mean(x))
        if self.statistic == "median":
            return float(np.median(x))
        if self.statistic == "worst":
            return float(np.max(x))
        return float(np.percentile(x, self.percentile))


def parse_robust_fitness(value: Any) -> Mapping[str, Any]:
    """Validate an experiment config's ``robust:`` section and fill in the defaults.

    ``{statistic: mean|median|worst|percentile, percentile: P (0-100, with percentile), seed: S
    (default 0), include_nominal: true|false (default true: the unperturbed plant is one of the
    set), families: [family entries]}``. Returns plain data (it goes into the resolved config and
    its hash). Raises :class:`InputError` naming the key.
    """
    if not isinstance(value, Mapping):
        raise InputError("must be a mapping with 'statistic' and 'families'")
    unknown = sorted(set(map(str, value)) - _ROBUST_KEYS)
    if unknown:
        raise InputError(f"unknown key(s) {unknown}; expected {sorted(_ROBUST_KEYS)}")
    statistic = value.get("statistic", "mean")
    _choice(statistic, "statistic", ROBUST_STATISTICS)
    pct = value.get("percentile")
    if statistic == "percentile":
        if pct is None:
            raise InputError("percentile: give the percentile (0-100) of 'statistic: percentile'")
        pct = _num(pct, "percentile")
        if not 0.0 <= pct <= 100.0:
            raise InputError(f"percentile: must lie in [0, 100], got {pct:g}")
    elif pct is not None:
        raise InputError(f"percentile: only with 'statistic: percentile' (statistic is "
                         f"{statistic!r})")
    seed = _int(value.get("seed", 0), "seed", 0)
    include = value.get("include_nominal", True)
    if not isinstance(include, bool):
        raise InputError(f"include_nominal: must be true or false, got {include!r}")
    if "families" not in value:
        raise InputError("missing key 'families' (the perturbed plants to evaluate on)")
    families = parse_families(value["families"], "families")
    out: dict[str, Any] = {"statistic": statistic, "seed": seed, "include_nominal": include,
                           "families": [f.to_dict() for f in families]}
    if pct is not None:
        out["percentile"] = pct
    return out


def robust_plant_set(robust_cfg: Mapping[str, Any], plant_options: PlantOptions
                     ) -> tuple[list[PlantSample], RobustStatistic]:
    """The fixed, seeded plant set of a ``robust:`` section around the experiment's plant, and the
    statistic that turns a controller's row of fitness values into its robust fitness."""
    cfg = parse_robust_fitness(robust_cfg)
    families = parse_families(cfg["families"], "robust.families")
    plants = [nominal_sample(plant_options)] if cfg["include_nominal"] else []
    try:
        plants += sample_plants(families, plant_options, cfg["seed"])
    except InputError as exc:
        raise InputError(f"robust: {exc}") from None
    return plants, RobustStatistic(cfg["statistic"], cfg.get("percentile"))


def describe_sample(sample: PlantSample) -> str:
    """A one-line description of a sample's drawn values (report labels)."""
    parts = []
    for k, v in sample.values.items():
        if isinstance(v, Mapping) or k.endswith("noise_seed"):
            continue
        parts.append(f"{k}={v:.4g}" if isinstance(v, float) else f"{k}={v}")
    return ", ".join(parts) or sample.condition


def plant_set_summary(plant_set: Sequence[PlantSample]) -> list[dict[str, Any]]:
    """Plain data of a plant set (condition, index, values), for JSON."""
    return [{"condition": s.condition, "index": s.index, "speed_factor": s.speed_factor,
             "values": _plain(dict(s.values))} for s in plant_set]

