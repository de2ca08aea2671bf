#!/usr/bin/env bash
# Runs the learner-network benchmark for colonsim (bench_nn) and for PyTorch
# (tools/bench_torch.py) with the same thread count, one after the other, and
# prints one line per row: "<row>: ours=<samples/s> torch=<samples/s> ratio=<ours/torch>".
#   tools/bench_nn.sh [--threads T] [--seconds S]
# Rows: infer_b1, infer_b8 (one env step), train_b64 (one 64-step sequence:
# forward + backward + clip + Adam), train_b64_4x16 (the same 64 samples as 4 x 16).
# Builds bench_nn in $BUILD_DIR (default build-nn) if needed. Check `uptime` first:
# on a busy machine both sides slow down, PyTorch's thread pools more so.
set -euo pipefail
cd "$(dirname "$0")/.."
threads=1
seconds=3
while [[ $# -gt 0 ]]; do
  case "$1" in
    --threads) threads="$2"; shift 2 ;;
    --seconds) seconds="$2"; shift 2 ;;
    *) echo "bench_nn.sh: unknown option $1 (use --threads T, --seconds S)" >&2; exit 2 ;;
  esac
done
build="${BUILD_DIR:-build-nn}"
if [[ ! -f "$build/build.ninja" ]]; then
  cmake -S . -B "$build" -G Ninja -DCMAKE_BUILD_TYPE=Release > /dev/null
fi
cmake --build "$build" --target bench_nn > /dev/null
bench="$(find "$build" -name bench_nn -type f -perm -u+x | head -1)"
if ! /usr/bin/python3 -c "import torch" 2> /dev/null; then
  echo "bench_nn.sh: /usr/bin/python3 cannot import torch (apt-get install python3-torch libopenblas0-pthread)" >&2
  exit 1
fi
echo "# threads=$threads load: $(cut -d' ' -f1-3 /proc/loadavg)"
ours="$("$bench" --threads "$threads" --seconds "$seconds")"
# PyTorch's BLAS (OpenBLAS) and OpenMP pools get the same thread count as its
# intra-op pool. PyTorch allocates fresh tensors every call; glibc hands large
# ones back to the kernel and the next call page-faults them in again, which on
# these VMs costs PyTorch up to 10x (a uint8->float conversion of 8 frames:
# 6.8 ms vs 0.07 ms). The MALLOC_* settings keep freed memory in the process,
# so the baseline is PyTorch at its best, not its allocator's worst.
theirs="$(OMP_NUM_THREADS="$threads" OPENBLAS_NUM_THREADS="$threads" \
  MALLOC_MMAP_THRESHOLD_=4294967296 MALLOC_TRIM_THRESHOLD_=68719476736 MALLOC_TOP_PAD_=268435456 \
  /usr/bin/python3 tools/bench_torch.py --threads "$threads" --seconds "$seconds")"
echo "# load after: $(cut -d' ' -f1-3 /proc/loadavg)"
while read -r row value; do
  t="$(awk -v r="$row" '$1 == r { print $2 }' <<< "$theirs")"
  awk -v r="$row" -v o="$value" -v t="$t" \
    'BEGIN { printf "%s: ours=%.0f torch=%.0f ratio=%.2f\n", r, o, t, (t > 0 ? o / t : 0) }'
done <<< "$ours"
