#!/usr/bin/env bash
# Whole-step scaling: BM_BiaxialStep (every 2,500 .. 360,000 disks) in double and float,
# on 1 thread pinned to each CPU in turn and on all CPUs, ROUNDS times (rounds interleave
# the configurations, so that a slow episode of a shared machine spreads over all of
# them); then perf/scaling_plot.py prints the table (medians over the rounds) and draws
# docs/performance-scaling.png, with LAMMPS's points where build/peers/lammps/*.json exist.
#
#   bash perf/scaling.sh [out.png]
#
# Environment: ROUNDS (default 3), CPUS (the CPUs of the 1-thread runs, default all),
# OUT (default build/perf-scaling). Builds the openmp and float presets and makes each
# one's benchmark state (perf/state.sh: perf/state.toml) if missing or stale.
set -euo pipefail
cd "$(dirname "$0")/.."
png=${1:-docs/performance-scaling.png}
ROUNDS=${ROUNDS:-3}
OUT=${OUT:-build/perf-scaling}
ncpu=$(nproc)
CPUS=${CPUS:-$(seq -s ' ' 0 $((ncpu - 1)))}
mkdir -p "$OUT"
log() { echo "[scaling] $*" >&2; }

# The float preset is also the test suite's (without perf and app there): configure both on.
bash scripts/build openmp
DEM_TARGETS="dem-bench dem-biaxial" bash scripts/build float -DDEM_BUILD_PERF=ON -DDEM_BUILD_APP=ON
declare -A state_of
for prec in openmp float; do state_of[$prec]=$(bash perf/state.sh "$prec"); done

bench() {  # bench <preset> <threads> <cpus> <tag> <round>
  local prec=$1 t=$2 cpus=$3 tag=$4 r=$5
  log "round $r: $prec, $t thread(s) on CPU(s) $cpus"
  taskset -c "$cpus" env OMP_PROC_BIND=false OMP_NUM_THREADS="$t" DEM_BENCH_STATE="${state_of[$prec]}" \
    "build/$prec/perf/dem-bench" --benchmark_filter='^BM_BiaxialStep/' \
    --benchmark_out="$OUT/${prec}_${tag}_r$r.json" --benchmark_out_format=json >"$OUT/bench.log" 2>&1 \
    || { tail -n 20 "$OUT/bench.log" >&2; exit 1; }
}
rm -f "$OUT"/*_r*.json
for r in $(seq 1 "$ROUNDS"); do
  for prec in openmp float; do
    for c in $CPUS; do bench "$prec" 1 "$c" "1t_cpu$c" "$r"; done
    bench "$prec" "$ncpu" "0-$((ncpu - 1))" "${ncpu}t" "$r"
  done
done
/usr/bin/python3 perf/scaling_plot.py "$OUT" "$png" build/peers/lammps
