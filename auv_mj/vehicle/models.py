"""Hydrodynamic model kinds: how a vehicle file's ``parameters`` section becomes a parameter object.

A vehicle file (``assets/<vehicle>/<vehicle>.yaml``) names its hydrodynamic model kind with
``model:``. Each kind is a :class:`HydroModel` registered here under that name; it reads and
validates the ``parameters`` mapping of the file (every parameter required, none unknown) and names
the parameter groups that the perturbation studies scale. The compiled, batched force kernel of a
kind is registered under the same name in the plant layer (:mod:`auv_mj.plant.kernel`).

Kinds:

* ``healey_lienard``: the coefficient model of the NPS AUV II (Healey & Lienard 1993;
  :class:`~auv_mj.vehicle.constants.VehicleParams`, :mod:`auv_mj.vehicle.hydrodynamics`).
* ``remus100``: the REMUS 100 of Fossen's MSS ``remus100.m`` (:class:`~auv_mj.vehicle.remus.RemusParams`).
"""

from __future__ import annotations

import abc
import dataclasses
import math
from collections.abc import Callable, Mapping
from types import MappingProxyType
from typing import Any

from auv_mj.errors import InputError
from auv_mj.vehicle.constants import COEFFICIENTS, VehicleParams, coefficient_groups
from auv_mj.vehicle.remus import RemusParams


class HydroModel(abc.ABC):
    """One hydrodynamic model kind: the parameter schema of the vehicle file."""

    #: The name a vehicle file gives in ``model:``.
    name: str = ""
    #: The actuators the force kernel reads, in activation order: ``(kind, plane)`` pairs.
    actuator_layout: tuple[tuple[str, str | None], ...] = ()
    #: Names of the actuators' input columns (``auv-mj simulate`` CSVs), in activation order.
    input_columns: tuple[str, ...] = ()
    #: Whether :mod:`auv_mj.linear` has a closed-form (``analytic``) linear model of this kind;
    #: without one the loops' linear models are the numeric linearisation of the plant.
    analytic_linear: bool = False

    @abc.abstractmethod
    def parse(self, table: Any, where: str) -> Any:
        """The parameter object from the file's ``parameters`` mapping; :class:`InputError` naming
        ``where`` and the key on bad input."""

    @abc.abstractmethod
    def parameter_groups(self) -> Mapping[str, tuple[str, ...]]:
        """Named groups of coefficients (perturbation families scale a group by one factor)."""


MODELS: dict[str, HydroModel] = {}


def register_model(name: str) -> Callable[[type[HydroModel]], type[HydroModel]]:
    """Class decorator: register a :class:`HydroModel` subclass under ``name``."""

    def wrap(cls: type[HydroModel]) -> type[HydroModel]:
        if name in MODELS:
            raise ValueError(f"hydrodynamic model {name!r} is registered twice")
        cls.name = name
        MODELS[name] = cls()
        return cls

    return wrap


def model_kind(name: Any, where: str = "model") -> HydroModel:
    """The registered kind ``name``; :class:`InputError` listing the known kinds otherwise."""
    if not isinstance(name, str) or name not in MODELS:
        raise InputError(f"{where}: unknown hydrodynamic model {name!r}; "
                         f"expected one of {sorted(MODELS)}")
    return MODELS[name]


def number(value: Any, where: str, *, positive: bool = False) -> float:
    """A finite float from a YAML scalar (ints accepted; booleans and strings are not)."""
    if isinstance(value, bool) or not isinstance(value, (int, float)):
        raise InputError(f"{where}: expected a number, got {value!r}")
    out = float(value)
    if not math.isfinite(out):
        raise InputError(f"{where}: must be finite, got {value!r}")
    if positive and not out > 0.0:
        raise InputError(f"{where}: must be positive, got {value!r}")
    return out


def exact_keys(table: Any, expected: list[str] | tuple[str, ...], where: str) -> Mapping[str, Any]:
    """``table`` as a mapping with exactly the ``expected`` keys (missing or unknown -> InputError)."""
    if not isinstance(table, Mapping):
        raise InputError(f"{where}: must be a mapping")
    missing = [k for k in expected if k not in table]
    unknown = [k for k in table if k not in expected]
    if missing:
        raise InputError(f"{where}: missing {', '.join(map(str, missing))}")
    if unknown:
        raise InputError(f"{where}: unknown key(s) {', '.join(map(str, unknown))}")
    return table


#: Parameters of the healey_lienard kind that must be positive.
_POSITIVE = {"rho", "length", "g", "weight", "buoyancy", "ix", "iy", "iz", "hull_height",
             "hull_breadth", "prop_speed_ratio", "min_speed_guard", "fin_limit_rad",
             "fin_time_constant", "prop_time_constant", "rpm_limit"}


