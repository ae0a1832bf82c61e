# Nominal against robust tuning of the heading MPC on the MuJoCo vehicle at 5 m/s (weights W1).
# `nominal` scores a controller on the nominal vehicle, as heading_w1.yaml does; `robust` scores it
# by the mean fitness over a small, fixed, seeded set of perturbed vehicles (the nominal one, two
# with scaled hydrodynamic coefficients, two in a random current, one with a slow fin servo, one
# with an input delay). The two arms are like for like: the same tuner, budget, coordinates, seeds
# and number of runs; only the fitness differs. The robustness study takes every run's controller
# of both arms (`runs: all`), so the comparison is of the arms' medians and spreads over runs, not
# of one controller per arm:
# `auv-mj run experiments/robust_tuning.yaml`, then
# `auv-mj robustness experiments/robustness.yaml` (see docs/robustness.md).
name: robust_tuning
description: >
  Heading step psi 0 -> 10 deg at 5 m/s on the MuJoCo plant, IBKA, population 10, 15 iterations,
  5 runs per variant; the robust variant's fitness is the mean over 7 plants.
scenario: heading
plant: {kind: mujoco, rpm_limit: 4500}   # 5 m/s needs 3979 rpm
weights: W1
search:
  coords: log
algorithms: [ibka]
budget: {pop_size: 10, iterations: 15}
runs: 5
seed: 2025
variants:
  nominal: {}
  robust:
    robust:
      statistic: mean          # mean | median | worst | percentile (with percentile: 0-100)
      seed: 11                 # the plant set is fixed by this seed: the same for every candidate
      include_nominal: true    # the unperturbed vehicle is one of the plants
      families:
        - {family: coefficients, spread: 0.2, samples: 2}
        - {family: current, spread: 0.5, samples: 2}
        - {family: fin_servo, spread: 4.0, samples: 1}
        - {family: input_delay, spread: 3, samples: 1}
