#!/usr/bin/env bash
# Strong and weak scaling over MPI ranks on this machine (docs/performance.md, section
# MPI): dem-step-rate of the mpi preset on the benchmark state tiled k x k, as
#   strong: k = 6 (90,000 disks) and 12 (360,000): 1 rank x 1 thread, 1 rank x 2
#           threads (OpenMP), 2 ranks x 1 thread
#   weak:   1 rank with k = 5 (62,500) and 12 (360,000) against 2 ranks with k = 7
#           (122,500, 1.96x) and 17 (722,500, 2.01x)
# interleaved over ROUNDS rounds (default 3); prints each configuration's median rate
# and its ratio to 1 rank x 1 thread at the same k (weak: per rank), with each rank's
# ghosts against the surface-to-volume model. Needs: bash scripts/build mpi, and
# bash perf/state.sh (the checkpoint).
#
#   ROUNDS=3 bash perf/mpi_scaling.sh
set -euo pipefail
cd "$(dirname "$0")/.."
rounds=${ROUNDS:-3}
exe=build/mpi/perf/dem-step-rate
[ -x "$exe" ] || { echo "build the mpi preset first: bash scripts/build mpi" >&2; exit 1; }
ck=$(bash perf/state.sh openmp)
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMP_PROC_BIND=false
log=build/mpi-scaling.log
: > "$log"
configs=("6 1 1" "6 1 2" "6 2 1" "12 1 1" "12 1 2" "12 2 1" "5 1 1" "7 2 1" "17 2 1")
echo "# $(lscpu | sed -n 's/^Model name: *//p'), $(nproc) cores; commit $(git rev-parse --short HEAD); $rounds rounds" | tee -a "$log"
for r in $(seq "$rounds"); do
  for c in "${configs[@]}"; do
    read -r k np t <<< "$c"
    line=$(OMP_NUM_THREADS=$t mpirun --oversubscribe --bind-to none -np "$np" "$exe" "$ck" "$k" 2>/dev/null | grep "^k ")
    echo "round $r ranks $np threads $t $line" | tee -a "$log"
  done
done
/usr/bin/python3 - "$log" <<'PY'
import re, statistics, sys
runs = {}
for line in open(sys.argv[1]):
    m = re.match(r"round \d+ ranks (\d+) threads (\d+) k (\d+): (\d+) disks, \d+ steps, ([\d.e+]+) particle-steps/s", line)
    if not m: continue
    np_, t, k, n, rate = int(m[1]), int(m[2]), int(m[3]), int(m[4]), float(m[5])
    g = re.search(r"ghosts per rank (\d+) \(largest \d+, surface-to-volume model (\d+)\), ([\d.]+) kB", line)
    runs.setdefault((k, np_, t), {"n": n, "rates": [], "ghosts": g.groups() if g else None})["rates"].append(rate)
med = {key: statistics.median(v["rates"]) for key, v in runs.items()}
print(f"{'k':>3} {'disks':>8} {'ranks x threads':>15} {'particle-steps/s':>17} {'rounds':>19} {'vs 1x1':>7}  ghosts/rank (model)")
for (k, np_, t), v in sorted(runs.items()):
    base = med.get((k, 1, 1))
    ratio = f"{med[(k, np_, t)] / base:.2f}" if base else ""
    g = f"{v['ghosts'][0]} ({v['ghosts'][1]}), {v['ghosts'][2]} kB/step" if v["ghosts"] else ""
    print(f"{k:>3} {v['n']:>8} {f'{np_} x {t}':>15} {med[(k, np_, t)]:>17.3e} {min(v['rates']):.3e}-{max(v['rates']):.3e} {ratio:>7}  {g}")
for small, big in ((5, 7), (12, 17)):
    if (small, 1, 1) in med and (big, 2, 1) in med:
        n1, n2 = runs[(small, 1, 1)]["n"], runs[(big, 2, 1)]["n"]
        # per-rank rate of the 2-rank run over the 1-rank rate: 1 is perfect weak scaling
        print(f"weak: {n1} disks on 1 rank -> {n2} on 2 ranks: efficiency {med[(big, 2, 1)] / 2 / med[(small, 1, 1)]:.2f}")
PY
