#!/usr/bin/env bash
# Engine throughput on the side-by-side workloads of bench/RESULTS.md (a benchmark, not a test):
# elastic smooth spheres in a periodic box from an fcc start, 5 collisions per particle of
# equilibration, then TIMED collisions per particle, a thermo row (energy and overlap audit)
# every 1 tau, one core (taskset). Prints, per workload and binary, the median over REPS runs of
# the pair collisions per second of the event loop (summary.json: collisions_total /
# loop_seconds, the equilibration included), and the peak RSS per particle (/usr/bin/time), also
# as growth over the same binary's 32-particle run (the executable and its libraries alone hold
# ~37 MB, 377 B per particle at N = 97 556); with several binaries, runs are interleaved and the
# ratio to the first binary is printed, of the medians and as the median of each round's ratio.
#   bash bench/md_workloads.sh [REPS] BINARY [BINARY ...]
#   WORKLOADS="10976:0.2" bash bench/md_workloads.sh 5 build/granshock /tmp/old/granshock
set -euo pipefail
REPS=${1:-5}; shift
BINS=("$@")
[ ${#BINS[@]} -gt 0 ] || BINS=(build/granshock)
OUT=${OUT:-/tmp/gs-md-workloads}
WORKLOADS=${WORKLOADS:-"10976:0.2:100 10976:0.05:100 97556:0.2:50"}
CPU=${CPU:-0}
mkdir -p "$OUT"
here=$(cd "$(dirname "$0")/.." && pwd)
declare -A rates rss base_kb
for b in "${!BINS[@]}"; do
  /usr/bin/time -f "%M" -o "$OUT/base-$b.rss" "${BINS[$b]}" md "$here/configs/box.toml" --set particles.count=32 \
    --set run.collisions_per_particle=5 --quiet --force --out "$OUT/base-$b" > /dev/null
  base_kb[$b]=$(cat "$OUT/base-$b.rss")
done
for r in $(seq 1 "$REPS"); do
  for w in $WORKLOADS; do
    IFS=: read -r n phi timed <<< "$w"
    for b in "${!BINS[@]}"; do
      d="$OUT/$n-$phi-$b"
      /usr/bin/time -f "%M" -o "$d.rss" taskset -c "$CPU" "${BINS[$b]}" md "$here/configs/box.toml" \
        --set particles.count="$n" --set particles.packing_fraction="$phi" \
        --set run.equilibration_collisions_per_particle=5 \
        --set run.collisions_per_particle="$((timed + 5))" --set run.thermo_interval=1 \
        --quiet --force --out "$d" > /dev/null
      rate=$(/usr/bin/python3 - "$d/summary.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
print(s["collisions_total"] / s["loop_seconds"])
PY
)
      rates[$w,$b]+="$rate "
      rss[$w,$b]+="$(( $(cat "$d.rss") * 1024 / n )):$(( ($(cat "$d.rss") - ${base_kb[$b]}) * 1024 / n )) "
    done
  done
done
for w in $WORKLOADS; do
  for b in "${!BINS[@]}"; do
    /usr/bin/python3 - "$w" "${BINS[$b]}" "${rates[$w,$b]}" "${rss[$w,$b]}" "${rates[$w,0]}" <<'PY'
import statistics, sys
w, binary, rates, rss, base = sys.argv[1:6]
rates = [float(x) for x in rates.split()]
growth = [float(x.split(":")[1]) for x in rss.split()]; rss = [float(x.split(":")[0]) for x in rss.split()]
base = [float(x) for x in base.split()]
n, phi, _ = w.split(":")
m = statistics.median(rates)
# the ratio within each round (the binaries ran one after the other) is robust to the machine's
# drift between rounds, which moves both; the ratio of the medians is printed beside it
per_round = statistics.median(r / b for r, b in zip(rates, base))
print(f"N = {n:>6}, phi = {phi:>4}  {binary:40s} {m/1e3:7.0f} k collisions/s "
      f"(runs {', '.join(f'{x/1e3:.0f}' for x in rates)})  peak RSS {statistics.median(rss):5.0f} B/particle"
      f" (growth over 32 particles {statistics.median(growth):4.0f})"
      f"  ratio to first {m / statistics.median(base):.3f} (median of per-round ratios {per_round:.3f})")
PY
  done
done
