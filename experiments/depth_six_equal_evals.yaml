# The six-way depth comparison at equal evaluations, with two strong modern references: CMA-ES
# (pycma) and differential evolution (scipy's defaults). Every algorithm gets a budget of 640
# evaluations (IBKA's at pop 10 and 30 iterations) and runs its own full schedule of the most whole
# iterations that fit (whole_iterations): IBKA 30 iterations = 640 evaluations, BKA 31 = 630, the
# others 63 = 640. The report compares every run's best-so-far at exactly 630 evaluations (the
# runs record each improvement with its evaluation count). The search is in log coordinates for
# the weights (they span 0.01-200), raw for the horizon.
name: depth_six_equal_evals
description: >
  Depth tracking (the feasible references of protocol section 2), W3, 640 evaluations per run,
  20 runs, eight algorithms.
scenario: depth_feasible
plant: {kind: linear}
weights: W3
search:
  coords: {q: log, r: log, horizon: raw}
algorithms: [ibka, bka, woa, {name: woa, label: woa_dim, options: {per_dimension: true}}, pso, ga,
  gwo, cmaes, de]
budget: {pop_size: 10, evaluations: 640, whole_iterations: true}
runs: 20
seed: 2025
variants:
  feasible_linear: {}
  feasible_mujoco:
    plant: {kind: mujoco, rpm_limit: 4500}   # 5 m/s needs 3979 rpm: the 1500 rpm limit is raised
  design_linear:
    scenario: depth_design
  design_mujoco:
    scenario: depth_design
    plant: {kind: mujoco}
