# The linear-model mismatch robustness study: do the controllers tuned on the linear model (the
# paper's setting) survive the nonlinear, perturbed NPS AUV II? See docs/robustness.md.
#
# It reads the tuned controllers from the result folders of the experiments, so run those first
# (bash experiments/full_protocol.sh runs them all):
#
#   auv-mj run experiments/heading_w1.yaml      # -> results/heading_w1/{linear_5,mujoco_5,...}
#   auv-mj run experiments/depth_six.yaml       # -> results/depth_six/{feasible_linear,...}
#   auv-mj run experiments/robust_tuning.yaml   # -> results/robust_tuning/{nominal,robust}
#   auv-mj robustness experiments/robustness.yaml            # -> results/robustness
#
# The paper's two scenarios (heading step; depth tracking, in its feasible variants) at both speeds,
# 5 m/s and 1.8288 m/s; every controller on the linear plant, the nominal vehicle and 12
# perturbation families of 100 plants each.
name: robustness
description: >
  Heading step (W1) and depth sine (W3) at 5 m/s and at 1.8288 m/s. Controllers: the
  non-optimised MPC, the paper's published heading gains, the best run of every algorithm tuned on
  the linear plant, IBKA tuned on the MuJoCo plant, and (heading, 5 m/s) every run of IBKA tuned
  nominally and robustly. Conditions: the linear plant, the nominal vehicle and 12 perturbation families of 100
  plants.
seed: 2025
plant: {rpm_limit: 4500}          # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 10
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: paper_ibka, paper: {table: "3/5", controller: ibka}}
      - {name: paper_bka, paper: {table: "3/5", controller: bka}}
      - {name: linear, results: results/heading_w1/linear_5, algorithms: all}    # linear_ibka, linear_bka
      - {name: mujoco_ibka, results: results/heading_w1/mujoco_5, algorithm: ibka}
      # every run of both arms of robust_tuning.yaml (nominal_ibka_run000, ...)
      - {name: nominal_ibka, results: results/robust_tuning/nominal, algorithm: ibka, runs: all}
      - {name: robust_ibka, results: results/robust_tuning/robust, algorithm: ibka, runs: all}
  - name: heading_design
    scenario: heading_design
    weights: W1
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: linear, results: results/heading_w1/linear_design, algorithms: all}
      - {name: mujoco_ibka, results: results/heading_w1/mujoco_design, algorithm: ibka}
  - name: depth
    scenario: depth_feasible
    weights: W3
    controllers:
      - {name: non-optimised, baseline: true}
      # the best run of each of the six algorithms, tuned on the linear plant
      - {name: linear, results: results/depth_six/feasible_linear, algorithms: all}
      - {name: mujoco_ibka, results: results/depth_six/feasible_mujoco, algorithm: ibka}
  - name: depth_design
    scenario: depth_design
    weights: W3
    controllers:
      - {name: non-optimised, baseline: true}
      - {name: linear, results: results/depth_six/design_linear, algorithms: all}
      - {name: mujoco_ibka, results: results/depth_six/design_mujoco, algorithm: ibka}
conditions:
  linear: true                    # the MPC's own linear model as the plant (the paper's setting)
  nominal: true                   # the nominal nonlinear vehicle
  families:
    - {family: coefficients, group: all, spread: 0.2, samples: 100}       # every coefficient x U(0.8, 1.2)
    - {family: coefficients, group: added_mass, spread: 0.2, samples: 100}
    - {family: coefficients, group: damping, spread: 0.2, samples: 100}   # incl. cross-flow drag
    - {family: coefficients, group: control, spread: 0.2, samples: 100}
    - {family: weight_buoyancy, spread: 0.005, samples: 100}  # B - W within +-267 N
    - {family: cg_offset, spread: 0.01, samples: 100}         # CG moved up to 1 cm per axis
    - {family: current, spread: 0.5, samples: 100}            # up to 0.5 m/s, any direction
    - {family: sensor_noise, spread: 1.0, samples: 100}       # DVL, gyro, AHRS, depth-sensor noise
    - {family: fin_servo, spread: 4.0, samples: 100}          # fin lag 0.1 -> up to 0.5 s
    - {family: input_delay, spread: 3, samples: 100}          # 1-3 samples (0.1-0.3 s)
    - {family: speed, spread: 0.2, samples: 100}              # +-20 % speed, MPC model at nominal
    - name: realistic                                         # everything at once, milder
      family: combined
      samples: 100
      members:
        - {family: coefficients, spread: 0.1}
        - {family: weight_buoyancy, spread: 0.002}
        - {family: cg_offset, spread: 0.005}
        - {family: current, spread: 0.3}
        - {family: sensor_noise, spread: 0.5}
        - {family: fin_servo, spread: 1.0}
        - {family: input_delay, spread: 1}
outputs: {figures: true, rerun: true}
