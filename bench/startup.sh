#!/usr/bin/env bash
# The process's fixed weight (a benchmark, not a test; issue #36 "a lean process"): for each
# binary, the shared libraries it maps at start (ldd), and over REPS interleaved rounds the median
# wall time (date, around time(1) and taskset) and peak RSS (/usr/bin/time) of `granshock --version`, of an N = 32 box run (the
# engine's fixed cost) and of an explicit continuum step of the paper's cell (1 ms of flow);
# with several binaries the ratio to the first is printed.
#   bash bench/startup.sh [REPS] BINARY [BINARY ...]
set -euo pipefail
REPS=${1:-7}; shift
BINS=("$@")
[ ${#BINS[@]} -gt 0 ] || BINS=(build/granshock)
OUT=${OUT:-/tmp/gs-startup}
CPU=${CPU:-0}
here=$(cd "$(dirname "$0")/.." && pwd)
mkdir -p "$OUT"
cases=(true version box32 explicit)  # true: /bin/true, the overhead of the timing itself
run_case_args() {  # binary case out: the command line (wall time includes time(1) and taskset)
  case "$2" in
    true) echo "/bin/true" ;;
    version) echo "$1 --version" ;;
    box32) echo "$1 md $here/configs/box.toml --set particles.count=32 --set run.collisions_per_particle=5" \
             "--quiet --force --out $3" ;;
    explicit) echo "$1 continuum $here/configs/paper/continuum.toml --set continuum.cell=4" \
                "--set continuum.solver=explicit --set run.max_time=0.001 --quiet --force --out $3" ;;
  esac
}
declare -A wall rss
for r in $(seq 1 "$REPS"); do
  for c in "${cases[@]}"; do
    for b in "${!BINS[@]}"; do
      t0=$(date +%s%N)
      OMP_NUM_THREADS=1 /usr/bin/time -f "%M" -o "$OUT/t" taskset -c "$CPU" \
        $(run_case_args "${BINS[$b]}" "$c" "$OUT/$c-$b") > /dev/null 2>&1
      t1=$(date +%s%N)
      w=$(echo "($t1 - $t0) / 1000000000" | bc -l); m=$(cat "$OUT/t")
      wall[$c,$b]+="$w "; rss[$c,$b]+="$m "
    done
  done
done
med() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR%2 ? a[(NR+1)/2] : (a[NR/2]+a[NR/2+1])/2)}'; }
printf '%-44s %6s %10s %10s %10s\n' binary libs case wall_ms peak_MB
for b in "${!BINS[@]}"; do
  libs=$(ldd "${BINS[$b]}" | wc -l)
  for c in "${cases[@]}"; do
    w=$(echo "${wall[$c,$b]}" | med); m=$(echo "${rss[$c,$b]}" | med)
    w0=$(echo "${wall[$c,0]}" | med); m0=$(echo "${rss[$c,0]}" | med)
    printf '%-44s %6s %10s %10.0f %10.1f   (x%.2f wall, x%.2f RSS of the first)\n' "${BINS[$b]}" "$libs" "$c" \
      "$(echo "$w * 1000" | bc -l)" "$(echo "$m / 1024" | bc -l)" "$(echo "$w / $w0" | bc -l)" "$(echo "$m / $m0" | bc -l)"
  done
done
