#!/usr/bin/env bash
# Sets up, builds and runs the main job on the shipped defaults: the rule-based
# baseline on C0-C3, with the paper's comparison table, into runs/baseline.
set -euo pipefail
cd "$(dirname "$0")/.."
tools/setup.sh
tools/build.sh
build/src/app/colonsim eval --colon C0,C1,C2,C3 --controller rule-based --episodes 3 \
  --threads "$(nproc)" --out runs/baseline --table "$@"
