# A small robustness study (under a minute on 2 cores): do MPC controllers tuned on the linear
# model survive the nonlinear, perturbed NPS AUV II? `auv-mj robustness experiments/robustness_quick.yaml`
#
# The tuned gains are written out explicitly so that the study runs without result folders: they
# are the best IBKA runs of `auv-mj run experiments/heading_w1.yaml --variant linear_5 --variant
# mujoco_5 --runs 3` and `auv-mj run experiments/depth_w3.yaml --variant feasible_linear --variant
# feasible_mujoco --runs 3` and `auv-mj run experiments/robust_tuning.yaml` (seed 2025).
# experiments/robustness.yaml reads them from the result folders of the full experiments instead.
name: robustness_quick
description: >
  Heading step at 5 m/s (W1) and feasible depth sine at 5 m/s (W3); the non-optimised MPC, the
  paper's IBKA heading gains, IBKA tuned on the linear and on the MuJoCo plant, and (heading)
  nominally and robustly tuned IBKA; the linear plant, the nominal vehicle and 11 perturbation
  families of 12 plants each.
seed: 2025
plant: {rpm_limit: 4500}       # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 6
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: paper_ibka, paper: {table: "3/5", controller: ibka}}
      - name: ibka_linear
        gains: {steering: {q: [0.100039, 0.101037, 1.09608], r: [0.760242], horizon: 30}}
        source: {source: gains, note: "best IBKA run of heading_w1/linear_5 (3 runs)"}
      - name: ibka_mujoco
        gains: {steering: {q: [0.1, 0.100292, 2.96069], r: [0.301553], horizon: 5}}
        source: {source: gains, note: "best IBKA run of heading_w1/mujoco_5 (3 runs)"}
      - name: ibka_nominal
        gains: {steering: {q: [0.217759, 0.335111, 7.80964], r: [1.0], horizon: 6}}
        source: {source: gains, note: "best IBKA run of robust_tuning/nominal (MuJoCo plant)"}
      - name: ibka_robust
        gains: {steering: {q: [0.1, 1.20214, 7.2671], r: [1.0], horizon: 5}}
        source: {source: gains, note: "best IBKA run of robust_tuning/robust (mean over 7 perturbed MuJoCo plants)"}
  - name: depth
    scenario: depth_feasible
    weights: W3
    controllers:
      - {name: non-optimised, baseline: true}
      - name: ibka_linear
        gains: {diving: {q: [0.0100188, 29.7743, 0.274111, 14.5461], r: [0.999558], horizon: 30}}
        source: {source: gains, note: "best IBKA run of depth_w3/feasible_linear (3 runs)"}
      - name: ibka_mujoco
        gains: {diving: {q: [19.5054, 14.0129, 26.4301, 13.05], r: [0.761985], horizon: 26}}
        source: {source: gains, note: "best IBKA run of depth_w3/feasible_mujoco (3 runs)"}
conditions:
  linear: true                 # the MPC's own linear model as the plant (the paper's setting)
  nominal: true                # the nominal nonlinear vehicle
  families:
    - {family: coefficients, group: all, spread: 0.2, samples: 12}         # every coefficient x U(0.8, 1.2)
    - {family: coefficients, group: added_mass, spread: 0.2, samples: 12}
    - {family: coefficients, group: damping, spread: 0.2, samples: 12}
    - {family: coefficients, group: control, spread: 0.2, samples: 12}
    - {family: weight_buoyancy, spread: 0.005, samples: 12}   # B - W within +-267 N
    - {family: cg_offset, spread: 0.01, samples: 12}          # CG moved up to 1 cm per axis
    - {family: current, spread: 0.5, samples: 12}             # up to 0.5 m/s, any direction
    - {family: sensor_noise, spread: 1.0, samples: 12}        # the default sensor noise
    - {family: fin_servo, spread: 4.0, samples: 12}           # fin lag 0.1 -> up to 0.5 s
    - {family: input_delay, spread: 3, samples: 12}           # 1-3 samples (0.1-0.3 s)
    - {family: speed, spread: 0.2, samples: 12}               # 4-6 m/s, MPC model at 5 m/s
outputs: {figures: true, rerun: true}
