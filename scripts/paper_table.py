#!/usr/bin/python3
"""The paper's numbers against an ensemble of runs of scenes/paper.toml (a study folder's
study.csv), each on the same state and axis as the paper's: a Markdown table with the
ensemble's mean, the 95 % interval of that mean, the 95 % prediction interval of one
run (mean +- t s sqrt(1 + 1/N): where a single realisation such as the paper's falls), the
range, and whether the paper's value is inside the prediction interval.

Usage: paper_table.py STUDY_DIR/study.csv
"""
import csv
import math
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "study"))
import stats  # noqa: E402  (study/stats.py, shared with study/aggregate.py)

# label, the state it is measured on, study.csv column, paper value (None: not given),
# scale for printing (100: in %)
ROWS = [
    ("void ratio `e`", "end of the frictionless compression (`compressed`)", "compressed.e", 0.20, 1),
    ("coordination `z`, rattlers counted", "end of the frictionless compression", "compressed.z", 4.2, 1),
    ("coordination `z`, rattlers removed", "end of the frictionless compression", "compressed.z_no_rattlers", 4.2, 1),
    ("void ratio `e`", "after bonding and re-settling with friction (`iso`; not the paper's state)", "iso.e", 0.20, 1),
    ("coordination `z`, rattlers counted", "after bonding and re-settling (`iso`)", "iso.z", 4.2, 1),
    ("coordination `z`, rattlers removed", "after bonding and re-settling (`iso`)", "iso.z_no_rattlers", 4.2, 1),
    ("peak `q / sigma0`", "loading", "peak.q_over_s0", None, 1),
    ("axial strain at the peak (%)", "loading", "peak.eps11", 0.8, 100),
    ("onset of the residual state (%)", "loading", "residual.onset_eps11", 4.0, 100),
    ("residual `q / sigma0`", "loading", "residual.q_over_s0", None, 1),
    ("void ratio `e`", "`eps11` = 8 %", "final.e", 0.23, 1),
    ("coordination `z`, rattlers counted", "`eps11` = 8 %", "final.z", 3.5, 1),
    ("coordination `z`, rattlers removed", "`eps11` = 8 %", "final.z_no_rattlers", 3.5, 1),
    ("volumetric strain, true area change `1 - A/A0` (%)", "`eps11` = 8 % (dilation < 0)", "final.epsv_area", None, 100),
    ("volumetric strain `eps11 + eps22` (%)", "`eps11` = 8 %", "final.epsv", None, 100),
    ("principal band's angle to the horizontal (deg)", "local strain at 8 %", "bands.angle_to_horizontal_deg", 40, 1),
    ("principal band's angle to the vertical, the loading axis (deg)", "local strain at 8 %",
     "bands.angle_to_vertical_deg", None, 1),
    ("bands in the principal family", "local strain at 8 %", "bands.count", 2, 1),
    ("band width (`<d>`)", "local strain at 8 %", "bands.width_d", None, 1),
]


def fmt(x, scale=1):
    return "-" if x is None or not math.isfinite(x) else f"{scale * x:.3g}"


def table(path):
    runs = [r for r in csv.DictReader(open(path)) if r.get("status") == "done"]
    out = ["| quantity | state | paper | ensemble mean | 95 % interval of the mean | 95 % interval of one run "
           "| min - max | paper inside one run's interval |", "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for label, state, col, paper, scale in ROWS:
        s = stats.mean_interval(float(r[col]) for r in runs if r.get(col) not in (None, "", "nan"))
        if s is None or s.n < 2:
            out.append(f"| {label} | {state} | {fmt(paper)} | (fewer than 2 runs) | | | | |")
            continue
        m, ci, pi = s.mean, s.half, s.one
        met = "-" if paper is None else ("yes" if abs(paper / scale - m) <= pi else "no")
        out.append(f"| {label} | {state} | {fmt(paper)} | {fmt(m, scale)} | [{fmt(m - ci, scale)}, {fmt(m + ci, scale)}] "
                   f"| [{fmt(m - pi, scale)}, {fmt(m + pi, scale)}] | {fmt(s.min, scale)} - {fmt(s.max, scale)} | {met} |")
    out.append("")
    out.append(f"N = {len(runs)} runs ({', '.join(r['run'] for r in runs)}).")
    return "\n".join(out)


if __name__ == "__main__":
    if len(sys.argv) != 2:
        print(__doc__, file=sys.stderr)
        sys.exit(2)
    print(table(sys.argv[1]))