@register_model("healey_lienard")
class HealeyLienard(HydroModel):
    """The NPS AUV II coefficient model: every :class:`VehicleParams` field, coefficients by name.

    Actuators: rudder (the steering loop's), stern planes (the diving loop's), bow plane port and
    starboard (no loop commands them: held at zero, as the protocol's MPC does), propeller."""

    actuator_layout = (("fin", "steering"), ("fin", "diving"), ("fin", None), ("fin", None),
                       ("propeller", None))
    input_columns = ("delta_r", "delta_s", "delta_bp", "delta_bs", "n_rpm")
    analytic_linear = True

    def parse(self, table: Any, where: str) -> VehicleParams:
        fields = [f.name for f in dataclasses.fields(VehicleParams)]
        table = exact_keys(table, fields, where)
        values: dict[str, Any] = {}
        for name in fields:
            raw, at = table[name], f"{where}.{name}"
            if name == "coefficients":
                coef = exact_keys(raw, tuple(COEFFICIENTS), at)
                values[name] = MappingProxyType(
                    {k: number(coef[k], f"{at}.{k}") for k in COEFFICIENTS})
            elif name in ("r_g", "r_b"):
                if not isinstance(raw, list) or len(raw) != 3:
                    raise InputError(f"{at}: expected [x, y, z] in m, got {raw!r}")
                values[name] = tuple(number(v, at) for v in raw)
            elif name == "n_strips":
                if isinstance(raw, bool) or not isinstance(raw, int) or raw < 2:
                    raise InputError(f"{at}: expected an integer >= 2, got {raw!r}")
                values[name] = raw
            else:
                values[name] = number(raw, at, positive=name in _POSITIVE)
        return VehicleParams(**values)

    def parameter_groups(self) -> Mapping[str, tuple[str, ...]]:
        return coefficient_groups()


#: Parameters of the remus100 kind that may be zero or negative (everything else must be positive).
_REMUS_SIGNED = {"r_g", "r_b", "fin_time_constant", "prop_time_constant", "kt_max", "kq_max",
                 "surge_damping_decay", "thrust_deduction"}


@register_model("remus100")
class Remus100(HydroModel):
    """The REMUS 100 of MSS ``remus100.m``: every :class:`RemusParams` field by name.

    Actuators: rudder (the steering loop's), stern planes (the diving loop's), propeller. The
    servo lags are both zero (none, as in the file) or both positive."""

    actuator_layout = (("fin", "steering"), ("fin", "diving"), ("propeller", None))
    input_columns = ("delta_r", "delta_s", "n_rpm")

    def parse(self, table: Any, where: str) -> RemusParams:
        fields = [f.name for f in dataclasses.fields(RemusParams)]
        table = exact_keys(table, fields, where)
        values: dict[str, Any] = {}
        for name in fields:
            raw, at = table[name], f"{where}.{name}"
            if name in ("r_g", "r_b"):
                if not isinstance(raw, list) or len(raw) != 3:
                    raise InputError(f"{at}: expected [x, y, z] in m, got {raw!r}")
                values[name] = tuple(number(v, at) for v in raw)
            elif name == "cross_flow_strips":
                if isinstance(raw, bool) or not isinstance(raw, int) or raw < 1:
                    raise InputError(f"{at}: expected an integer >= 1, got {raw!r}")
                values[name] = raw
            else:
                values[name] = number(raw, at, positive=name not in _REMUS_SIGNED)
        for name in ("fin_time_constant", "prop_time_constant", "surge_damping_decay",
                     "thrust_deduction"):
            if values[name] < 0.0:
                raise InputError(f"{where}.{name}: must be >= 0, got {values[name]!r}")
        if (values["fin_time_constant"] > 0.0) != (values["prop_time_constant"] > 0.0):
            raise InputError(f"{where}: fin_time_constant and prop_time_constant must both be 0 "
                             "(no actuator dynamics) or both positive")
        if not values["spheroid_scale"] * values["length"] > values["spheroid_scale"] * values["diameter"]:
            raise InputError(f"{where}: length must exceed diameter (a prolate spheroid)")
        if values["r_g"][2] - values["r_b"][2] <= 0.0:
            raise InputError(f"{where}: the CG must lie below the CB (r_g[2] > r_b[2]): the "
                             "roll and pitch damping come from the restoring frequency")
        return RemusParams(**values)

    def parameter_groups(self) -> Mapping[str, tuple[str, ...]]:
        """None: the file's model has no coefficient table for the ``coefficients`` perturbation
        family to scale (its numbers are physical parameters, not hydrodynamic derivatives)."""
        return MappingProxyType({})
