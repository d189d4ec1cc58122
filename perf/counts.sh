#!/usr/bin/env bash
# Where the whole biaxial step's time goes against the machine's limits: instructions,
# data references and cache misses per particle-step from valgrind's callgrind (the
# development machine's VM has no hardware counters: `perf stat -e instructions` says
# "not supported"), per kernel and in all, beside the measured time of the same binary
# (cycles at the core's clock, measured by a chain of dependent adds), giving instructions per cycle and bytes per cycle.
#   bash perf/counts.sh [K]        (tiling of the 2,500-disk state, default 3: 22,500 disks)
# valgrind 3.19 does not decode AVX-512, so the counts come from an AVX2 build
# (-march=x86-64-v3, build/counts); its time is measured here too, one thread, pinned.
# Two runs of 100 and 300 steps after the same setup: their difference is 200 steps
# without setup. Output: build/counts/counts-K.txt (the table) and the raw callgrind files.
set -euo pipefail
cd "$(dirname "$0")/.."
k=${1:-3}
out=build/counts
kokkos_args=$(bash scripts/setup openmp | tail -n 1)
{ cmake -S . -B "$out" -G Ninja $kokkos_args -DDEM_NATIVE=OFF -DCMAKE_CXX_FLAGS="-march=x86-64-v3" \
    -DDEM_BUILD_TESTS=OFF -DDEM_BUILD_APP=OFF && cmake --build "$out" -j "$(nproc)" --target dem_step_rate; } >"$out.log" 2>&1 \
  || { tail -n 30 "$out.log" >&2; exit 1; }
[ -x build/openmp/app/dem-biaxial ] || bash scripts/build openmp
state=$(bash perf/state.sh openmp)
bin=$out/perf/dem-step-rate
cpu=${PIN_CPU:-$(( $(nproc) - 1 ))}
run() { taskset -c "$cpu" env OMP_NUM_THREADS=1 OMP_PROC_BIND=false DEM_STEP_RATE_STEPS="$1" "${@:2}"; }
for steps in 100 300; do
  run "$steps" valgrind --tool=callgrind --cache-sim=yes --callgrind-out-file="$out/callgrind-$k-$steps.out" \
    "$bin" "$state" "$k" >"$out/callgrind-$k-$steps.log" 2>&1
done
# The same binary's time and kernel profile: five windows of 1,000 steps.
run 5000 "$bin" --profile "$state" "$k" >"$out/time-$k.txt"
# The core's clock while it runs (the VM reports only the TSC's nominal 2.1 GHz): a chain
# of 2e9 dependent integer adds, one per cycle on any x86-64 core, timed on the same CPU.
printf '%s\n' '#include <stdio.h>' '#include <time.h>' 'int main(void) { unsigned long x = 0; struct timespec a, b;' \
  'clock_gettime(CLOCK_MONOTONIC, &a); for (long i = 0; i < 200000000; ++i) __asm__ volatile(' \
  '"add $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0\n\tadd $1,%0" : "+r"(x));' \
  'clock_gettime(CLOCK_MONOTONIC, &b); printf("%.0f\n", 2e9 / ((b.tv_sec - a.tv_sec) + 1e-9 * (b.tv_nsec - a.tv_nsec)) / 1e6); return (int)(x & 0); }' \
  >"$out/clock.c"
cc -O2 -o "$out/clock" "$out/clock.c"
mhz=$(taskset -c "$cpu" "$out/clock")
/usr/bin/python3 - "$out" "$k" "$mhz" <<'PY' | tee "$out/counts-$k.txt"
import re, subprocess, sys
out, k, mhz = sys.argv[1], int(sys.argv[2]), float(sys.argv[3])
timing = open(f"{out}/time-{k}.txt").read()
m = re.search(r"(\d+) steps, ([0-9.e+]+) particle-steps/s", timing)
timed_steps, rate = int(m.group(1)), float(m.group(2))
kernel_s = {l.split()[0]: float(l.split()[2]) for l in timing.splitlines() if l.startswith("dem::")}
n = 2500 * k * k
events = ["Ir", "Dr", "Dw", "D1mr", "D1mw", "DLmr", "DLmw"]
# Kernels by the function their body is inlined into (callgrind's inclusive cost).
# name, callgrind function, kernel-timer prefix
kernels = [("pair pass (contact law, history, stress)", "PairSums dem::(anonymous namespace)::pair_pass<", "dem::force_pairs"),
           ("gather (forces, kinetic stress, corrector, predictor)", "GatherSums dem::(anonymous namespace)::gather_pass<",
            "dem::force_gather"),
           ("neighbour list builds", "???:dem::build_neighbors(", "dem::neighbor")]
def costs(steps):
    text = subprocess.run(["callgrind_annotate", "--inclusive=yes", "--threshold=100", f"--show={','.join(events)}",
                           f"{out}/callgrind-{k}-{steps}.out"], capture_output=True, text=True, check=True).stdout
    total, per = None, {name: [0] * len(events) for name, _, _ in kernels}
    for line in text.splitlines():
        tok = re.sub(r"\(\s*[\d.]+%\)", "", line).split()
        if len(tok) <= len(events) or not all(re.fullmatch(r"[\d,]+|\.", t) for t in tok[:len(events)]):
            continue
        nums, name = [int(t.replace(",", "")) if t != "." else 0 for t in tok[:len(events)]], " ".join(tok[len(events):])
        if name == "PROGRAM TOTALS":
            total = nums
        for kname, key, _ in kernels:
            if key in name:  # every instantiation of the kernel's function (models, what follows the gather)
                per[kname] = [a + b for a, b in zip(per[kname], nums)]
    return total, per
t1, p1 = costs(100)
t3, p3 = costs(300)
ps = 200.0 * n  # particle-steps between the two runs
cyc = mhz * 1e6 / rate  # cycles per particle-step at the nominal clock
def row(name, a, b, cycles):
    d = [(y - x) / ps for x, y in zip(a, b)]
    ir, refs, l1m, llm = d[0], d[1] + d[2], d[3] + d[4], d[5] + d[6]
    return (f"{name:<55} {ir:7.1f} {refs:6.1f} {l1m:7.2f} {llm:7.3f} {64 * l1m:6.1f} {64 * llm:6.2f} {cycles:7.1f} "
            f"{ir / cycles if cycles > 0 else float('nan'):5.2f} {64 * l1m / cycles if cycles > 0 else float('nan'):7.2f}")
print(f"K = {k}: {n} disks; AVX2 build, 1 thread; {rate:.4g} particle-steps/s measured = {cyc:.1f} cycles "
      f"per particle-step at the measured clock, {mhz:.0f} MHz")
print(f"{'per particle-step':<55} {'instr':>7} {'refs':>6} {'L1 miss':>7} {'LL miss':>7} {'L1 B':>6} {'LL B':>6} "
      f"{'cycles':>7} {'IPC':>5} {'L1 B/cy':>7}")
print(row("whole step", t1, t3, cyc))
for name, _, prefix in kernels:
    s = sum(v for kname, v in kernel_s.items() if kname.startswith(prefix))
    if p3[name][0] - p1[name][0] > 0:
        print(row(name, p1[name], p3[name], s * mhz * 1e6 / (timed_steps * n)))
    else:
        print(f"{name:<55} none in the 200 counted steps ({s * mhz * 1e6 / (timed_steps * n):.1f} cycles per particle-step timed)")
PY
