#!/usr/bin/env bash
# The long fuzz run of every input colonsim reads (tests/fuzz/fuzz_inputs.cc):
# every cut of the first 400 bytes, 40 more cuts and 200 byte mutations per
# input kind, and checkpoints mutated behind a valid CRC; about 8000 cases,
# half an hour on one core. Failing inputs are kept in WORK/failures/.
# Usage: tools/fuzz.sh [BUILD_DIR [WORK_DIR]] [-- fuzz_inputs options: --seed N --kinds a,b --timeout-s T]
# An ASan build (-DCOLONSIM_SANITIZE=ON) runs several times slower: give it --timeout-s 10.
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build}"
work="${2:-$build/fuzz_long}"
shift $(($# < 2 ? $# : 2))
[[ "${1:-}" == "--" ]] && shift
cmake --build "$build" -j1 --target colonsim fuzz_inputs
"$build/tests/fuzz/fuzz_inputs" --colonsim "$build/src/app/colonsim" --work "$work" --long "$@"
