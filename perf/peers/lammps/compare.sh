#!/usr/bin/env bash
# Peer comparison with LAMMPS on the system of BM_BiaxialStep/3 (22,500 disks): runs
# ours at 1 thread, LAMMPS at 1 MPI rank, ours at 2 threads, LAMMPS at 2 ranks, back to
# back, and prints particle-steps/s and the ratio ours / LAMMPS. See README.md here for
# the parameter mapping and what differs between the two steps.
#
#   bash perf/peers/lammps/compare.sh [out.json]
#
# Environment: ROUNDS (default 3): the four runs are repeated ROUNDS times and each
# ratio is the median over the rounds of the ratio within a round (the two codes of a
# round run seconds apart, so the slow load episodes of a shared machine hit both);
# STEPS (LAMMPS steps per timed run, 3 runs, default 500), K (tiling
# factor of the 2,500-disk state: 1, 3, 6 or 12; default 3), PIN (default 1: both codes
# pinned with taskset to the same CPUs, CPU 0 for the 1-way runs and CPUs 0,1 for the
# 2-way runs; the development machine's two vCPUs run at different speeds, up to 1.3x
# apart, so unpinned 1-way runs timed whichever CPU each process landed on; PIN=0
# leaves placement to the OS; PIN_CPU sets the 1-way runs' CPU).
# Installs Debian's lammps with apt-get if it is missing, makes the benchmark state if
# it is missing or stale (perf/state.sh), and builds the openmp preset only if dem-bench is missing.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../../.."
out_json=${1:-}
STEPS=${STEPS:-500}
ROUNDS=${ROUNDS:-3}
K=${K:-3}
PY=/usr/bin/python3
work=build/peers/lammps
state=build/perf-state/state/iso
mkdir -p "$work"

log() { echo "[lammps-peer] $*" >&2; }

# --- LAMMPS -------------------------------------------------------------------------
find_lmp() { for b in lmp lmp_openmpi lmp_mpi lmp_serial; do command -v "$b" && return 0; done; return 1; }
if ! LMP=$(find_lmp); then
  log "installing Debian's lammps (apt-get install -y lammps)"
  sudo=; [ "$(id -u)" -ne 0 ] && sudo=sudo
  $sudo apt-get install -y lammps >"$work/apt.log" 2>&1 \
    || { $sudo apt-get update >>"$work/apt.log" 2>&1 && $sudo apt-get install -y lammps >>"$work/apt.log" 2>&1; } \
    || { tail -n 20 "$work/apt.log" >&2; log "apt-get install lammps failed"; exit 1; }
  LMP=$(find_lmp) || { log "lammps installed but no lmp binary found"; exit 1; }
fi
command -v mpirun >/dev/null || { log "mpirun not found (Debian's lammps pulls openmpi-bin)"; exit 1; }
mpi_flags=(--bind-to none -x OMP_NUM_THREADS=1)
[ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root --oversubscribe)

# --- ours: binaries and state ---------------------------------------------------------
bench=build/openmp/perf/dem-bench
app=build/openmp/app/dem-biaxial
if [ ! -x "$bench" ] || [ ! -x "$app" ]; then
  log "dem-bench or dem-biaxial missing: bash scripts/build openmp"
  bash scripts/build openmp
fi
bash perf/state.sh openmp >/dev/null

# --- the same system as a LAMMPS data file ------------------------------------------
"$PY" "$here/make_data.py" "$state" "$work" "$K" >"$work/system.json"
N=$("$PY" -c 'import json,sys; print(json.load(open(sys.argv[1]))["n"])' "$work/system.json")

pin() {  # pin <ncpu> cmd...: optional taskset
  local n=$1; shift
  if [ "${PIN:-1}" = 1 ]; then taskset -c "$( [ "$n" = 1 ] && echo "${PIN_CPU:-0}" || echo 0-$((n - 1)) )" "$@"; else "$@"; fi
}
run_ours() {  # threads round
  local t=$1 f="$work/ours_$1_r$2.json"
  log "ours, $t thread(s): BM_BiaxialStep/$K x 3 repetitions"
  pin "$t" env OMP_PROC_BIND=false OMP_NUM_THREADS="$t" DEM_BENCH_STATE=build/perf-state/checkpoint.bin "$bench" \
    --benchmark_filter="^BM_BiaxialStep/$K/" --benchmark_repetitions=3 \
    --benchmark_out="$f" --benchmark_out_format=json >"$work/ours_$t.log" 2>&1 && rc=0 || rc=$?
  grep -q particle_steps_per_s "$f" 2>/dev/null \
    || { tail -n 20 "$work/ours_$t.log" >&2; log "no BM_BiaxialStep/$K result (exit $rc)"; exit 1; }
  # A failing exit after complete results (the JSON is written as it goes) is reported only.
  [ "$rc" -eq 0 ] || log "dem-bench exited with $rc after writing its results (see $work/ours_$t.log)"
}
run_lammps() {  # ranks round
  local n=$1 f="$work/lammps_$1_r$2.log"
  log "LAMMPS, $n MPI rank(s): 3 x $STEPS steps"
  pin "$n" mpirun "${mpi_flags[@]}" -np "$n" "$LMP" -nocite -in "$here/in.dem" \
    -var dir "$work" -var steps "$STEPS" -log none >"$f" 2>&1 \
    || { tail -n 20 "$f" >&2; exit 1; }
}

