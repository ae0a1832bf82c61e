"""Tables, statistics and figures for the experiment reports.

* :mod:`auv_mj.report.stats`: pure functions over per-run dicts (summaries, Mann-Whitney tests,
  convergence curves at equal iterations or equal evaluations); its docstring gives the run-dict
  format and the conventions (non-finite fitness, quantiles, confidence bands, step functions).
  Its basics are in :mod:`auv_mj.report.basics`, the curves in :mod:`auv_mj.report.convergence`
  (both re-exported by ``stats``).
* :mod:`auv_mj.report.figures`: convergence plots (PNG, Agg backend).

Nothing is imported here, so importing one submodule does not pull in the others.
"""
