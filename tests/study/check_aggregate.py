#!/usr/bin/python3
"""Checks a study's aggregate against its runs, recomputed here from each run's
summary.json: study.csv holds every run and its values; summary.csv's N, mean, standard
deviation, min, max and Student-t 95 % interval match. Usage: check_aggregate.py STUDY_DIR N"""
import csv
import json
import math
import os
import statistics
import sys

folder, n = sys.argv[1], int(sys.argv[2])
T975 = {1: 12.706204736, 2: 4.302652730, 3: 3.182446305, 4: 2.776445105, 5: 2.570581836,
        6: 2.446911851, 7: 2.364624252}  # Student t quantiles, tables

runs = list(csv.DictReader(open(os.path.join(folder, "study.csv"))))
assert len(runs) == n, f"study.csv has {len(runs)} runs, expected {n}"
summ = {r["quantity"]: r for r in csv.DictReader(open(os.path.join(folder, "summary.csv")))}
checked = 0
for q in ("peak.q_over_s0", "final.e", "iso.z_no_rattlers", "stages.compress.end.e", "final.n_broken"):
    vals = []
    for r in runs:
        d = json.load(open(os.path.join(folder, "runs", r["run"], "summary.json")))
        for part in q.split("."):
            d = d[part]
        vals.append(float(d))
        assert math.isclose(float(r[q]), d, rel_tol=1e-12), (r["run"], q, r[q], d)
    s = summ[q]
    mean, sd = statistics.fmean(vals), statistics.stdev(vals)
    half = T975[n - 1] * sd / math.sqrt(n)
    for key, want in (("n", n), ("mean", mean), ("std", sd), ("min", min(vals)), ("max", max(vals)),
                      ("ci95_lo", mean - half), ("ci95_hi", mean + half)):
        assert math.isclose(float(s[key]), want, rel_tol=1e-8, abs_tol=1e-12), (q, key, s[key], want)
    checked += 1
print(f"aggregate of {n} runs matches their summaries ({checked} quantities)")
