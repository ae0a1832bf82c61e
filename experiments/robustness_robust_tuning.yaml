# The two arms of robust_tuning.yaml compared like for like and cheaply: every run's controller of
# both arms (5 + 5), and the non-optimised MPC for scale, on the nominal MuJoCo vehicle and on
# fresh plants (seed 2025, not the tuning's seed 11) of the families the robust fitness uses, plus
# sensor noise and the "realistic" mix; 25 plants per family. `auv-mj findings` reports each arm's
# median over its runs of their median fitness, with the spread over runs (robustness_groups.csv).
#   auv-mj run experiments/robust_tuning.yaml
#   auv-mj robustness experiments/robustness_robust_tuning.yaml     # -> results/robustness_robust_tuning
# (about 1600 closed-loop runs; a few minutes on 2 cores). robustness.yaml runs the same
# controllers under all 12 families of 100 plants.
name: robustness_robust_tuning
description: >
  Heading step (W1) at 5 m/s on the MuJoCo vehicle: every run of nominally and of robustly tuned
  IBKA (robust_tuning.yaml) and the non-optimised MPC; the linear plant, the nominal vehicle and 6
  perturbation families of 25 plants.
seed: 2025
plant: {rpm_limit: 4500}          # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 10
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: nominal_ibka, results: results/robust_tuning/nominal, algorithm: ibka, runs: all}
      - {name: robust_ibka, results: results/robust_tuning/robust, algorithm: ibka, runs: all}
conditions:
  linear: true
  nominal: true
  families:
    - {family: coefficients, group: all, spread: 0.2, samples: 25}
    - {family: current, spread: 0.5, samples: 25}
    - {family: fin_servo, spread: 4.0, samples: 25}
    - {family: input_delay, spread: 3, samples: 25}
    - {family: sensor_noise, spread: 1.0, samples: 25}
    - name: realistic
      family: combined
      samples: 25
      members:
        - {family: coefficients, spread: 0.1}
        - {family: weight_buoyancy, spread: 0.002}
        - {family: cg_offset, spread: 0.005}
        - {family: current, spread: 0.3}
        - {family: sensor_noise, spread: 0.5}
        - {family: fin_servo, spread: 1.0}
        - {family: input_delay, spread: 1}
outputs: {figures: true, rerun: false}
