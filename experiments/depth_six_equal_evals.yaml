# The six-way depth comparison at equal evaluations, with two strong modern references: CMA-ES
# (pycma) and differential evolution (scipy's defaults). Every algorithm gets the same 640
# evaluations (IBKA's budget at pop 10 and 30 iterations); the search is in log coordinates for the
# weights (they span 0.01-200), raw for the horizon.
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
budget: {pop_size: 10, evaluations: 640}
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
