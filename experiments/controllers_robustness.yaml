# The tuned controllers study (issue 11), part 2: the best IBKA and CMA-ES run of every family tuned
# on the MuJoCo plant (experiments/controllers.yaml, run first into results/controllers) through the
# linear plant, the nominal vehicle and the robustness families; the generated findings.md says
# which family is best nominally, which survives which perturbation, and (current) what the
# offset-free MPC's integral action buys against the plain MPC.
#   nice -n 5 auv-mj robustness experiments/controllers_robustness.yaml --out results/controllers_robustness
# Size: 3 samples per family (6 families) + the linear plant + the nominal vehicle = 20 episodes per
# controller, 32 controllers (4 scenarios x 4 families x IBKA/CMA-ES best run) = 640 episodes, 70 s wall on 2 cores.
# Few samples: a screen of which family breaks where, not a distribution.
name: controllers_robustness
description: >
  The MuJoCo-tuned mpc, offset_free_mpc, lqr and pid (IBKA and CMA-ES) through the robustness
  families, heading step and feasible depth sine at 5 and 1.8288 m/s.
seed: 2025
plant: {rpm_limit: 4500}
chunk_size: 8
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: mpc, results: results/controllers/heading_mujoco_mpc, algorithms: all}
      - {name: offset_free_mpc, results: results/controllers/heading_mujoco_offset_free_mpc, algorithms: all}
      - {name: lqr, results: results/controllers/heading_mujoco_lqr, algorithms: all}
      - {name: pid, results: results/controllers/heading_mujoco_pid, algorithms: all}
  - name: heading_design
    scenario: heading_design
    weights: W1
    controllers:
      - {name: mpc, results: results/controllers/heading_design_mujoco_mpc, algorithms: all}
      - {name: offset_free_mpc, results: results/controllers/heading_design_mujoco_offset_free_mpc, algorithms: all}
      - {name: lqr, results: results/controllers/heading_design_mujoco_lqr, algorithms: all}
      - {name: pid, results: results/controllers/heading_design_mujoco_pid, algorithms: all}
  - name: depth
    scenario: depth_feasible
    weights: W3
    controllers:
      - {name: mpc, results: results/controllers/depth_mujoco_mpc, algorithms: all}
      - {name: offset_free_mpc, results: results/controllers/depth_mujoco_offset_free_mpc, algorithms: all}
      - {name: lqr, results: results/controllers/depth_mujoco_lqr, algorithms: all}
      - {name: pid, results: results/controllers/depth_mujoco_pid, algorithms: all}
  - name: depth_design
    scenario: depth_design
    weights: W3
    controllers:
      - {name: mpc, results: results/controllers/depth_design_mujoco_mpc, algorithms: all}
      - {name: offset_free_mpc, results: results/controllers/depth_design_mujoco_offset_free_mpc, algorithms: all}
      - {name: lqr, results: results/controllers/depth_design_mujoco_lqr, algorithms: all}
      - {name: pid, results: results/controllers/depth_design_mujoco_pid, algorithms: all}
conditions:
  linear: true
  nominal: true
  families:
    - {family: coefficients, group: all, spread: 0.2, samples: 3}
    - {family: current, spread: 0.3, samples: 3}
    - {family: sensor_noise, spread: 1.0, samples: 3}
    - {family: input_delay, spread: 3, samples: 3}
    - {family: fin_servo, spread: 4.0, samples: 3}
    - name: realistic
      family: combined
      samples: 3
      members:
        - {family: coefficients, spread: 0.1}
        - {family: weight_buoyancy, spread: 0.002}
        - {family: cg_offset, spread: 0.005}
        - {family: current, spread: 0.3}
        - {family: sensor_noise, spread: 0.5}
        - {family: fin_servo, spread: 1.0}
        - {family: input_delay, spread: 1}
outputs: {figures: true, rerun: false}
