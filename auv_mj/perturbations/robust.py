"""The robust-fitness section (``robust:``) of the experiment configs: a fixed, seeded plant set and
the statistic that reduces a controller's fitness over it."""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from auv_mj.closedloop import PlantOptions
from auv_mj.errors import InputError
from auv_mj.perturbations.families import choice_value, int_value, number_value, parse_families
from auv_mj.perturbations.sampling import PlantSample, nominal_sample, sample_plants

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
    choice_value(statistic, "statistic", ROBUST_STATISTICS)
    pct = value.get("percentile")
    if statistic == "percentile":
        if pct is None:
            raise InputError("percentile: give the percentile (0-100) of 'statistic: percentile'")
        pct = number_value(pct, "percentile")
        if not 0.0 <= pct <= 100.0:
            raise InputError(f"percentile: must lie in [0, 100], got {pct:g}")
    elif pct is not None:
        raise InputError(f"percentile: only with 'statistic: percentile' (statistic is "
                         f"{statistic!r})")
    seed = int_value(value.get("seed", 0), "seed", 0)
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
