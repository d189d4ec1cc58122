#!/usr/bin/python3
"""Table and plot of perf/scaling.sh's runs.

Usage: /usr/bin/python3 perf/scaling_plot.py RUN_DIR OUT.png [LAMMPS_DIR]
(Debian's python3, for its python3-matplotlib.)
RUN_DIR holds <preset>_<config>_r<round>.json (Google Benchmark output of BM_BiaxialStep);
LAMMPS_DIR, if given, the JSON files of perf/peers/lammps/compare.sh (any N). Prints a
Markdown table of nanoseconds per particle-step (median over the rounds), the ratio
360,000 / 22,500 per configuration (median and range of the within-round ratios) and
the speed-up of the all-CPU runs over each 1-thread run; draws both against N.
"""
import glob, json, os, re, statistics, sys
from collections import defaultdict

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt

run_dir, png = sys.argv[1], sys.argv[2]
lammps_dir = sys.argv[3] if len(sys.argv) > 3 else None

# ns[(preset, config)][n][round] = ns per particle-step
ns = defaultdict(lambda: defaultdict(dict))
for f in sorted(glob.glob(os.path.join(run_dir, "*_r*.json"))):
    m = re.fullmatch(r"(\w+?)_(\w+)_r(\d+)\.json", os.path.basename(f))
    if not m:
        continue
    preset, config, rnd = m.group(1), m.group(2), int(m.group(3))
    for b in json.load(open(f))["benchmarks"]:
        if b["name"].startswith("BM_BiaxialStep/"):
            ns[(preset, config)][int(b["particles"])][rnd] = 1e9 / b["particle_steps_per_s"]
if not ns:
    sys.exit(f"no BM_BiaxialStep results in {run_dir}")

def med(d):
    return statistics.median(d.values())

keys = sorted(ns, key=lambda k: (k[0] != "openmp", k[1]))
sizes = sorted({n for k in keys for n in ns[k]})
def label(k):
    threads, _, cpu = k[1].partition("_cpu")
    t = threads.rstrip("t")
    return (f"{'double' if k[0] == 'openmp' else k[0]}, {t} thread{'s' if t != '1' else ''}"
            + (f" on CPU {cpu}" if cpu else ""))
print("ns per particle-step (median over rounds)\n")
print("| N | " + " | ".join(label(k) for k in keys) + " |")
print("|---" * (len(keys) + 1) + "|")
for n in sizes:
    print(f"| {n:,} | " + " | ".join(f"{med(ns[k][n]):.1f}" if n in ns[k] else "" for k in keys) + " |")

print("\n360,000 / 22,500 (per round; median, range)\n")
for k in keys:
    a, b = ns[k].get(22500, {}), ns[k].get(360000, {})
    r = [b[x] / a[x] for x in a if x in b]
    if r:
        print(f"- {label(k)}: {statistics.median(r):.2f} ({min(r):.2f}-{max(r):.2f})")

# Speed-up of each all-CPU configuration over each 1-thread one of the same preset.
speedups = {}
for k in keys:
    if k[1].startswith("1t"):
        continue
    for k1 in keys:
        if k1[0] == k[0] and k1[1].startswith("1t"):
            s = {n: statistics.median(ns[k1][n][x] / ns[k][n][x] for x in ns[k][n] if x in ns[k1][n])
                 for n in sizes if n in ns[k] and n in ns[k1]}
            speedups[(k, k1)] = s
print("\nspeed-up (per round, median)\n")
for (k, k1), s in speedups.items():
    print(f"- {label(k)} over {label(k1)}: " + ", ".join(f"{n:,}: {v:.2f}" for n, v in s.items()))

lammps = defaultdict(lambda: defaultdict(list))  # workers -> n -> [ns], medians below
if lammps_dir:
    for f in glob.glob(os.path.join(lammps_dir, "*.json")):
        try:
            d = json.load(open(f))
            for run in d["runs"]:
                lammps[run["workers"]][d["system"]["n"]].append(1e9 / run["lammps_particle_steps_per_s"])
        except (KeyError, ValueError, TypeError):
            continue  # not a compare.sh result
    lammps = {w: sorted((n, statistics.median(t)) for n, t in v.items()) for w, v in lammps.items()}
    if lammps:
        print("\nLAMMPS, ns per particle-step (median of the compare.sh results found): " +
              "; ".join(f"{w} rank(s) " + ", ".join(f"{n:,}: {t:.1f}" for n, t in v) for w, v in sorted(lammps.items())))

fig, (ax, bx) = plt.subplots(1, 2, figsize=(11, 4.2))
for k in keys:
    xs = [n for n in sizes if n in ns[k]]
    ax.plot(xs, [med(ns[k][n]) for n in xs], marker="o", ls="-" if k[0] == "openmp" else "--", label=label(k))
for w, v in sorted(lammps.items()):
    ax.plot([n for n, _ in v], [t for _, t in v], marker="s", ls=":", color="k" if w == 1 else "grey",
            label=f"LAMMPS, {w} rank{'s' if w > 1 else ''}")
ax.set_xscale("log"); ax.set_yscale("log")
ax.set_xlabel("disks N"); ax.set_ylabel("ns per particle-step (biaxial step)")
ax.grid(True, which="both", alpha=0.3); ax.legend(fontsize=7)
for (k, k1), s in speedups.items():
    bx.plot(list(s), list(s.values()), marker="o", ls="-" if k[0] == "openmp" else "--", label=f"{label(k)} / {label(k1)}")
bx.axhline(1.8, color="k", lw=0.8, ls=":")
bx.set_xscale("log"); bx.set_xlabel("disks N"); bx.set_ylabel("speed-up over 1 thread")
bx.grid(True, which="both", alpha=0.3); bx.legend(fontsize=7)
fig.tight_layout()
fig.savefig(png, dpi=120)
print(f"\nwritten {png}")
