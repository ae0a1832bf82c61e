# The documentation site: `mkdocs build --strict` (tests/test_docs.py builds it offline in seconds).
site_name: auv_mj
site_description: A MuJoCo testbed for tuning and validating underwater-vehicle depth and heading control
docs_dir: docs
strict: true
exclude_docs: |
  hooks/
hooks:
  - docs/hooks/sphinx_roles.py   # the docstrings' :class:`X` roles rendered as code
use_directory_urls: false   # the built site opens from the file system (file:///.../index.html)

theme:
  name: material
  font: false               # system fonts: nothing is fetched when a page opens
  features:
    - navigation.sections
    - navigation.indexes
    - content.code.copy
    - search.highlight

extra_css:
  - stylesheets/extra.css

markdown_extensions:
  - admonition
  - attr_list
  - tables
  - toc:
      permalink: true
  - pymdownx.highlight
  - pymdownx.superfences

plugins:
  - search
  - mkdocstrings:
      default_handler: python
      handlers:
        python:
          paths: [.]
          options:
            docstring_style: sphinx
            show_source: false
            show_root_heading: true
            show_root_full_path: true
            show_signature_annotations: true
            separate_signature: true
            members_order: source
            show_if_no_docstring: false
            filters: ["!^_"]
            heading_level: 2

validation:
  omitted_files: info       # the snapshot's tables and sources are data, linked from its pages
  absolute_links: warn
  unrecognized_links: warn
  anchors: warn

nav:
  - Home: index.md
  - Getting started: getting-started.md
  - User guide:
      - Command line: guide/cli.md
      - Your own vehicle: guide/vehicles.md
      - Bad input: guide/bad-input.md
      - Layout: guide/layout.md
      - The plant and its models: guide/plant.md
      - MPC and the closed loop: guide/closed-loop.md
      - Controller families: guide/controllers.md
      - Optimisers: guide/optimisers.md
      - Experiments: guide/experiments.md
      - Navigation in the loop: guide/navigation.md
      - Standard manoeuvres: guide/maneuvers.md
      - Throughput: guide/throughput.md
      - Dependencies: guide/dependencies.md
  - Findings:
      - The paper's protocol: results/protocol.md
      - Choosing a tuner: results/tuners.md
      - Controller families under mismatch: results/controllers.md
      - "Controller families, like for like": results/controllers_fair.md
      - Mismatch robustness: results/robustness.md
      - Tuning on missions: results/missions.md
      - Navigation in the loop: results/navigation.md
      - The snapshot:
          - findings/README.md
          - Methods: findings/METHODS.md
          - Protocol: findings/protocol/findings.md
          - Equal evaluations: findings/equal_evaluations/findings.md
          - Robustness: findings/robustness/findings.md
          - Tuners: findings/tuners/README.md
          - Tuners findings: findings/tuners/findings.md
          - Evaluations to target: findings/tuners/evaluations_to_target.md
          - Paired against IBKA: findings/tuners/paired_vs_ibka.md
          - Paired against the lowest median: findings/tuners/paired_vs_best.md
          - Tuners tests from the per-run data: findings/tuners/tests/findings.md
          - Controllers: findings/controllers/README.md
          - Controllers findings: findings/controllers/controllers_findings.md
          - Controllers cross-study findings: findings/controllers/findings.md
          - Missions robustness: findings/missions_robustness/findings.md
          - Every file: results/snapshot.md
  - Details:
      - The MPC: mpc.md
      - Optimisers in depth: optim.md
      - Recordings: record.md
      - The robustness study: robustness.md
      - Missions and MSS reproduction: missions.md
      - Throughput in depth: bench.md
      - Benchmark raw files: bench/README.md
  - Architecture: architecture.md
  - API reference:
      - The public face: api/index.md
      - auv_mj.vehicle: api/vehicle.md
      - auv_mj.scenarios: api/scenarios.md
      - auv_mj.closedloop: api/closedloop.md
      - auv_mj.optim: api/optim.md
      - Studies: api/study.md
