#!/usr/bin/env bash
# Sets up, builds and runs the main job on the shipped defaults: the rule-based
# baseline and the shipped DVC_C0 policy, each on C0-C3, and the paper's
# comparison table of the two (runs/main/table.md).
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
bin=build/src/app/colonsim
episodes="${EPISODES:-2}"
out=runs/main
$bin eval --colon C0,C1,C2,C3 --controller rule-based --episodes "$episodes" --threads "$(nproc)" --out $out/rule-based
summaries=($out/rule-based/C?/summary.json)
if [ -f assets/policies/dvc_c0.ckpt ]; then
  $bin eval --colon C0,C1,C2,C3 --controller policy:assets/policies/dvc_c0.ckpt --episodes "$episodes" \
    --threads "$(nproc)" --out $out/dvc_c0
  summaries+=($out/dvc_c0/C?/summary.json)
fi
$bin table "${summaries[@]}" --out $out
