# The tuners study (experiments/tuners.yaml) in under 3 minutes on 2 cores: linear plant, two
# shortened studies, 3 runs, budgets 30 and 60. `auv-mj run experiments/tuners_quick.yaml`.
# The design of tuners.yaml: the budget-independent tuners (CMA-ES, DE, TPE, GP, random search) run
# at 60 only and are read at 30 from their history; IBKA, BKA and PSO run at both budgets.
name: tuners_quick
description: >
  The tuners study in miniature (a smoke test of the pipeline, not a study): heading and the design-speed depth sine shortened, linear plant, 3 runs per tuner at budgets of 30 and 60 evaluations.
scenario: heading
plant: {kind: linear}
weights: W1
search:
  coords: log
algorithms: [ibka, bka, pso, cmaes, de, tpe, gp, random]
budget: {pop_size: 10, evaluations: 60}
runs: 3
seed: 2025
outputs: {figures: true, rerun: false}
variants:
  heading_linear_30:
    algorithms: [ibka, bka, pso]
    scenario: {preset: heading, duration: 10}
    weights: W1
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 30}
  heading_linear_60:
    scenario: {preset: heading, duration: 10}
    weights: W1
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 60}
  design_linear_30:
    algorithms: [ibka, bka, pso]
    scenario: {preset: depth_design, duration: 30}
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 30}
  design_linear_60:
    scenario: {preset: depth_design, duration: 30}
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 60}
