# The REMUS 100's non-optimised controllers through the robustness conditions that apply to it:
# the baselines of the mpc, lqr and pid families (each family's baseline,
# `auv_mj.closedloop.families.get_family(NAME).baseline(PLANE)`, as experiments/controllers_quick.yaml).
# `auv-mj robustness experiments/remus_robustness_quick.yaml --out results/remus_robustness_quick`.
# Not here: weight_buoyancy and coefficients (the REMUS model derives its weight and buoyancy and
# has no coefficient table; both are refused for it), fin_servo (the REMUS file has no actuator
# lag, so scaling its zero time constant changes nothing).
name: remus_robustness_quick
description: >
  REMUS 100 at 1.5 m/s: heading step (remus_heading, W1) and depth sine (remus_depth, W3); the
  baseline mpc, lqr and pid; the linear plant, the nominal vehicle, and CG offset, current,
  sensor noise, input delay and speed.
vehicle: remus100
seed: 2025
chunk_size: 6
studies:
  - name: heading
    scenario: remus_heading
    weights: W1
    controllers:
      - {name: mpc, baseline: true}
      - name: lqr
        gains: {family: lqr, steering: {q_v: 0.1, q_r: 0.1, q_psi: 100.0, r: 0.5}}
      - name: pid
        gains: {family: pid, steering: {kp: 2.0, ki: 0.05, kd: 4.0}}
  - name: depth
    scenario: remus_depth
    weights: W3
    controllers:
      - {name: mpc, baseline: true}
      - name: lqr
        gains: {family: lqr, diving: {q_w: 1.0, q_q: 1.0, q_theta: 1.0, q_z: 10.0, r: 0.1}}
      - name: pid
        gains: {family: pid, diving: {kz: 0.3, kp: 2.0, ki: 0.1, kd: 1.0}}
conditions:
  linear: true                 # the MPC's own linear model as the plant
  nominal: true                # the nominal nonlinear vehicle
  families:
    - {family: cg_offset, spread: 0.005, samples: 6}          # CG moved up to 5 mm per axis
    - {family: current, spread: 0.3, samples: 6}              # up to 0.3 m/s, any direction
    - {family: sensor_noise, spread: 1.0, samples: 6}         # the default sensor noise
    - {family: input_delay, spread: 3, samples: 6}            # 1-3 samples (0.1-0.3 s)
    - {family: speed, spread: 0.2, samples: 6}                # 1.2-1.8 m/s, MPC model at 1.5 m/s
outputs: {figures: false, rerun: false}
