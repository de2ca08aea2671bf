#!/usr/bin/env bash
# Builds everything with AddressSanitizer + UBSan (-DCOLONSIM_SANITIZE=ON) in
# build-asan and runs the whole suite there, one test at a time; the first
# report stops its test. Leaks inside Mesa's llvmpipe (OSMesa) and the
# libraries under it are suppressed (tools/lsan.supp); leaks of our own code
# still fail. Slow: about 3-5 times the normal suite.
# Usage: tools/asan_test.sh [BUILD_DIR] [ctest options...]
set -euo pipefail
cd "$(dirname "$0")/.."
build="${1:-build-asan}"
shift $(($# < 1 ? $# : 1))
export ASAN_OPTIONS="halt_on_error=1:abort_on_error=0:detect_stack_use_after_return=0"
export LSAN_OPTIONS="suppressions=$PWD/tools/lsan.supp:print_suppressions=0"
export UBSAN_OPTIONS="halt_on_error=1:print_stacktrace=1"
cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DCOLONSIM_SANITIZE=ON
cmake --build "$build" -j1
ctest --test-dir "$build" -j1 --output-on-failure "$@"
