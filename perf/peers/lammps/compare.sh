#!/usr/bin/env bash
# Peer comparison with LAMMPS on the system of BM_BiaxialStep/3 (22,500 disks): in each
# round, ours at 1 thread and then every 1-core LAMMPS configuration, ours at 2 threads
# and then every 2-core LAMMPS configuration, back to back on the same CPUs. Prints a
# table of particle-steps/s and ratio ours / each configuration, and for 1 and 2 cores
# ours against the fastest LAMMPS configuration. See README.md here for the builds, the
# configurations, the parameter mapping and what differs between the two steps.
#
#   bash perf/peers/lammps/compare.sh [out.json]
#
# LAMMPS builds (LAMMPS_BUILDS, default "debian native"):
#   debian  Debian's generic lammps package binary (installed with apt-get if missing):
#           plain MPI at 1 and 2 ranks;
#   native  Debian's lammps source built with -O3 -march=native, MPI, OpenMP, GRANULAR
#           and OPENMP (build_native.sh, cached; 10-20 min the first time): with the
#           OPENMP package (-sf omp -pk omp T) at 1 rank x 1 thread, 2 ranks x 1 thread
#           and 1 rank x 2 threads, and plain MPI at 1 and 2 ranks.
# Environment: ROUNDS (default 3): the runs are repeated ROUNDS times and each ratio is
# the median over the rounds of the ratio within a round (ours and LAMMPS of a round run
# seconds apart, so the slow load episodes of a shared machine hit both); STEPS (LAMMPS
# steps per timed run, 3 runs, default 500), K (tiling factor of the 2,500-disk state:
# 1, 3, 6 or 12; default 3), PIN (default 1: both codes pinned with taskset to the same
# CPUs, CPU 0 for the 1-core runs and CPUs 0,1 for the 2-core runs; the development
# machine's two vCPUs run at different speeds, up to 1.3x apart, so unpinned 1-core runs
# timed whichever CPU each process landed on; PIN=0 leaves placement to the OS; PIN_CPU
# sets the 1-core runs' CPU).
# Makes the benchmark state if it is missing or stale (perf/state.sh), and builds the
# openmp preset only if dem-bench is missing. Fails if the LAMMPS runs disagree on the
# step-0 checks (every configuration reads the same packing) or on the end checks.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
cd "$here/../../.."
out_json=${1:-}
STEPS=${STEPS:-500}
ROUNDS=${ROUNDS:-3}
K=${K:-3}
LAMMPS_BUILDS=${LAMMPS_BUILDS:-debian native}
PY=/usr/bin/python3
work=build/peers/lammps
state=build/perf-state/state/iso
mkdir -p "$work"

log() { echo "[lammps-peer] $*" >&2; }
for b in $LAMMPS_BUILDS; do
  case "$b" in debian|native) ;; *) log "LAMMPS_BUILDS: unknown build '$b' (debian, native)"; exit 2;; esac
done
want() { [[ " $LAMMPS_BUILDS " == *" $1 "* ]]; }
want debian || want native || { log "LAMMPS_BUILDS is empty"; exit 2; }

# --- LAMMPS builds ------------------------------------------------------------------
sudo=; [ "$(id -u)" -ne 0 ] && sudo=sudo
LMP_DEBIAN= LMP_NATIVE=
if want debian; then
  find_lmp() { for b in /usr/bin/lmp lmp lmp_openmpi lmp_mpi lmp_serial; do command -v "$b" && return 0; done; return 1; }
  if ! LMP_DEBIAN=$(find_lmp); then
    log "installing Debian's lammps (apt-get install -y lammps)"
    $sudo apt-get install -y lammps >"$work/apt.log" 2>&1 \
      || { $sudo apt-get update >>"$work/apt.log" 2>&1 && $sudo apt-get install -y lammps >>"$work/apt.log" 2>&1; } \
      || { tail -n 20 "$work/apt.log" >&2; log "apt-get install lammps failed"; exit 1; }
    LMP_DEBIAN=$(find_lmp) || { log "lammps installed but no lmp binary found"; exit 1; }
  fi
fi
if want native; then
  LMP_NATIVE=$(bash "$here/build_native.sh") || { log "build_native.sh failed"; exit 1; }
