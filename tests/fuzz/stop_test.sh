#!/usr/bin/env bash
# SIGTERM ends every kind of command within 2 s with exit code 130, keeping
# what is finished: a benchmark (nothing to keep: at once), an eval in its
# episode loop (the finished episodes stay in episodes.csv and summary.json),
# a training between checkpoints (ended at the grace's end).
# Usage: stop_test.sh COLONSIM
set -uo pipefail
cd "$(dirname "$0")/../.."
bin=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
failed=0

# stop WHEN NAME ARGS...: runs ARGS, sends SIGTERM after WHEN (seconds, or
# FILE: once FILE has a row under its header, within 120 s), checks the exit
# (130, within 2 s); stderr lands in $dir/NAME.err
stop() {
  local when=$1 name=$2
  shift 2
  "$bin" "$@" > "$dir/$name.out" 2> "$dir/$name.err" &
  local pid=$!
  if [[ "$when" =~ ^[0-9.]+$ ]]; then
    sleep "$when"
  else
    for ((i = 0; i < 1200; ++i)); do
      [[ -f "$when" && $(wc -l < "$when") -ge 2 ]] && break
      sleep 0.1
    done
  fi
  if ! kill -0 "$pid" 2> /dev/null; then
    echo "FAIL $name: ended before the signal (rc $(wait "$pid"; echo $?)): $(tail -c 300 "$dir/$name.err")"
    failed=1
    return
  fi
  local t0
  t0=$(date +%s%N)
  kill -TERM "$pid"
  wait "$pid"
  local rc=$?
  local ms=$((($(date +%s%N) - t0) / 1000000))
  echo "$name: exit $rc after $ms ms: $(tr '\r' '\n' < "$dir/$name.err" | grep . | tail -1)"
  if ((rc != 130 || ms >= 2000)); then
    echo "FAIL $name: expected exit 130 within 2000 ms"
    failed=1
  fi
}

stop 1 bench bench world --colon C1 --steps 1000000
grep -q "nothing finished to keep" "$dir/bench.err" || { echo "FAIL bench: no message"; failed=1; }

printf 'env:\n  horizon_steps: 20\n' > "$dir/short.yaml"
stop "$dir/eval/episodes.csv" eval eval --colon C1 --episodes 1000 --config "$dir/short.yaml" --out "$dir/eval"
episodes=$(($(wc -l < "$dir/eval/episodes.csv") - 1))
echo "eval: $episodes finished episodes kept"
if ((episodes < 1)) || ! grep -q '"episodes"' "$dir/eval/summary.json"; then
  echo "FAIL eval: the finished episodes were not kept"
  failed=1
fi

# rl's tiny run, made long, with its first checkpoint far away
sed -e 's/checkpoint_every_steps: 512 /checkpoint_every_steps: 50000/' -e 's/steps: 1024 /steps: 100000/' \
  tests/rl/data/tiny_train.yaml > "$dir/train.yaml"
stop 3 train train --config "$dir/train.yaml" --out "$dir/train"
exit $failed