load0=$(cut -d' ' -f1-3 /proc/loadavg)
rm -f "$work"/ours_*_r*.json "$work"/lammps_*_r*.log
for round in $(seq 1 "$ROUNDS"); do
  log "round $round of $ROUNDS"
  run_ours 1 "$round"
  run_lammps 1 "$round"
  run_ours 2 "$round"
  run_lammps 2 "$round"
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)

"$PY" - "$work" "$N" "$STEPS" "$K" "$LMP" "$load0" "$load1" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" "$out_json" "$ROUNDS" <<'EOF'
import json, re, statistics, sys
work, n, steps, k, lmp, load0, load1, rev, out, rounds = sys.argv[1:11]
n, steps, rounds = int(n), int(steps), int(rounds)

def ours(t, r):
    d = json.load(open(f"{work}/ours_{t}_r{r}.json"))
    med = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median"]
    reps = [b["particle_steps_per_s"] for b in d["benchmarks"] if b.get("run_type") == "iteration"]
    return med[0]["particle_steps_per_s"], reps

def lammps(p, r):
    text = open(f"{work}/lammps_{p}_r{r}.log").read()
    loops = [float(m.group(1)) for m in re.finditer(
        rf"Loop time of (\S+) on {p} procs for {steps} steps with {n} atoms", text)]
    if len(loops) != 3:
        raise SystemExit(f"expected 3 timed LAMMPS runs in {work}/lammps_{p}_r{r}.log, found {len(loops)}")
    reps = [n * steps / t for t in loops]
    checks = [l.strip() for l in text.splitlines() if l.startswith("CHECK")]
    builds = [int(x) for x in re.findall(r"Neighbor list builds = (\d+)", text)]
    return statistics.median(reps), reps, checks, builds

system = json.load(open(f"{work}/system.json"))
ver = re.search(r"LAMMPS \((.*?)\)", open(f"{work}/lammps_1_r1.log").read())
rows, result = [], {"system": system, "k": int(k), "lammps_steps_per_run": steps, "rounds": rounds,
                    "lammps_binary": lmp, "lammps_version": ver.group(1) if ver else None,
                    "ours_commit": rev, "loadavg_before": load0, "loadavg_after": load1, "runs": []}
for w in (1, 2):
    per_round = []
    for r in range(1, rounds + 1):
        o, oreps = ours(w, r)
        l, lreps, checks, builds = lammps(w, r)
        per_round.append({"round": r, "ours_particle_steps_per_s": o, "ours_repetitions": oreps,
                          "lammps_particle_steps_per_s": l, "lammps_repetitions": lreps,
                          "ratio_ours_over_lammps": o / l, "lammps_checks": checks,
                          "lammps_neighbor_builds_per_run": builds})
    med = lambda key: statistics.median(x[key] for x in per_round)
    result["runs"].append({"workers": w, "ours_particle_steps_per_s": med("ours_particle_steps_per_s"),
                           "lammps_particle_steps_per_s": med("lammps_particle_steps_per_s"),
                           "ratio_ours_over_lammps": med("ratio_ours_over_lammps"),
                           "lammps_checks": per_round[0]["lammps_checks"], "rounds": per_round})
    rows.append((w, med("ours_particle_steps_per_s"), med("lammps_particle_steps_per_s"),
                 med("ratio_ours_over_lammps"), [x["ratio_ours_over_lammps"] for x in per_round]))
print(f"N = {n}; ours: BM_BiaxialStep/{k} (median of 3); LAMMPS {result['lammps_version']}: "
      f"median of 3 x {steps} steps; {rounds} rounds, medians over the rounds; load average {load0} -> {load1}")
print(f"{'threads/ranks':>13} {'ours p-steps/s':>15} {'LAMMPS p-steps/s':>17} {'ours/LAMMPS':>12}   per round")
for w, o, l, r, rs in rows:
    print(f"{w:>13} {o:>15.4g} {l:>17.4g} {r:>12.3f}   {' '.join(f'{x:.3f}' for x in rs)}")
for c in result["runs"][0]["lammps_checks"]:
    print("LAMMPS", c)
if out:
    with open(out, "w") as f:
        json.dump(result, f, indent=1)
    print(f"written {out}")
EOF
