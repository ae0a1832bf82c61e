# The winner's curse in the paper's protocol (issue 25): every run's tuned controller of each
# algorithm, not each algorithm's single best run. The controllers tuned on the linear plant
# (the paper's setting) in heading_w1/linear_5 and depth_six/feasible_linear (run those first:
# bash experiments/full_protocol.sh) on the linear plant, the nominal MuJoCo vehicle and five
# perturbation families of 25 samples each (so a 95th percentile is not the maximum of 3).
# The findings give per algorithm the distribution over its 20 runs' controllers
# (robustness_groups.csv: median, min, max of the runs' median fitness per condition) and where
# the run with the best tuning fitness (the one a paper reports) ranks among them under each
# condition (the statements robustness.<study>.<group>.best_run_rank).
#   auv-mj robustness experiments/robustness_every_run.yaml --out results/robustness_every_run
# Size: 260 controllers (heading: 4 labels x 20 runs; depth: 9 x 20) x (linear + nominal +
# 5 x 25 samples) = 33,020 episodes, about 10 min on 2 cores.
name: robustness_every_run
description: >
  Every run's controller of each algorithm tuned on the linear plant (heading W1 and the feasible
  depth sine at 5 m/s) on the linear plant, the nominal vehicle and five perturbation families of
  25 samples.
seed: 2025
plant: {rpm_limit: 4500}          # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 10
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: linear, results: results/heading_w1/linear_5, algorithms: all, runs: all}
  - name: depth
    scenario: depth_feasible
    weights: W3
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: linear, results: results/depth_six/feasible_linear, algorithms: all, runs: all}
conditions:
  linear: true
  nominal: true
  families:
    - {family: current, spread: 0.3, samples: 25}
    - {family: coefficients, group: all, spread: 0.2, samples: 25}
    - {family: sensor_noise, spread: 1.0, samples: 25}
    - {family: input_delay, spread: 3, samples: 25}
    - {family: fin_servo, spread: 4.0, samples: 25}
outputs: {figures: true, rerun: false}
