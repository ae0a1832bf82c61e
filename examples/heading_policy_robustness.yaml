# The README's Gymnasium policy (examples/heading_policy.py:heading_pd) stress-tested exactly as the
# MPC is: the same robustness conditions, beside the non-optimised MPC. Run from the repository
# root (the policy is named by its import path, so the root must be importable: PYTHONPATH=.):
#   PYTHONPATH=. auv-mj robustness examples/heading_policy_robustness.yaml --out results/policy
name: heading_policy_robustness
description: The heading policy against the non-optimised MPC, heading step at 5 m/s.
seed: 2025
plant: {rpm_limit: 4500}       # 5 m/s needs 3979 rpm (the vehicle's own limit is 1500)
chunk_size: 6
studies:
  - name: heading
    scenario: heading
    weights: W1
    controllers:
      - {name: mpc, baseline: true}
      - name: policy
        gains: {family: policy, steering: {policy: "examples.heading_policy:heading_pd"}}
conditions:
  linear: true
  nominal: true
  families:
    - {family: current, spread: 0.3, samples: 3}
    - {family: sensor_noise, spread: 1.0, samples: 3}
outputs: {figures: false, rerun: false}
