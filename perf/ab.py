#!/usr/bin/env python3
"""Interleaved A/B timing of two dem-bench binaries on a shared machine.

Usage (from the repository root): python3 perf/ab.py THREADS REPS FILTER [BIN_A [BIN_B]]
  BIN_A defaults to build/baseline/dem-bench (copy the reference build there),
  BIN_B to build/openmp/perf/dem-bench; MIN_TIME (environment) sets --benchmark_min_time.
  The sample is DEM_BENCH_STATE (default build/perf-state/state/iso); DEM_BENCH_STATE_A /
  DEM_BENCH_STATE_B override it per binary (a dem-bench that reads a checkpoint against
  one that reads a state folder).
Each repetition runs both binaries once, the order swapped every repetition; prints
the median real time of each benchmark for A and B and the speed ratio A/B, the ratio of
the fastest runs, the median of the per-repetition ratios, every run and the 1-minute
load average over the measurement.
"""
import json, os, subprocess, sys, statistics, time
threads, reps, filt = sys.argv[1], int(sys.argv[2]), sys.argv[3]
A = sys.argv[4] if len(sys.argv) > 4 else "build/baseline/dem-bench"
B = sys.argv[5] if len(sys.argv) > 5 else "build/openmp/perf/dem-bench"
min_time = os.environ.get("MIN_TIME", "0.5")
# OpenMP's default wait policy (threads spin between the step's kernels): "passive"
# doubles the step time at 2,500 disks on 2 threads.
env = dict(os.environ, OMP_NUM_THREADS=threads, OMP_PROC_BIND="false")
state = os.environ.get("DEM_BENCH_STATE", "build/perf-state/state/iso")
states = {A: os.environ.get("DEM_BENCH_STATE_A", state), B: os.environ.get("DEM_BENCH_STATE_B", state)}
# The two vCPUs of the development machine run at different speeds (CPU 0 1.3x slower
# than CPU 1 for hours on 2026-12-14; on 2026-12-15 either was the slow one at times):
# one-thread runs are pinned to one CPU (PIN_CPU, default the last), or each process
# would land on either and time that, not the code.
pin = ["taskset", "-c", os.environ.get("PIN_CPU", str(os.cpu_count() - 1))] if threads == "1" else []
res = {A: {}, B: {}}
load = [os.getloadavg()[0]]
t0 = time.strftime("%Y-%m-%d %H:%M UTC", time.gmtime())
for r in range(reps):
    for exe in ((A, B) if r % 2 == 0 else (B, A)):
        out = subprocess.run(pin + [exe, "--benchmark_filter=" + filt, "--benchmark_format=json",
                              "--benchmark_min_time=" + min_time], env=dict(env, DEM_BENCH_STATE=states[exe]), capture_output=True, text=True, check=True).stdout
        for b in json.loads(out)["benchmarks"]:
            res[exe].setdefault(b["name"], []).append(b["real_time"] * {"ms": 1, "us": 1e-3, "ns": 1e-6}[b["time_unit"]])
    load.append(os.getloadavg()[0])
print(f"{t0}, threads {threads}, {reps} interleaved reps, min_time {min_time}, load avg (1 min) {min(load):.2f}-{max(load):.2f}")
# The machine's noise comes in episodes of seconds (other tenants): besides the medians,
# the fastest run of each (the quiet-machine figure) and the median of the ratios of the
# two runs of each repetition (adjacent in time, so they share an episode).
print(f"{'benchmark':45s} {'A median ms':>12s} {'B median ms':>12s} {'A/B':>6s} {'min A/B':>8s} {'paired':>7s}   A runs / B runs")
for name in res[A]:
    ra, rb = res[A][name], res[B][name]
    a, b = statistics.median(ra), statistics.median(rb)
    paired = statistics.median(x / y for x, y in zip(ra, rb))
    print(f"{name:45s} {a:12.4f} {b:12.4f} {a/b:6.3f} {min(ra)/min(rb):8.3f} {paired:7.3f}   {' '.join(f'{x:.3f}' for x in ra)} / {' '.join(f'{x:.3f}' for x in rb)}")
