# IBKA against CMA-ES tuning the MPC of the REMUS 100 (assets/remus100/, numeric linear models) on
# its heading step (W1) and its depth sine (W3), on the linear and on the MuJoCo plant. Small: a
# population of 6, 8 iterations, 3 runs per algorithm and variant.
# `auv-mj run experiments/remus_tuning.yaml --out results/remus_tuning` (wall time in the README).
name: remus_tuning
description: >
  REMUS 100 at its 1.5 m/s cruise: heading step 0 -> 10 deg (remus_heading, W1) and the 2 m depth
  sine (remus_depth, W3); IBKA vs CMA-ES, 3 runs of 8 iterations with a population of 6, on both
  plants. A small comparison, not a study.
vehicle: remus100
scenario: {preset: remus_heading}
plant: {kind: linear}
weights: W1
search:
  coords: log            # the weights span 0.01-200
algorithms: [ibka, cmaes]
budget: {pop_size: 6, iterations: 8}
runs: 3
seed: 2025
variants:
  heading_linear: {}
  heading_mujoco:
    plant: {kind: mujoco}
  depth_linear:
    scenario: {preset: remus_depth}
    weights: W3
  depth_mujoco:
    scenario: {preset: remus_depth}
    weights: W3
    plant: {kind: mujoco}
