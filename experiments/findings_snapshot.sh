#!/usr/bin/env bash
# docs/findings/: the findings of the protocol's result folders, with copies of each study's text
# reports and the key figures (< 100 KB each), in parts whose statements count over their own
# studies: protocol/ (heading_w1, heading_w2, depth_six: the paper's protocol), equal_evaluations/
# (depth_six_equal_evals), robustness/ (robust_tuning, robustness_robust_tuning and the robustness
# study), robustness_every_run/ (every run's controller of the protocol's linear-tuned
# algorithms), and tuners/ (the tuners study's report, copied). Run after
#   bash experiments/full_protocol.sh            # heading_w1, heading_w2, depth_six, depth_six_equal_evals
#   auv-mj run experiments/robust_tuning.yaml
#   auv-mj robustness experiments/robustness_robust_tuning.yaml
#   auv-mj robustness experiments/robustness.yaml
#   auv-mj robustness experiments/robustness_every_run.yaml
#   auv-mj run experiments/tuners.yaml --out results/tuners   # (and auv-mj report results/tuners)
# A missing folder is left out (each findings.md says which studies it read).
set -euo pipefail
cd "$(dirname "$0")/.."
R=${RESULTS:-results}
OUT=${OUT:-docs/findings}

finished() {  # a result folder whose reports are all written (no run still in progress)
  [ -f "$1/summary.json" ] && return 0
  local v n=0
  for v in "$1"/*/; do
    [ -f "$v/config.yaml" ] || continue
    [ -f "$v/summary.json" ] || return 1
    n=$((n + 1))
  done
  [ $n -gt 0 ]
}

part() {  # OUT_SUBFOLDER "CONFIG..." "FIGURE..."
  local dirs=() figs=()
  for d in $2; do
    if [ -d "$R/$d" ] && finished "$R/$d"; then dirs+=("$R/$d"); else echo "skipped: $R/$d" >&2; fi
  done
  for f in $3; do [ -f "$R/$f" ] && figs+=(--figure "$R/$f"); done
  [ ${#dirs[@]} -gt 0 ] || return 0
  auv-mj findings "${dirs[@]}" --out "$OUT/$1" --copy-sources "${figs[@]}"
}
part protocol "heading_w1 heading_w2 depth_six" \
  "heading_w1/mujoco_5/figures/responses.png depth_six/design_mujoco/figures/responses.png
   depth_six/paper_mujoco/figures/responses.png depth_six/feasible_mujoco/figures/convergence_iterations.png"
part equal_evaluations "depth_six_equal_evals" \
  "depth_six_equal_evals/feasible_linear/figures/convergence_evaluations.png
   depth_six_equal_evals/design_linear/figures/convergence_evaluations.png
   depth_six_equal_evals/feasible_mujoco/figures/convergence_evaluations.png"
part robustness_every_run "robustness_every_run" \
  "robustness_every_run/figures/heading_boxes.png robustness_every_run/figures/depth_boxes.png"
part robustness "robust_tuning robustness_robust_tuning robustness" \
  "robustness_robust_tuning/figures/heading_boxes.png robustness/figures/heading_boxes.png
   robustness/figures/depth_design_boxes.png"

# tuners/: the tuners study's own report (`auv-mj report results/tuners` writes results/tuners/tuners/),
# copied unedited beside its hand-written README.md header (what ran, when, where, the commands)
if [ -f "$R/tuners/tuners/findings.md" ] && finished "$R/tuners"; then  # every variant reported
  mkdir -p "$OUT/tuners"
  cp "$R/tuners/tuners/findings.md" "$R"/tuners/tuners/tables/*.md "$R"/tuners/tuners/tables/*.csv "$OUT/tuners/"
  # the tuners' paired tests recomputed from their per-run data (runs/**/runs.csv beside them)
  auv-mj findings "$R/tuners" --out "$OUT/tuners/tests"
  for b in 300 640; do  # shrunk below 100 KB like the findings command's own figures
    f="$R/tuners/tuners/figures/anytime_$b.png"
    if [ -f "$f" ]; then
      python -c "import sys; from auv_mj.report.figures import shrink_png; shrink_png(*sys.argv[1:])" \
        "$f" "$OUT/tuners/anytime_$b.png"
    fi
  done
else
  echo "skipped: $R/tuners (no tuners report, or a variant still running)" >&2
fi

