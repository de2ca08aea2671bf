#!/usr/bin/env bash
# The generalisation table: each controller on C0-C3, on 20 colons of the
# realistic family that no policy trained on (seeds 5000-5019; DVC_gen trains
# on 2000-2063) and on the three real CT colons, every episode randomised
# (CONFIG: configs/randomized.yaml, the paper's task; or
# configs/randomized_advancing.yaml, the tip always advancing). Writes
# OUT/generalisation.md: per controller and colon group the share of
# episodes that reached the caecum (with a 95% Wilson interval), their TOI
# (mean +- std over those episodes), the average LD of all episodes,
# perforations per episode (mean, most), escapes. Usage:
#   tools/generalisation.sh OUT [EPISODES] [GENERATED_EPISODES] [CONTROLLERS] [CONFIG]
# EPISODES per paper and real colon (10), GENERATED_EPISODES per generated
# colon (2); CONTROLLERS with commas (env: COLONSIM_BIN the binary, COLONSIM_THREADS
# the threads, all cores unless set), e.g.
#   tools/generalisation.sh runs/generalisation 10 2 oracle,policy:assets/policies/dvc_gen.ckpt
set -uo pipefail
cd "$(dirname "$0")/.."
out=${1:?usage: tools/generalisation.sh OUT [EPISODES] [GENERATED_EPISODES] [CONTROLLERS] [CONFIG]}
episodes=${2:-10}
generated_episodes=${3:-2}
controllers=${4:-oracle,rule-based,policy:assets/policies/dvc_c0.ckpt,policy:assets/policies/dvc_c0_c1.ckpt,policy:assets/policies/dvc_gen.ckpt}
config=${5:-configs/randomized.yaml}
bin=${COLONSIM_BIN:-build/src/app/colonsim}
threads=${COLONSIM_THREADS:-$(nproc)}
data=../shared/data
named=C0,C1,C2,C3,$data/ct00090.ply,$data/ct00020.ply,$data/ct00060.stl
generated=$(seq -s, -f 'gen:realistic:%g' 5000 5019)
mkdir -p "$out"
IFS=, read -ra controller_list <<< "$controllers"
for controller in "${controller_list[@]}"; do
  label=$(basename "${controller#policy:}" .ckpt)
  for part in named generated; do
    [ "$part" = named ] && colons=$named n=$episodes || colons=$generated n=$generated_episodes
    dir="$out/$label/$part"
    [ -s "$dir.done" ] && continue  # a finished part is kept: rerun to complete an interrupted table
    mkdir -p "$out/$label"
    echo "[generalisation] $label on the $part colons ($n episodes each)"
    "$bin" eval --colon "$colons" --controller "$controller" --episodes "$n" --threads "$threads" \
      --config "$config" --out "$dir" > "$dir.log" 2>&1 || { echo "failed: see $dir.log"; exit 1; }
    date > "$dir.done"
  done
done
/usr/bin/python3 - "$out" "${controller_list[@]}" <<'EOF'
import csv, glob, math, os, sys
out, controllers = sys.argv[1], sys.argv[2:]
groups = [("C0", "named/C0"), ("C1", "named/C1"), ("C2", "named/C2"), ("C3", "named/C3"),
          ("20 generated (seeds 5000-5019)", "generated/gen:realistic:*"),
          ("ct00090", "named/ct00090"), ("ct00020", "named/ct00020"), ("ct00060", "named/ct00060")]

def wilson(k, n, z=1.96):
    if n == 0: return (0.0, 0.0)
    p, d = k / n, 1 + z * z / n
    c = (p + z * z / (2 * n)) / d
    h = z * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n)) / d
    return (max(0.0, c - h), min(1.0, c + h))

labels = [os.path.basename(c.split("policy:")[-1]).removesuffix(".ckpt") for c in controllers]
lines = ["| colons | " + " | ".join(labels) + " |", "|---|" + "---:|" * len(labels)]
for name, pattern in groups:
    cells = []
    for label in labels:
        rows = []
        for path in glob.glob(f"{out}/{label}/{pattern}/episodes.csv"):
            rows += list(csv.DictReader(open(path)))
        if not rows:
            cells.append("-")
            continue
        n, k = len(rows), sum(int(float(r["success"])) for r in rows)
        lo, hi = wilson(k, n)
        perf = [float(r["perforations"]) for r in rows]
        esc = sum(int(float(r["escapes"])) for r in rows)
        toi = [float(r["toi_s"]) for r in rows if int(float(r["success"]))]
        ld = [float(r["average_ld"]) for r in rows if not math.isnan(float(r["average_ld"]))]
        toi_text = "-"
        if toi:
            mean = sum(toi) / len(toi)
            sd = math.sqrt(sum((t - mean) ** 2 for t in toi) / (len(toi) - 1)) if len(toi) > 1 else 0.0
            toi_text = f"{mean:.0f} ± {sd:.0f} s"
        ld_text = f"{sum(ld) / len(ld):.2f}" if ld else "-"
        cells.append(f"{k}/{n} ({100 * lo:.0f}-{100 * hi:.0f}%), TOI {toi_text}, LD {ld_text}, "
                     f"perf {sum(perf) / n:.1f} (max {max(perf):.0f}), esc {esc}")
    lines.append(f"| {name} | " + " | ".join(cells) + " |")
text = "\n".join(lines) + "\n"
open(f"{out}/generalisation.md", "w").write(text)
print(text, end="")
EOF
