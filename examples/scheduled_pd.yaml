# The user's gain-scheduled PD (examples/scheduled_pd.py) tuned by IBKA on the heading step at
# 1.8288 m/s, linear and MuJoCo plants. Run from the repository root: the family is named by its
# import path (examples.scheduled_pd:ScheduledPD), so the root must be importable (PYTHONPATH=.).
name: scheduled_pd
scenario: {preset: heading_design, duration: 20}
plant: {kind: linear}
weights: W1
search:
  coords: raw
controller: {family: "examples.scheduled_pd:ScheduledPD"}
algorithms: [ibka]
budget: {pop_size: 6, iterations: 3}
runs: 2
seed: 11
outputs: {figures: false, rerun: false}
variants:
  linear: {}
  mujoco:
    plant: {kind: mujoco}