# The header: what made the snapshot, where and when, the code versions that wrote each part's
# records (read from its findings.json) and the commands (RUN_COMMANDS: a file listing the
# commands that ran the result folders).
cpu=$(grep -m1 "model name" /proc/cpuinfo | cut -d: -f2- | sed 's/^ *//')
{
  echo "# Findings snapshot"
  echo
  echo "Generated $(date -u +%Y-%m-%d) by \`bash experiments/findings_snapshot.sh\` at commit"
  echo "$(git rev-parse --short HEAD) on $(nproc) cores ($cpu), from the result folders under \`$R/\`"
  echo "(the code versions that ran them: the list below; each part's findings.md ends with the code version of"
  echo "every folder it read). The findings blocks of the pages under \`docs/results/\` are generated from the files"
  echo "below by \`auv-mj findings pages\` (\`tests/test_findings_render.py\` checks that they match a fresh render)."
  echo
  echo "Code versions that wrote each part's records (from its findings.json; tests/report/test_snapshot_header.py checks this list):"
  echo
  python - "$OUT" <<'PY'
import sys
from auv_mj.report.pages.snapshot import Snapshot
snap = Snapshot(sys.argv[1])
for name, folder in (("protocol", "protocol"), ("equal_evaluations", "equal_evaluations"),
                     ("robustness", "robustness"), ("robustness_every_run", "robustness_every_run"),
                     ("tuners", "tuners/tests")):
    part = snap.part(folder)
    if not snap.part(name).exists():
        continue
    versions = part.code_versions
    text = (", ".join(f"`{v}` ({n} records)" for v, n in versions.items()) if versions
            else "not recorded (its findings.json has no provenance; the commands below name the commit)")
    print(f"- {name}: {text}")
PY
  echo
  echo "The parts:"
  echo
  [ -f "$OUT/protocol/findings.md" ] && echo "- [protocol/findings.md](protocol/findings.md): the paper's protocol (heading_w1, heading_w2, depth_six)"
  [ -f "$OUT/equal_evaluations/findings.md" ] && echo "- [equal_evaluations/findings.md](equal_evaluations/findings.md): depth_six_equal_evals"
  [ -f "$OUT/robustness/findings.md" ] && echo "- [robustness/findings.md](robustness/findings.md): robust_tuning, robustness_robust_tuning, robustness (those that were run: its first line names them)"
  [ -f "$OUT/robustness_every_run/findings.md" ] && echo "- [robustness_every_run/findings.md](robustness_every_run/findings.md): every run's controller of each protocol algorithm tuned on the linear plant (the winner's curse)"
  [ -f "$OUT/tuners/findings.md" ] && echo "- [tuners/findings.md](tuners/findings.md): the tuners study (its own README.md says what ran)"
  echo "- parts made by their own studies' commands (each page under \`docs/results/\` and the part's"
  echo "  README or findings say which): [missions/](missions/findings.md) (the missions tuning study),"
  echo "  [missions_robustness/](missions_robustness/findings.md), [navigation/](navigation/findings.md)"
  echo "  (tuned on truth vs with the INS in the loop), [controllers_fair/](controllers_fair/README.md)"
  echo "  (the like-for-like controller comparison)"
  echo "- [METHODS.md](METHODS.md): the tests, the corrections, the tie convention, the effect sizes and their assumptions, the budgets"
  echo "- \`*/runs/**/runs.csv\`: the per-run data behind every p-value and effect size (\`tests/report/test_findings_runs_data.py\` recomputes them)"
  echo "- \`*/sources/\`: each study's claims.md and tables as its report wrote them; \`*/figures/\`: key figures"
  echo
  echo "Commands that made the result folders:"
  echo
  echo '```'
  if [ -n "${RUN_COMMANDS:-}" ]; then cat "$RUN_COMMANDS"; else
    echo "bash experiments/full_protocol.sh"
    echo "auv-mj run experiments/robust_tuning.yaml"
    echo "auv-mj robustness experiments/robustness_robust_tuning.yaml"
    echo "auv-mj robustness experiments/robustness.yaml"
  fi
  echo "bash experiments/findings_snapshot.sh"
  echo '```'
} > "$OUT/README.md"

# The findings blocks of docs/results/*.md and README.md's "Findings at a glance", generated
# from the snapshot just written (the templates are auv_mj/report/pages/templates/;
# tests/test_findings_render.py checks the pages and the README)
auv-mj findings pages --snapshot "$OUT" --out docs/results --readme README.md
