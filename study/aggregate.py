"""The aggregate of a study's finished runs (docs/study.md):

- study.csv: one row per run: its name, swept values, status, every number of its
  summary.json (dotted names, the scene echo left out) and of its analysis/states.csv
  (`states.LABEL.COLUMN`);
- summary.csv: per group (the group_by keys' values) and quantity: N, mean, standard
  deviation, the 95 % confidence interval of the mean (Student t), min and max;
- summary.md: the same for the study's chosen quantities, the frequencies of non-numeric
  fields (the band direction (p, q)), the failed runs;
- curves_Y_vs_X.png: every run's curve of a stage and the group's mean.
"""
import csv
import json
import math
import os
from collections import Counter, OrderedDict

import numpy as np

import stats  # study/stats.py

SKIP = ("scene.", "analysis.")  # the echoed scene and the analysis settings: not results


def flatten(d, prefix=""):
    out = OrderedDict()
    for k, v in d.items():
        key = prefix + k
        if isinstance(v, dict):
            out.update(flatten(v, key + "."))
        else:
            out[key] = v
    return out


def read_states(path):
    """analysis/states.csv as {states.LABEL.COLUMN: number}."""
    out = OrderedDict()
    if not os.path.isfile(path):
        return out
    with open(path) as f:
        rows = list(csv.DictReader(line for line in f if not line.startswith("#")))
    for r in rows:
        for c, v in r.items():
            if c in ("label", "index"):
                continue
            try:
                out[f"states.{r['label']}.{c}"] = float(v)
            except (TypeError, ValueError):
                pass
    return out


def run_record(folder, name, values):
    rec = OrderedDict(run=name)
    for k, v in values.items():
        rec[k] = v if not isinstance(v, (dict, list)) else json.dumps(v)
    path = os.path.join(folder, "runs", name, "summary.json")
    if not os.path.isfile(path):
        rec["status"] = "failed"
        return rec, {}
    rec["status"] = "done"
    with open(path) as f:
        summary = flatten(json.load(f))
    other = {}
    for k, v in summary.items():
        if k.startswith(SKIP):
            continue
        if isinstance(v, bool) or not isinstance(v, (int, float)):
            other[k] = v
            if k == "bands.direction" and isinstance(v, list):
                other[k] = f"({v[0]}, {v[1]})"
            continue
        rec[k] = v
    rec.update(read_states(os.path.join(folder, "runs", name, "analysis", "states.csv")))
    return rec, other


def statistics(x):
    s = stats.mean_interval(x)
    if s is None:
        return None
    return dict(n=s.n, mean=s.mean, std=s.sd, ci95_lo=s.mean - s.half, ci95_hi=s.mean + s.half, min=s.min, max=s.max)


def group_key(rec, group_by):
    return tuple(rec.get(k) for k in group_by)


def group_label(group_by, key):
    return ", ".join(f"{k} = {v}" for k, v in zip(group_by, key)) or "all runs"


