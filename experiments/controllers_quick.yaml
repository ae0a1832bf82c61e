# Which controller family survives which mismatch, quick form (well under 3 minutes on 2 cores):
# the baseline parameters of every built-in family (mpc, offset_free_mpc, lqr, pid; the values are
# each family's baseline, `auv_mj.closedloop.families.get_family(NAME).baseline(PLANE)`) through the
# robustness conditions. `auv-mj robustness experiments/controllers_quick.yaml`.
# Not tuned: the tuned comparison (every family tuned by IBKA and CMA-ES) is
# experiments/controllers.yaml then experiments/controllers_robustness.yaml.
name: controllers_quick
description: >
  Heading step and feasible depth sine at 5 m/s; the baseline mpc, offset_free_mpc, lqr and pid;
  the linear plant, the nominal vehicle, and current, sensor noise, input delay, slow fin servo.
seed: 2025
plant: {rpm_limit: 4500}       # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 6
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: mpc, baseline: true}
      - name: offset_free_mpc
        gains: {family: offset_free_mpc, steering: {q: [0.1, 0.1, 100.0], r: [0.5], horizon: 10, w_d: 0.001}}
      - name: lqr
        gains: {family: lqr, steering: {q_v: 0.1, q_r: 0.1, q_psi: 100.0, r: 0.5}}
      - name: pid
        gains: {family: pid, steering: {kp: 2.0, ki: 0.05, kd: 4.0}}
  - name: depth
    scenario: depth_feasible
    weights: W3
    controllers:
      - {name: mpc, baseline: true}
      - name: offset_free_mpc
        gains: {family: offset_free_mpc, diving: {q: [1.0, 1.0, 1.0, 10.0], r: [0.1], horizon: 10, w_d: 0.001}}
      - name: lqr
        gains: {family: lqr, diving: {q_w: 1.0, q_q: 1.0, q_theta: 1.0, q_z: 10.0, r: 0.1}}
      - name: pid
        gains: {family: pid, diving: {kz: 0.3, kp: 2.0, ki: 0.1, kd: 1.0}}
conditions:
  linear: true                 # the MPC's own linear model as the plant (the paper's setting)
  nominal: true                # the nominal nonlinear vehicle
  families:
    - {family: current, spread: 0.3, samples: 6}              # up to 0.3 m/s, any direction
    - {family: sensor_noise, spread: 1.0, samples: 6}         # the default sensor noise
    - {family: input_delay, spread: 3, samples: 6}            # 1-3 samples (0.1-0.3 s)
    - {family: fin_servo, spread: 4.0, samples: 6}            # fin lag 0.1 -> up to 0.5 s
outputs: {figures: false, rerun: false}
