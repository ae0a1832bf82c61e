#!/usr/bin/env bash
# The paper's full protocol (protocol sections 2-6) on both plants and both speeds, plus the
# equal-evaluation comparison. Results in results/<config>/<variant>/; each config also gets a
# combined claims.md and summary.md. Interrupted? Run again with RESUME=1 to finish what is missing.
#   bash experiments/full_protocol.sh            # everything
#   VARIANTS="linear_5 mujoco_5" bash experiments/full_protocol.sh heading_w1
set -euo pipefail
cd "$(dirname "$0")/.."
# depth_w3 (paper Tables 7/8, IBKA vs BKA) is not in the default list: run i of an algorithm does not
# depend on the other algorithms of a config (tests/experiment/test_runner.py), so its runs are
# exactly the IBKA and BKA rows of depth_six. `bash experiments/full_protocol.sh depth_w3` runs it.
configs=("${@:-heading_w1 heading_w2 depth_six depth_six_equal_evals}")
extra=()
[ "${RESUME:-0}" = "1" ] && extra+=(--resume)
for v in ${VARIANTS:-}; do extra+=(--variant "$v"); done
for c in ${configs[@]}; do
  auv-mj run "experiments/$c.yaml" --out "results/$c" "${extra[@]}"
done
