"""Controllers: linear MPC on OSQP (condensed formulation) and its helpers."""

from auv_mj.control.mpc import (
    DEFAULT_OSQP_SETTINGS,
    DEFAULT_SOFT_WEIGHT,
    DEFAULT_SOFT_WEIGHT_QUAD,
    MPC,
    WarmStart,
)
from auv_mj.control.prediction import clear_prediction_cache, get_prediction
from auv_mj.control.reference import reference_preview

__all__ = [
    "DEFAULT_OSQP_SETTINGS",
    "DEFAULT_SOFT_WEIGHT",
    "DEFAULT_SOFT_WEIGHT_QUAD",
    "MPC",
    "WarmStart",
    "clear_prediction_cache",
    "get_prediction",
    "reference_preview",
]
