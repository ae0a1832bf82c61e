# Issue 15: which tuner reaches a good controller in the fewest closed-loop rollouts? IBKA and BKA
# (the paper's), PSO, CMA-ES, DE, two Bayesian optimisers (TPE, GP) and uniform random search, on
# heading (W1, the paper's 5 m/s step) and depth (W3: the feasible 5 m/s sine and the design-speed
# 1.8288 m/s sine), on the linear and the MuJoCo plant, at budgets of 100, 300 and 640 evaluations
# (640 = the paper's 30 iterations of IBKA with 10 kites). One variant per study x plant x budget:
# <study>_<plant>_<budget>. Every method asks batches of pop_size = 10; search in log coordinates
# (the weights span 0.01-200); run i of every tuner has the same seed (paired).
#
# The design (to cut the study's cost: fewer rollouts and no Bayesian optimiser beyond 300):
# - IBKA, BKA and PSO build their schedules (IBKA's lens factor, BKA's n, PSO's inertia ramp) for
#   the budget, so they run at each budget: 100 + 300 + 640 evaluations per run index.
# - CMA-ES, DE and random search are budget-independent (Algorithm.budget_independent: the run at
#   100 evaluations is the first 100 evaluations of the same-seed run at 640;
#   tests/optim/test_budget_independence.py). They run once, at 640, and `auv-mj report` reads them
#   at 100 and 300 from their history (the tables' "read from budget" column).
# - TPE and GP are budget-independent too, but their own time grows with the data (measured on the
#   linear heading study on 2 cores shared with about 10 other busy processes: GP 145 s per run at
#   300, more than 4 minutes at 640 (the profiling run was stopped); TPE about 24 s at 300, 32 s at
#   640, against 3-6 s for a whole IBKA, BKA or PSO run). They run to 300 evaluations, the budget
#   Bayesian optimisation is meant for, are read at 100 from there, and have no number at 640.
# - Runs: 20 on the linear plant, 10 on the MuJoCo plant (the design). The snapshot in
#   docs/findings/tuners/ ran all of it (its README gives the commands and wall times: about two
#   hours on 2 cores; GP's own time there, median per run at 300, 10-71 s).
# `auv-mj report` adds the evaluations-to-target analysis (tuners/) because the variants of one
# study differ only in the budget. Commands: docs/findings/tuners/README.md.
name: tuners
description: >
  Evaluations to a good controller: 8 tuners x 3 studies x 2 plants x 3 budgets (100, 300, 640 evaluations); 20 seeded runs on the linear plant, 10 on MuJoCo.
scenario: heading
plant: {kind: linear}
weights: W1
search:
  coords: log
algorithms: [ibka, bka, pso, cmaes, de, random]
budget: {pop_size: 10, evaluations: 640}
runs: 20
seed: 2025
outputs: {figures: true, rerun: false}
variants:
  heading_linear_100:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
  heading_linear_300:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
  heading_linear_640:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
  feasible_linear_100:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
  feasible_linear_300:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
  feasible_linear_640:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
  design_linear_100:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
  design_linear_300:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
  design_linear_640:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
  heading_mujoco_100:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
    runs: 10
  heading_mujoco_300:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
    runs: 10
  heading_mujoco_640:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
    runs: 10
  feasible_mujoco_100:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
    runs: 10
  feasible_mujoco_300:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
    runs: 10
  feasible_mujoco_640:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
    runs: 10
  design_mujoco_100:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    algorithms: [ibka, bka, pso]
    budget: {pop_size: 10, evaluations: 100}
    runs: 10
  design_mujoco_300:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    algorithms: [ibka, bka, pso, tpe, gp]
    budget: {pop_size: 10, evaluations: 300}
    runs: 10
  design_mujoco_640:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    algorithms: [ibka, bka, pso, cmaes, de, random]
    budget: {pop_size: 10, evaluations: 640}
    runs: 10
