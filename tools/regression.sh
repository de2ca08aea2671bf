#!/usr/bin/env bash
# The CI regression of navigation metrics: the shipped DVC_C0 policy on C0, a
# few seeded episodes, checked against assets/policies/dvc_c0_limits.yaml.
# Usage: tools/regression.sh [BUILD_DIR]
set -euo pipefail
cd "$(dirname "$0")/.."
bin="${1:-build}/src/app/colonsim"
out=$(mktemp -d)
trap 'rm -rf "$out"' EXIT
"$bin" eval --colon C0 --controller policy:assets/policies/dvc_c0.ckpt --episodes 3 --seed 1 \
  --threads 2 --out "$out"
"$bin" check "$out/summary.json" --limits assets/policies/dvc_c0_limits.yaml
