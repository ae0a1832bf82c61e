# The tuned controllers study (issue 11), part 1: every built-in family (mpc, offset_free_mpc, lqr,
# pid) tuned by IBKA and by CMA-ES at equal evaluations on the heading step and the feasible depth
# sine at 5 m/s and 1.8288 m/s, on the linear plant (the paper's setting) and on the MuJoCo plant:
# 4 scenarios x 2 plants x 4 families = 32 variants. Part 2 puts the MuJoCo-tuned controllers
# through the robustness families (experiments/controllers_robustness.yaml).
#   nice -n 5 auv-mj run experiments/controllers.yaml --out results/controllers --resume
# Size: pop_size 6, 24 evaluations (4 generations), 3 runs per algorithm and variant (run i of every variant
# has the same seed, so runs pair across families): far below the paper's budget (pop 30, 100 iterations,
# 30 runs). It is a comparison of the families at an equal small budget. Wall on 2 shared cores: run 0
# 5 min 51 s, runs 1-2 (`--runs 3 --resume`, keeps run 0) 12 min 33 s (timed first: the costliest
# variant, MuJoCo depth_feasible offset_free_mpc, IBKA + CMA-ES at 12 evaluations each, 24 s wall with
# --workers 2). Three runs: the findings' paired Wilcoxon tests cannot go below p = 0.25.
name: controllers
description: >
  Every controller family tuned by IBKA and CMA-ES at equal evaluations; heading step and feasible
  depth sine at 5 and 1.8288 m/s; linear and MuJoCo plants.
scenario: heading
plant: {kind: linear, rpm_limit: 4500}   # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
weights: W1
search:
  coords: log
algorithms: [ibka, cmaes]
budget: {pop_size: 6, evaluations: 24}
runs: 3
seed: 2025
outputs: {figures: true, rerun: false}
variants:
  heading_linear_mpc:
    scenario: heading
    weights: W1
    plant: {kind: linear}
  heading_linear_offset_free_mpc:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    controller: {family: offset_free_mpc, coords: log}
  heading_linear_lqr:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    controller: {family: lqr, coords: log}
  heading_linear_pid:
    scenario: heading
    weights: W1
    plant: {kind: linear}
    controller: {family: pid, coords: raw}
  heading_mujoco_mpc:
    scenario: heading
    weights: W1
    plant: {kind: mujoco}
  heading_mujoco_offset_free_mpc:
    scenario: heading
    weights: W1
    plant: {kind: mujoco}
    controller: {family: offset_free_mpc, coords: log}
  heading_mujoco_lqr:
    scenario: heading
    weights: W1
    plant: {kind: mujoco}
    controller: {family: lqr, coords: log}
  heading_mujoco_pid:
    scenario: heading
    weights: W1
    plant: {kind: mujoco}
    controller: {family: pid, coords: raw}
  heading_design_linear_mpc:
    scenario: heading_design
    weights: W1
    plant: {kind: linear}
  heading_design_linear_offset_free_mpc:
    scenario: heading_design
    weights: W1
    plant: {kind: linear}
    controller: {family: offset_free_mpc, coords: log}
  heading_design_linear_lqr:
    scenario: heading_design
    weights: W1
    plant: {kind: linear}
    controller: {family: lqr, coords: log}
  heading_design_linear_pid:
    scenario: heading_design
    weights: W1
    plant: {kind: linear}
    controller: {family: pid, coords: raw}
  heading_design_mujoco_mpc:
    scenario: heading_design
    weights: W1
    plant: {kind: mujoco}
  heading_design_mujoco_offset_free_mpc:
    scenario: heading_design
    weights: W1
    plant: {kind: mujoco}
    controller: {family: offset_free_mpc, coords: log}
  heading_design_mujoco_lqr:
    scenario: heading_design
    weights: W1
    plant: {kind: mujoco}
    controller: {family: lqr, coords: log}
  heading_design_mujoco_pid:
    scenario: heading_design
    weights: W1
    plant: {kind: mujoco}
    controller: {family: pid, coords: raw}
  depth_linear_mpc:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
  depth_linear_offset_free_mpc:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    controller: {family: offset_free_mpc, coords: log}
  depth_linear_lqr:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    controller: {family: lqr, coords: log}
  depth_linear_pid:
    scenario: depth_feasible
    weights: W3
    plant: {kind: linear}
    controller: {family: pid, coords: raw}
  depth_mujoco_mpc:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco}
  depth_mujoco_offset_free_mpc:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco}
    controller: {family: offset_free_mpc, coords: log}
  depth_mujoco_lqr:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco}
    controller: {family: lqr, coords: log}
  depth_mujoco_pid:
    scenario: depth_feasible
    weights: W3
    plant: {kind: mujoco}
    controller: {family: pid, coords: raw}
  depth_design_linear_mpc:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
  depth_design_linear_offset_free_mpc:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    controller: {family: offset_free_mpc, coords: log}
  depth_design_linear_lqr:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    controller: {family: lqr, coords: log}
  depth_design_linear_pid:
    scenario: depth_design
    weights: W3
    plant: {kind: linear}
    controller: {family: pid, coords: raw}
  depth_design_mujoco_mpc:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
  depth_design_mujoco_offset_free_mpc:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    controller: {family: offset_free_mpc, coords: log}
  depth_design_mujoco_lqr:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    controller: {family: lqr, coords: log}
  depth_design_mujoco_pid:
    scenario: depth_design
    weights: W3
    plant: {kind: mujoco}
    controller: {family: pid, coords: raw}
