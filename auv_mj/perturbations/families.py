"""The perturbation families: their specs, defaults and the validation of a family entry.

The families, their options and the meaning of ``spread`` are described in
:mod:`auv_mj.perturbations`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from types import MappingProxyType
from typing import Any


from auv_mj.errors import InputError
from auv_mj.limits import check_size
from auv_mj.scenarios import PLANES
from auv_mj.study.yamlio import plain_data

#: Default standard deviations of the feedback noise (SI: m/s, rad/s, rad, m), per plane and state:
#: a DVL-class velocity (0.02 m/s), a gyro (0.2 deg/s), an AHRS (heading 0.5 deg, pitch 0.2 deg)
#: and a pressure depth sensor (5 cm).
DEFAULT_NOISE_STD: Mapping[str, tuple[float, ...]] = MappingProxyType({
    "steering": (0.02, math.radians(0.2), math.radians(0.5)),
    "diving": (0.02, math.radians(0.2), math.radians(0.2), 0.05),
})

COEFFICIENT_GROUPS = ("all", "added_mass", "damping", "control")
AXES = ("x", "y", "z")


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
        out.update({k: plain_data(v) for k, v in self.options.items()})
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
    "cg_offset": _Family("CG moved by spread U(-1, 1) m per axis", {"axes": list(AXES)}, None),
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


def number_value(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
        raise InputError(f"{where}: must be a finite number, got {value!r}")
    return float(value)


def int_value(value: Any, where: str, minimum: int) -> int:
    if isinstance(value, float) and math.isfinite(value) and value.is_integer():
        value = int(value)  # 1.0e4 is an integer
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise InputError(f"{where}: must be an integer >= {minimum}, got {value!r}")
    return int(value)


def choice_value(value: Any, where: str, choices: Sequence[str]) -> str:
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
        samples = int_value(data["samples"], f"{where}.samples", 1)
        check_size("samples", samples, f"{where}.samples")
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
        spread = number_value(data["spread"], f"{where}.spread")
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
        choice_value(opts["group"], f"{where}.group", COEFFICIENT_GROUPS)
        choice_value(opts["mode"], f"{where}.mode", ("per_coefficient", "per_group"))
        if not isinstance(opts["crossflow"], bool):
            raise InputError(f"{where}.crossflow: must be true or false")
    elif family == "weight_buoyancy":
        choice_value(opts["vary"], f"{where}.vary", ("buoyancy", "weight", "both"))
    elif family == "cg_offset":
        axes = opts["axes"]
        if (not isinstance(axes, (list, tuple)) or not axes
                or any(a not in AXES for a in axes) or len(set(axes)) != len(axes)):
            raise InputError(f"{where}.axes: must be a non-empty list of distinct axes from "
                             f"{list(AXES)}, got {axes!r}")
        opts["axes"] = [a for a in AXES if a in axes]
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
                vals = [number_value(v, f"{where}.std.{plane}") for v in values]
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