fi
command -v mpirun >/dev/null || { log "mpirun not found (openmpi-bin)"; exit 1; }
mpi_flags=(--bind-to none)
[ "$(id -u)" -eq 0 ] && mpi_flags+=(--allow-run-as-root --oversubscribe)
# Installed packages of each binary (lmp -h), for the JSON.
for b in debian native; do
  v=LMP_${b^^}; [ -n "${!v}" ] || continue
  OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 "${!v}" -h 2>&1 \
    | sed -n '/^Installed packages:/,/^List of individual style options/p' | sed '1d;$d' | tr -s ' \n' ' ' >"$work/packages_$b.txt" || true
done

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
# in.dem, then the styles in use (info: pair style, fix styles). The OPENMP runs read a
# copy of in.dem with the suffix off around `fix nve/sphere disc`: this LAMMPS's
# fix nve/sphere/omp ignores `disc` (it hard-codes the sphere's J = 2/5 m r^2), which
# changes the trajectory (the end checks) though not the work. OMP_NVE=1 keeps it (all
# styles with the omp suffix; those runs' end checks are compared among themselves).
printf 'include %s\ninfo system fixes\n' "$here/in.dem" >"$work/in.run"
if [ "${OMP_NVE:-0}" = 1 ]; then
  cp "$work/in.run" "$work/in.omp.run"
else
  sed 's|^\(fix  *integrate  *all  *nve/sphere disc\b.*\)$|suffix off\n\1\nsuffix on|' "$here/in.dem" >"$work/in.omp.dem"
  [ "$(grep -c '^suffix off$' "$work/in.omp.dem")" = 1 ] \
    || { log "in.dem: no single 'fix integrate all nve/sphere disc' line to keep off the omp suffix"; exit 1; }
  printf 'include %s\ninfo system fixes\n' "$work/in.omp.dem" >"$work/in.omp.run"
fi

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

# The LAMMPS configurations: id build cores ranks threads suffix.
configs=()
want debian && configs+=("debian_mpi_1 debian 1 1 1 -" "debian_mpi_2 debian 2 2 1 -")
want native && configs+=("native_omp_1x1 native 1 1 1 omp" "native_mpi_1 native 1 1 1 -"
                         "native_omp_2x1 native 2 2 1 omp" "native_omp_1x2 native 2 1 2 omp" "native_mpi_2 native 2 2 1 -")
printf '%s\n' "${configs[@]}" >"$work/configs.txt"
run_lammps() {  # id build cores ranks threads suffix round
  local id=$1 build=$2 cores=$3 np=$4 nt=$5 sfx=$6 f="$work/lammps_$1_r$7.log" v=LMP_${2^^}
  local acc=() inp=$work/in.run
  if [ "$sfx" = omp ]; then acc=(-sf omp -pk omp "$nt"); inp=$work/in.omp.run; fi
  log "LAMMPS $build, $np rank(s) x $nt thread(s)$( [ "$sfx" = omp ] && echo ", -sf omp" ): 3 x $STEPS steps"
  pin "$cores" mpirun "${mpi_flags[@]}" -x OMP_NUM_THREADS="$nt" -x OMP_PROC_BIND=false -np "$np" "${!v}" \
    ${acc[@]+"${acc[@]}"} -nocite -in "$inp" -var dir "$work" -var steps "$STEPS" -log none >"$f" 2>&1 \
    || { tail -n 20 "$f" >&2; log "LAMMPS $id failed (log: $f)"; exit 1; }
}

load0=$(cut -d' ' -f1-3 /proc/loadavg)
rm -f "$work"/ours_*_r*.json "$work"/lammps_*_r*.log
for round in $(seq 1 "$ROUNDS"); do
  log "round $round of $ROUNDS (load average $(cut -d' ' -f1-3 /proc/loadavg))"
  for w in 1 2; do
    run_ours "$w" "$round"
    for c in "${configs[@]}"; do
      read -r id build cores np nt sfx <<<"$c"
      [ "$cores" = "$w" ] && run_lammps "$id" "$build" "$cores" "$np" "$nt" "$sfx" "$round"
    done
  done
