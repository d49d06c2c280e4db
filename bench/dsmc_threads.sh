#!/usr/bin/env bash
# DSMC over cores (a benchmark, not a test; issue #36 step 3): the paper's frictionless-plate
# wedge (configs/paper/dsmc_no_wall_friction.toml) at several weights, on 1 and 2 OpenMP threads
# (passive and active waiting), against the MD of the same case; REPS interleaved rounds, medians
# of the whole command's wall time and of the DSMC's loop time (summary.json loop_seconds).
#   bash bench/dsmc_threads.sh [REPS] [BINARY]
#   WEIGHTS="1 0.1 0.02" WINDOW=0.5 WARMUP=1.0 bash bench/dsmc_threads.sh 5
set -euo pipefail
REPS=${1:-5}
GS=${2:-build/granshock}
WEIGHTS=${WEIGHTS:-"1 0.1 0.02"}
WINDOW=${WINDOW:-0.5}
WARMUP=${WARMUP:-1.0}
OUT=${OUT:-/tmp/gs-dsmc-threads}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
declare -A wall loop parts
variants=("1:PASSIVE" "2:PASSIVE" "2:ACTIVE")
for r in $(seq 1 "$REPS"); do
  for w in $WEIGHTS; do
    for v in "${variants[@]}"; do
      d="$OUT/$w-${v/:/-}"
      OMP_NUM_THREADS=${v%:*} OMP_WAIT_POLICY=${v#*:} "$GS" dsmc "$here/configs/paper/dsmc_no_wall_friction.toml" \
        --set dsmc.weight="$w" --set sample.window="$WINDOW" --set run.warmup_time="$WARMUP" \
        --quiet --force --out "$d" > /dev/null
      read -r a b n < <(/usr/bin/python3 -c "import json,sys; s=json.load(open(sys.argv[1])); print(s['wall_seconds'], s['loop_seconds'], s['particles'])" "$d/summary.json")
      wall[$w,$v]+="$a "; loop[$w,$v]+="$b "; parts[$w]=$n
    done
  done
  d="$OUT/md"
  "$GS" md "$here/configs/paper/wedge_no_wall_friction.toml" --set sample.window="$WINDOW" \
    --set run.warmup_time="$WARMUP" --quiet --force --out "$d" > /dev/null
  wall[md]+="$(/usr/bin/python3 -c "import json,sys; print(json.load(open(sys.argv[1]))['wall_seconds'])" "$d/summary.json") "
done
med() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
echo "MD of the same case (one core): wall $(echo "${wall[md]}" | med) s"
printf '%-7s %-10s %-13s %9s %9s %12s\n' weight particles threads:wait wall_s loop_s loop_speedup
for w in $WEIGHTS; do
  l1=$(echo "${loop[$w,1:PASSIVE]}" | med)
  for v in "${variants[@]}"; do
    l=$(echo "${loop[$w,$v]}" | med)
    printf '%-7s %-10s %-13s %9.3f %9.3f %12.2f\n' "$w" "${parts[$w]}" "$v" "$(echo "${wall[$w,$v]}" | med)" "$l" \
      "$(echo "$l1 / $l" | bc -l)"
  done
done
