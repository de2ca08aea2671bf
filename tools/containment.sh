#!/usr/bin/env bash
# The containment study: each controller on each colon until at least STEPS
# world steps have run, every step checked against the whole deformed wall by
# brute force (eval --check-inside). Prints one line per colon and controller:
# steps, episodes, escapes (caught and undone by the world), steps ending
# outside the wall (the independent check), non-finite trajectory values,
# failed runs. Usage:
#   tools/containment.sh OUT [STEPS] [COLONS] [CONTROLLERS]
# (env: COLONSIM_BIN the binary, COLONSIM_CONFIG a YAML config)
# e.g. tools/containment.sh runs/containment 100000 \
#        ../shared/data/ct00090.ply,C1 random,rule-based,policy:assets/policies/dvc_c0.ckpt
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: tools/containment.sh OUT [STEPS] [COLONS] [CONTROLLERS]}
steps=${2:-100000}
colons=${3:-../shared/data/ct00090.ply,../shared/data/ct00020.ply,../shared/data/ct00060.stl,C0,C1,C2,C3}
controllers=${4:-random,rule-based,policy:assets/policies/dvc_c0.ckpt}
bin=${COLONSIM_BIN:-build/src/app/colonsim}
# COLONSIM_CONFIG: a YAML config for every eval (default configs/env.yaml)
config=(${COLONSIM_CONFIG:+--config "$COLONSIM_CONFIG"})
threads=$(nproc)
mkdir -p "$out"
IFS=, read -ra colon_list <<< "$colons"
IFS=, read -ra controller_list <<< "$controllers"
printf '%-10s %-12s %8s %8s %8s %8s %8s %7s\n' colon controller steps episodes escapes outside nonfinite failed
for colon in "${colon_list[@]}"; do
  name=$(basename "${colon%.*}")
  for controller in "${controller_list[@]}"; do
    label=$(basename "${controller#policy:}" .ckpt)
    total=0 episodes=0 failed=0 batch=0 size=$threads
    # batches of episodes with their own seeds until the steps are reached;
    # after the first, each batch is sized from the episodes' mean length
    while [ "$total" -lt "$steps" ]; do
      dir="$out/$name/$label/batch_$batch"
      mkdir -p "$(dirname "$dir")"
      if ! "$bin" eval --colon "$colon" --controller "$controller" --episodes "$size" --threads "$threads" \
          --seed "$batch" --check-inside "${config[@]}" --out "$dir" > "$dir.log" 2>&1; then
        failed=$((failed + 1))
      fi
      n=$(/usr/bin/python3 -c "import json,sys; print(int(json.load(open('$dir/summary.json'))['timing']['total_steps']))" 2>/dev/null || echo 0)
      [ "$n" -gt 0 ] || { failed=$((failed + 1)); break; }
      total=$((total + n))
      episodes=$((episodes + size))
      batch=$((batch + 1))
      per=$(( (total + episodes - 1) / episodes ))
      size=$(( (steps - total + per - 1) / per ))
      size=$(( size < threads ? threads : (size > 400 ? 400 : size) ))
    done
    /usr/bin/python3 - "$out/$name/$label" "$name" "$label" "$total" "$episodes" "$failed" <<'EOF'
import csv, glob, math, sys
root, name, label, total, episodes, failed = sys.argv[1:]
escapes = outside = nonfinite = 0
for path in glob.glob(root + "/batch_*/episodes.csv"):
    for row in csv.DictReader(open(path)):
        escapes += int(float(row["escapes"]))
        outside += int(float(row["outside_steps"]))
for path in glob.glob(root + "/batch_*/trajectory_*.csv"):
    for row in csv.DictReader(open(path)):
        if not all(math.isfinite(float(row[k])) for k in ("x_mm", "y_mm", "z_mm", "qw", "max_wall_mm")):
            nonfinite += 1
print(f"{name:<10} {label:<12} {total:>8} {episodes:>8} {escapes:>8} {outside:>8} {nonfinite:>8} {failed:>7}")
EOF
  done
done