done
load1=$(cut -d' ' -f1-3 /proc/loadavg)

"$PY" - "$work" "$N" "$STEPS" "$K" "$load0" "$load1" "$(git rev-parse --short HEAD 2>/dev/null || echo unknown)" \
  "$out_json" "$ROUNDS" "${PIN:-1}" "${PIN_CPU:-0}" "$LMP_DEBIAN" "$LMP_NATIVE" <<'EOF'
import json, os, re, statistics, sys
work, n, steps, k, load0, load1, rev, out, rounds, pin, pin_cpu, lmp_debian, lmp_native = sys.argv[1:14]
n, steps, rounds = int(n), int(steps), int(rounds)
med = statistics.median

def ours(t, r):
    d = json.load(open(f"{work}/ours_{t}_r{r}.json"))
    m = [b for b in d["benchmarks"] if b.get("aggregate_name") == "median"]
    reps = [b["particle_steps_per_s"] for b in d["benchmarks"] if b.get("run_type") == "iteration"]
    return m[0]["particle_steps_per_s"], reps

def lammps(cid, ranks, threads, r):
    path = f"{work}/lammps_{cid}_r{r}.log"
    text = open(path).read()
    loops = [(float(m.group(1)), int(m.group(2))) for m in re.finditer(
        rf"Loop time of (\S+) on (\d+) procs for {steps} steps with {n} atoms", text)]
    if len(loops) != 3:
        raise SystemExit(f"expected 3 timed LAMMPS runs in {path}, found {len(loops)}")
    if any(p != ranks * threads for _, p in loops):
        raise SystemExit(f"{path}: LAMMPS ran on {loops[0][1]} procs, expected {ranks} x {threads}")
    tasks = re.findall(r"CPU use with (\d+) MPI tasks x (\d+) OpenMP threads", text)
    if tasks and any((int(a), int(b)) != (ranks, threads) for a, b in tasks):
        raise SystemExit(f"{path}: LAMMPS reports {tasks[0][0]} MPI tasks x {tasks[0][1]} threads, expected {ranks} x {threads}")
    reps = [n * steps / t for t, _ in loops]
    checks = [l.strip() for l in text.splitlines() if l.startswith("CHECK")]
    builds = [int(x) for x in re.findall(r"Neighbor list builds = (\d+)", text)]
    ver = re.search(r"LAMMPS \((.*?)\)", text)
    pair = re.search(r"^Atoms\s*=.*style = ([^,\s]+)", text, re.M)
    fixes = dict(re.findall(r"^Fix\[\s*\d+\]:\s+([^,\s]+),?\s+style = ([^,\s]+)", text, re.M))
    nbuild = sorted(set(re.findall(r"pair build: (\S+)", text)))
    return {"particle_steps_per_s": med(reps), "repetitions": reps, "checks": checks,
            "neighbor_builds_per_run": builds, "version": ver.group(1) if ver else None,
            "pair_style": pair.group(1) if pair else None, "fix_styles": fixes,
            "neighbor_pair_builds": nbuild}

def nums(line):  # the numbers of a CHECK line after its label, by key
    toks = line.split(":", 1)[1].replace("(", " ").replace(")", " ").split()
    return {a: float(b) for a, b in zip(toks, toks[1:]) if re.fullmatch(r"[a-z_]+", a) and re.fullmatch(r"[-+0-9.eE]+", b)}

system = json.load(open(f"{work}/system.json"))
binaries = {"debian": lmp_debian, "native": lmp_native}
cfgs = []
for line in open(f"{work}/configs.txt"):
    cid, build, cores, np_, nt, sfx = line.split()
    cfgs.append({"id": cid, "build": build, "cores": int(cores), "ranks": int(np_), "threads": int(nt),
                 "suffix": None if sfx == "-" else sfx})

def label(c):
    if c["build"] == "ours":
        return f"ours, {c['threads']} thread{'s' if c['threads'] > 1 else ''}"
    acc = "OPENMP pkg" if c["suffix"] == "omp" else "plain MPI"
    return f"LAMMPS {c['build']}, {acc}, {c['ranks']}r x {c['threads']}t"

