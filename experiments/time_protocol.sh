#!/usr/bin/env bash
# Time the paper's protocol at 5 m/s (issue 14's goal: < 3 min on the linear plant, < 10 min on the
# MuJoCo plant, 2 cores): heading_w1, heading_w2 and depth_six (the paper's sine), one variant at a
# time, each the wall time of its `auv-mj run` command with the load average beside it, into
# OUT/timing.tsv (config, variant, seconds, exit code, UTC end time, load average 1/5/15 min).
#   bash experiments/time_protocol.sh              # results in results/time_protocol/
#   bash experiments/time_protocol.sh /tmp/timing  # elsewhere
# Run it on an otherwise idle machine: the times are absolute, unlike the bench's ratios.
set -uo pipefail
cd "$(dirname "$0")/.."
out="${1:-results/time_protocol}"
mkdir -p "$out"
tsv="$out/timing.tsv"
printf "config\tvariant\tseconds\trc\tend_utc\tloadavg\n" > "$tsv"
time_variant() {  # config variant
  local extra=() start end rc
  [ -f "$out/$1/study.json" ] && extra+=(--resume)
  start=$(date +%s.%N)
  auv-mj run "experiments/$1.yaml" --out "$out/$1" --variant "$2" --no-progress "${extra[@]}" \
    > "$out/log.$1.$2" 2>&1
  rc=$?
  end=$(date +%s.%N)
  printf "%s\t%s\t%.1f\t%s\t%s\t%s\n" "$1" "$2" "$(python3 -c "print($end - $start)")" "$rc" \
    "$(date -u +%H:%M:%S)" "$(cut -d' ' -f1-3 /proc/loadavg)" >> "$tsv"
}
for plant in linear mujoco; do
  time_variant heading_w1 "${plant}_5"
  time_variant heading_w2 "${plant}_5"
  time_variant depth_six "paper_${plant}"
done
cat "$tsv"
