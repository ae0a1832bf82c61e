# A quick end-to-end experiment: IBKA against BKA tuning the heading MPC (weights W1) on the
# linear plant and on the MuJoCo plant at the vehicle's design speed. About a minute on 2 cores.
name: quick
description: >
  Heading step (0 -> 10 deg) at 1.8288 m/s, IBKA vs BKA, 5 runs of 6 iterations with a
  population of 8, on both plants. A smoke test of the whole pipeline, not a study.
scenario: {preset: heading_design, duration: 20}
plant: {kind: linear}
weights: W1
search:
  coords: log            # the weights span 0.01-200; BKA's moves are multiplicative
algorithms: [ibka, bka]
budget: {pop_size: 8, iterations: 6}
runs: 5
seed: 2025
variants:
  linear: {}
  mujoco:
    plant: {kind: mujoco}