ours_runs = {w: [ours(w, r) for r in range(1, rounds + 1)] for w in (1, 2)}
result = {"system": system, "k": int(k), "lammps_steps_per_run": steps, "rounds": rounds,
          "ours_commit": rev, "ours_binary": "build/openmp/perf/dem-bench", "pin": pin == "1",
          "pin_cpu_1core": int(pin_cpu), "loadavg_before": load0, "loadavg_after": load1,
          "lammps_builds": {}, "configs": [], "fastest": [], "runs": []}
for b in sorted({c["build"] for c in cfgs}):
    info = {"binary": binaries[b], "binary_realpath": os.path.realpath(binaries[b])}
    try:
        info["installed_packages"] = open(f"{work}/packages_{b}.txt").read().split()
    except OSError:
        pass
    if b == "native":
        prefix = os.path.dirname(os.path.dirname(binaries[b]))
        try:
            conf = open(f"{prefix}/configure.log").read()
            info["cxx_flags"] = re.search(r"C\+\+ Flags:\s*(.*)", conf).group(1).strip()
            info["enabled_packages"] = re.search(r"Enabled packages:\s*(.*)", conf).group(1).strip()
            info["source"] = open(f"{prefix}/source").read().strip()
        except (OSError, AttributeError):
            pass
    result["lammps_builds"][b] = info
for w in (1, 2):
    result["configs"].append({"id": f"ours_{w}", "build": "ours", "cores": w, "ranks": 1, "threads": w,
                              "particle_steps_per_s": med(o for o, _ in ours_runs[w]),
                              "rounds": [{"round": r + 1, "particle_steps_per_s": o, "repetitions": reps}
                                         for r, (o, reps) in enumerate(ours_runs[w])]})
for c in cfgs:
    per_round = []
    for r in range(1, rounds + 1):
        x = lammps(c["id"], c["ranks"], c["threads"], r)
        x["round"] = r
        x["ratio_ours_over_this"] = ours_runs[c["cores"]][r - 1][0] / x["particle_steps_per_s"]
        per_round.append(x)
    c.update({"binary": binaries[c["build"]], "version": per_round[0]["version"],
              "pair_style": per_round[0]["pair_style"], "fix_styles": per_round[0]["fix_styles"],
              "neighbor_pair_builds": per_round[0]["neighbor_pair_builds"],
              "particle_steps_per_s": med(x["particle_steps_per_s"] for x in per_round),
              "ratio_ours_over_this": med(x["ratio_ours_over_this"] for x in per_round),
              "checks": per_round[0]["checks"], "rounds": per_round})
    result["configs"].append(c)

# Checks: every run reads the same packing (identical step-0 CHECK, mass as expected) and
# ends in the same state (end CHECK, to a tolerance far below the change that J = 2/5
# instead of 1/2 m r^2 makes: 3e-4 in contacts, 4e-3 in mean overlap, 1e-2 in ke). Runs
# with another integrator style (OMP_NVE=1: nve/sphere/omp) are compared among themselves.
problems = []
runs = [(c["id"], x) for c in cfgs for x in c["rounds"]]
step0 = {x["checks"][0] if x["checks"] else None for _, x in runs}
if len(step0) != 1 or None in step0:
    problems.append("step-0 CHECK lines differ between runs: " + " | ".join(map(str, sorted(step0, key=str))))
else:
    v = nums(next(iter(step0)))
    if abs(v["mass_total"] - v["expected"]) > 1e-6 * v["expected"]:
        problems.append(f"total mass {v['mass_total']} != expected {v['expected']}")
tol = {"contacts": 1e-4, "z": 1e-4, "mean_overlap": 1e-4, "ke": 1e-3}
groups = {}
for cid, x in runs:
    if len(x["checks"]) != 2:
        problems.append(f"{cid} round {x['round']}: {len(x['checks'])} CHECK lines, expected 2")
    else:
        groups.setdefault(x["fix_styles"].get("integrate"), []).append((cid, x))