def write_csv(path, rows, columns):
    tmp = path + ".tmp"
    with open(tmp, "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=columns, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({c: ("" if r.get(c) is None else r.get(c)) for c in columns})
    os.replace(tmp, path)


def fmt(x):
    return "" if x is None or (isinstance(x, float) and not math.isfinite(x)) else f"{x:.4g}"


def aggregate(folder, runs, group_by, quantities, frequencies, curves, title):
    """runs: [(name, {key: value})]. Writes the files above into `folder`; returns the
    names of the failed runs."""
    records, others = [], []
    for name, values in runs:
        rec, other = run_record(folder, name, values)
        records.append(rec)
        others.append(other)
    columns = list(OrderedDict((k, 0) for r in records for k in r))
    write_csv(os.path.join(folder, "study.csv"), records, columns)

    done = [(r, o) for r, o in zip(records, others) if r["status"] == "done"]
    groups = OrderedDict()
    for r, o in done:
        groups.setdefault(group_key(r, group_by), []).append((r, o))
    numeric = [c for c in columns if c not in ("run", "status") and c not in runs[0][1]]
    srows = []
    for key, members in groups.items():
        for q in numeric:
            s = statistics([r.get(q) for r, _ in members if isinstance(r.get(q), (int, float))])
            if s:
                srows.append(OrderedDict(list(zip(group_by, key)) + [("quantity", q)] + list(s.items())))
    write_csv(os.path.join(folder, "summary.csv"), srows,
              list(group_by) + ["quantity", "n", "mean", "std", "ci95_lo", "ci95_hi", "min", "max"])

    failed = [r["run"] for r in records if r["status"] != "done"]
    md = [f"# Study {title}", "",
          f"{len(done)} of {len(records)} runs finished; every quantity of every run: `study.csv`; "
          "statistics of every quantity: `summary.csv` (95 % interval of the mean: Student t).", ""]
    for key, members in groups.items():
        md += [f"## {group_label(group_by, key)} ({len(members)} runs)", "",
               "| quantity | N | mean | std | 95 % interval of the mean | min | max |",
               "| --- | --- | --- | --- | --- | --- | --- |"]
        for q in quantities:
            s = statistics([r.get(q) for r, _ in members if isinstance(r.get(q), (int, float))])
            if s:
                md.append(f"| `{q}` | {s['n']} | {fmt(s['mean'])} | {fmt(s['std'])} | "
                          f"[{fmt(s['ci95_lo'])}, {fmt(s['ci95_hi'])}] | {fmt(s['min'])} | {fmt(s['max'])} |")
        for fq in frequencies:
            counts = Counter(o.get(fq) for _, o in members if o.get(fq) is not None)
            if counts:
                md += ["", f"`{fq}`: " + ", ".join(f"{v}: {n} of {len(members)}" for v, n in counts.most_common())]
        md.append("")
    if failed:
        md += ["## Failed runs", ""] + [f"- `{n}`: log in `logs/{n}.log`" for n in failed] + [""]
    for c in curves:
        png = plot_curves(folder, groups, group_by, c)
        if png:
            md += [f"![]({os.path.basename(png)})", ""]
    with open(os.path.join(folder, "summary.md.tmp"), "w") as f:
        f.write("\n".join(md))
    os.replace(os.path.join(folder, "summary.md.tmp"), os.path.join(folder, "summary.md"))
    return failed


def read_curve(folder, run, x, y, stage):
    path = os.path.join(folder, "runs", run, "timeseries.csv")
    if not os.path.isfile(path):
        return None
    with open(path) as f:
        rows = list(csv.DictReader(f))
    if stage is None and rows:
        stage = rows[-1]["stage"]
    pts = [(float(r[x]), float(r[y])) for r in rows if r["stage"] == stage and x in r and y in r]
    if len(pts) < 2:
        return None
    a = np.array(pts)
    return a[np.argsort(a[:, 0], kind="stable")]


def plot_curves(folder, groups, group_by, spec):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    x, y, stage = spec["x"], spec["y"], spec.get("stage")
    fig, ax = plt.subplots(figsize=(6, 4))
    drawn = False
    for i, (key, members) in enumerate(groups.items()):
        colour = f"C{i % 10}"
        cs = [c for c in (read_curve(folder, r["run"], x, y, stage) for r, _ in members) if c is not None]
        for c in cs:
            ax.plot(c[:, 0], c[:, 1], color=colour, lw=0.6, alpha=0.45)
        if not cs:
            continue
        lo, hi = max(c[0, 0] for c in cs), min(c[-1, 0] for c in cs)
        if hi > lo:
            grid = np.linspace(lo, hi, 400)
            mean = np.mean([np.interp(grid, c[:, 0], c[:, 1]) for c in cs], axis=0)
            ax.plot(grid, mean, color=colour, lw=2, label=f"{group_label(group_by, key)}: mean of {len(cs)}")
        drawn = True
    if not drawn:
        plt.close(fig)
        return None
    ax.set_xlabel(x + (f" ({stage} stage)" if stage else ""))
    ax.set_ylabel(y)
    ax.legend(fontsize=7)
    fig.tight_layout()
    png = os.path.join(folder, f"curves_{y}_vs_{x}.png")
    fig.savefig(png, dpi=120)
    plt.close(fig)
    return png
