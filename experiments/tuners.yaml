# Issue 15: which tuner reaches a good controller in the fewest closed-loop rollouts? IBKA and BKA
# (the paper's), PSO, CMA-ES, DE, two Bayesian optimisers (TPE, GP) and uniform random search, on
# heading (W1, the paper's 5 m/s step) and depth (W3: the feasible 5 m/s sine and the design-speed
# 1.8288 m/s sine), on the linear and the MuJoCo plant, at budgets of 100, 300 and 640 evaluations
# (640 = the paper's 30 iterations of IBKA with 10 kites). One variant per study x plant x budget:
# <study>_<plant>_<budget>. The budget is in evaluations, so every method's schedule (IBKA's
# iteration count, PSO's inertia ramp) is built for it; every method asks batches of pop_size = 10.
# Search in log coordinates (the weights span 0.01-200). `auv-mj report` adds the
# evaluations-to-target analysis (tuners/) because the variants differ only in the budget.
# The linear part alone: --variant heading_linear_100 ... (see README, "Choosing a tuner").
name: tuners
description: >
  Evaluations to a good controller: 8 tuners x 3 studies x 2 plants x 3 budgets (100, 300, 640 evaluations), 20 seeded runs each.
scenario: heading
plant: {kind: linear}
weights: W1
search:
  coords: log
algorithms: [ibka, bka, pso, cmaes, de, tpe, gp, random]
budget: {pop_size: 10, evaluations: 640}
runs: 20
seed: 2025
outputs: {figures: true, rerun: false}
variants:
  heading_linear_100:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 100}
  heading_linear_300:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 300}
  heading_linear_640:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 640}
  heading_mujoco_100:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 100}
  heading_mujoco_300:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 300}
  heading_mujoco_640:
    scenario: heading
    weights: W1
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 640}
  feasible_linear_100:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 100}
  feasible_linear_300:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 300}
  feasible_linear_640:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 640}
  feasible_mujoco_100:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 100}
  feasible_mujoco_300:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 300}
  feasible_mujoco_640:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco, rpm_limit: 4500}
    budget: {pop_size: 10, evaluations: 640}
  design_linear_100:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 100}
  design_linear_300:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 300}
  design_linear_640:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    budget: {pop_size: 10, evaluations: 640}
  design_mujoco_100:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    budget: {pop_size: 10, evaluations: 100}
  design_mujoco_300:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    budget: {pop_size: 10, evaluations: 300}
  design_mujoco_640:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    budget: {pop_size: 10, evaluations: 640}
