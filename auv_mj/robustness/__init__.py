"""Linear-model mismatch robustness study: do controllers tuned on the linear model survive the
nonlinear, perturbed vehicle?

* :mod:`auv_mj.robustness.config`: study configs (controllers per scenario, conditions, outputs);
* :mod:`auv_mj.robustness.run`: chunked, seeded execution on a serial / local-pool / Dask backend;
* :mod:`auv_mj.robustness.report`: statistics, tables, figures, Rerun recording, findings (the
  parts: ``summary``, ``tables``, ``figures``, ``reruns``, ``findings``).

The perturbation families and the batched evaluation live one layer down, in
:mod:`auv_mj.perturbations`. ``docs/robustness.md`` is the user guide.
"""

from auv_mj.robustness.config import RobustnessConfig, build_study_config, load_study_config
from auv_mj.robustness.run import run_robustness

__all__ = ["RobustnessConfig", "build_study_config", "load_study_config", "run_robustness"]