end = {}
for integ, members in groups.items():
    ref_id, ref = members[0]
    dev = {}
    for cid, x in members:
        a, b = nums(ref["checks"][1]), nums(x["checks"][1])
        for key, t in tol.items():
            d = abs(b[key] - a[key]) / max(abs(a[key]), 1e-300)
            dev[key] = max(dev.get(key, 0.0), d)
            if d > t:
                problems.append(f"{cid} round {x['round']}: end {key} {b[key]} vs {a[key]} ({ref_id}), off by {d:.2g} > {t}")
    end[integ] = {"reference": ref_id, "check": ref["checks"][1], "configs": sorted({c for c, _ in members}),
                  "identical": len({x["checks"][1] for _, x in members}) == 1, "max_relative_deviation": dev}
result["checks"] = {"step0": sorted(map(str, step0)), "step0_identical": len(step0) == 1,
                    "end_by_integrator": end, "end_tolerance": tol, "problems": problems}

for w in (1, 2):
    cs = [c for c in cfgs if c["cores"] == w]
    if not cs:
        continue
    best = max(cs, key=lambda c: c["particle_steps_per_s"])
    result["fastest"].append({"cores": w, "config": best["id"], "label": label(best),
                              "ours_particle_steps_per_s": result["configs"][w - 1]["particle_steps_per_s"],
                              "lammps_particle_steps_per_s": best["particle_steps_per_s"],
                              "ratio_ours_over_fastest": best["ratio_ours_over_this"],
                              "ratio_per_round": [x["ratio_ours_over_this"] for x in best["rounds"]]})
    # "runs": the earlier layout (ours vs LAMMPS plain MPI at w ranks, first build of
    # LAMMPS_BUILDS), read by perf/scaling_plot.py.
    plain = [c for c in cs if c["suffix"] is None and c["ranks"] == w][0]
    result["runs"].append({"workers": w, "lammps_config": plain["id"],
                           "ours_particle_steps_per_s": result["configs"][w - 1]["particle_steps_per_s"],
                           "lammps_particle_steps_per_s": plain["particle_steps_per_s"],
                           "ratio_ours_over_lammps": plain["ratio_ours_over_this"], "lammps_checks": plain["checks"]})

vers = sorted({c["version"] for c in cfgs if c["version"]})
print(f"N = {n}; ours: BM_BiaxialStep/{k} (median of 3 repetitions); LAMMPS {', '.join(vers)}: median of 3 x {steps} steps; "
      f"{rounds} round(s), medians over the rounds; pinned: {'yes' if pin == '1' else 'no'}; "
      f"load average {load0} -> {load1}")
print(f"{'configuration':<40} {'cores':>5} {'p-steps/s':>10} {'ours/this':>10}   per round   styles")
for w in (1, 2):
    for c in [x for x in result["configs"] if x["cores"] == w]:
        if c["build"] == "ours":
            print(f"{label(c):<40} {w:>5} {c['particle_steps_per_s']:>10.4g} {'':>10}")
            continue
        fx = c["fix_styles"].get("integrate", "?")
        print(f"{label(c):<40} {w:>5} {c['particle_steps_per_s']:>10.4g} {c['ratio_ours_over_this']:>10.3f}   "
              f"{' '.join(format(x['ratio_ours_over_this'], '.3f') for x in c['rounds']):<11} {c['pair_style']}, {fx}")
for f in result["fastest"]:
    print(f"{f['cores']} core{'s' if f['cores'] > 1 else ''}: ours / fastest LAMMPS ({f['label']}) = "
          f"{f['ratio_ours_over_fastest']:.3f}   per round {' '.join(format(x, '.3f') for x in f['ratio_per_round'])}")
print("LAMMPS", next(iter(step0)) if len(step0) == 1 else "step-0 checks differ")
for integ, e in end.items():
    print(f"LAMMPS {e['check']} (fix {integ}: {len(e['configs'])} configurations, " +
          ("every run identical)" if e["identical"] else
           "largest relative deviation: " + ", ".join(f"{a} {b:.2g}" for a, b in e["max_relative_deviation"].items()) + ")"))
if out:
    with open(out, "w") as f:
        json.dump(result, f, indent=1)
    print(f"written {out}")
if problems:
    for p in problems:
        print("CHECK FAILED:", p, file=sys.stderr)
    sys.exit(1)
EOF
