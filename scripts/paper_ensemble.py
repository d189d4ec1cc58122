#!/usr/bin/python3
"""Collects the paper's studies into docs/paper-ensemble/ (what docs/paper-comparison.md
reads): the ensemble (scenes/studies/paper_ensemble.toml), the damping and re-settling
variants (paper_localisation.toml) and the friction sweep of the isotropic compression
(isotropic_friction.toml), each from its study folder under results/studies/.

Copies each study's aggregate (study.csv, summary.csv, summary.md, curves) and each run's
summary.json, timeseries.csv and analysis/states.csv; the paper's figures of one ensemble
run (FIGURE_RUN, drawn beforehand by scripts/figures.py), reduced in size; draws the
friction sweep's (e, z) pairs; writes tables.md (the paper table, the band directions, the
localisation of broken bonds, the friction sweep).

Usage: scripts/paper_ensemble.py [RESULTS_DIR (default results/studies)]
"""
import csv
import json
import math
import os
import shutil
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "study"))
import paper_table  # noqa: E402
import stats  # noqa: E402  (study/stats.py, shared with paper_table and study/aggregate.py)

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
DOCS = os.path.join(ROOT, "docs", "paper-ensemble")
STUDIES = ["paper_ensemble", "paper_localisation", "isotropic_friction"]
STRAINS = ["03.00", "04.00", "06.00", "08.00"]
FIGURE_RUN = "seed1"
FIGURES = ["fig3_sample_generation", "fig5_sizes_fabric", "fig6_stress_strain", "fig6_strain_map",
           "fig7_force_chains", "fig8_band_zoom", "fig9_fluctuation"]


def rows(folder):
    return [r for r in csv.DictReader(open(os.path.join(folder, "study.csv"))) if r["status"] == "done"]


def num(r, k):
    try:
        v = float(r[k])
        return v if math.isfinite(v) else None
    except (KeyError, TypeError, ValueError):
        return None


def mean_sd(x):
    s = stats.mean_interval(x)
    if s is None:
        return "-"
    return f"{s.mean:.3g} +- {s.sd:.2g}" if s.n > 1 else f"{s.mean:.3g}"


def copy_study(src, dst):
    os.makedirs(dst, exist_ok=True)
    for f in os.listdir(src):
        if f.endswith((".csv", ".md", ".png")):
            shutil.copy2(os.path.join(src, f), dst)
    for run in sorted(os.listdir(os.path.join(src, "runs"))):
        r = os.path.join(src, "runs", run)
        if not os.path.isfile(os.path.join(r, "summary.json")):
            continue
        d = os.path.join(dst, "runs", run)
        os.makedirs(d, exist_ok=True)
        for f in ("summary.json", "timeseries.csv", "analysis/states.csv"):
            if os.path.isfile(os.path.join(r, f)):
                shutil.copy2(os.path.join(r, f), os.path.join(d, os.path.basename(f)))


def copy_figures(run, dst, width=1400, colours=96):
    """The paper's figures of one run, at most `width` pixels wide, in a palette: line art
    that stays legible at a tenth of the bytes."""
    from PIL import Image
    os.makedirs(dst, exist_ok=True)
    for name in FIGURES:
        src = os.path.join(run, "figures", name + ".png")
        if not os.path.isfile(src):
            sys.exit(f"{src}: missing (draw it first: scripts/figures.py {run} --no-analyze)")
        im = Image.open(src).convert("RGB")
        if im.width > width:
            im = im.resize((width, round(im.height * width / im.width)), Image.LANCZOS)
        im.quantize(colours).save(os.path.join(dst, name + ".png"), optimize=True)


def band_table(folder):
    out = ["| run | direction (p, q) | angle to the horizontal | to the vertical | admissible angle | contrast "
           "| runner-up (contrast) | contrast of the diagonals (1, 1) / (1, -1) | bands | width (`<d>`) |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in sorted(rows(folder), key=lambda r: r["run"]):
        s = json.load(open(os.path.join(folder, "runs", r["run"], "summary.json")))["bands"]
        dc = s["direction_contrast"]
        others = sorted(((v, k) for k, v in dc.items() if k != f"p{s['direction'][0]}_q{s['direction'][1]}"), reverse=True)
        second = f"({others[0][1][1:].replace('_q', ', ')}) {others[0][0]:.3f}" if others else "-"
        out.append(f"| {r['run']} | ({s['direction'][0]}, {s['direction'][1]}) | {s['angle_to_horizontal_deg']:.1f} "
                   f"| {s['angle_to_vertical_deg']:.1f} | {s['admissible_angle_deg']:.1f} | {s['contrast']:.3f} "
                   f"| {second} | {dc.get('p1_q1', float('nan')):.3f} / {dc.get('p1_q-1', float('nan')):.3f} "
                   f"| {s['count']} | {s['width_d']:.1f} |")
    return "\n".join(out)


def localisation_table(groups):
    """groups: [(label, [study.csv rows])]: the share of broken bonds inside the bands
    against the bands' share of the area, at each strain."""
    out = ["| variant | runs | " + " | ".join(f"{s[:1] if s[0] != '0' else s[1]} %: broken inside / band area"
                                              for s in STRAINS) + " |",
           "| --- | --- | " + " | ".join("---" for _ in STRAINS) + " |"]
    for label, rs in groups:
        cells = []
        for s in STRAINS:
            f = [num(r, f"states.eps{s}.broken_fraction_inside") for r in rs]
            a = [num(r, f"states.eps{s}.band_area_fraction") for r in rs]
            cells.append(f"{mean_sd(f)} / {mean_sd(a)}")
        out.append(f"| {label} | {len(rs)} | " + " | ".join(cells) + " |")
    return "\n".join(out)


def friction(folder):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    rs = rows(folder)
    mus = sorted({float(r["stage.compress.mu"]) for r in rs})
    out = ["| mu during compression | runs | e | z (rattlers counted) | z (rattlers removed) "
           "| end of the compression (t*; 5020: the time limit, the equilibrium test not passed) |",
           "| --- | --- | --- | --- | --- | --- |"]
    fig, ax = plt.subplots(figsize=(5, 4))
    for k, mu in enumerate(mus):
        g = [r for r in rs if float(r["stage.compress.mu"]) == mu]
        e = [num(r, "compressed.e") for r in g]
        out.append(f"| {mu:g} | {len(g)} | {mean_sd(e)} | {mean_sd([num(r, 'compressed.z') for r in g])} "
                   f"| {mean_sd([num(r, 'compressed.z_no_rattlers') for r in g])} "
                   f"| {mean_sd([num(r, 'compressed.time') for r in g])} |")
        ax.plot(e, [num(r, "compressed.z") for r in g], "o", color=f"C{k}", label=f"mu = {mu:g}, z")
        ax.plot(e, [num(r, "compressed.z_no_rattlers") for r in g], "^", color=f"C{k}", mfc="none",
                label=f"mu = {mu:g}, z without rattlers")
    ax.plot([0.20], [4.2], "k*", ms=12, label="paper: e = 0.20, z = 4.2")
    ax.set_xlabel("void ratio e at sigma0")
    ax.set_ylabel("coordination z")
    ax.legend(fontsize=6)
    ax.set_title("isotropic compression of 2,500 disks, friction during compression", fontsize=8)
    fig.tight_layout()
    fig.savefig(os.path.join(DOCS, "isotropic_friction.png"), dpi=120)
    plt.close(fig)
    return "\n".join(out)


def main():
    res = sys.argv[1] if len(sys.argv) > 1 else os.path.join(ROOT, "results", "studies")
    os.makedirs(DOCS, exist_ok=True)
    md = ["# Tables of the paper's studies", "",
          "Written by `scripts/paper_ensemble.py` from the study folders; read by `docs/paper-comparison.md`.", ""]
    ens = os.path.join(res, "paper_ensemble")
    copy_study(ens, os.path.join(DOCS, "ensemble"))
    copy_figures(os.path.join(ens, "runs", FIGURE_RUN), os.path.join(DOCS, "figures"))
    md += ["## The paper against the ensemble", "", paper_table.table(os.path.join(ens, "study.csv")), "",
           "## Band directions per seed (local strain at 8 %)", "", band_table(ens), ""]
    groups = [("zeta 0.1, re-settled (the ensemble)", rows(ens))]
    loc = os.path.join(res, "paper_localisation")
    if os.path.isfile(os.path.join(loc, "study.csv")):
        copy_study(loc, os.path.join(DOCS, "localisation"))
        lr = rows(loc)
        groups += [("zeta 0.02, re-settled", [r for r in lr if r["label"] == "zeta0.02"]),
                   ("zeta 0.1, no re-settling", [r for r in lr if r["label"] == "no_resettle"])]
        md += ["## Band directions, damping and re-settling variants", "", band_table(loc), ""]
    md += ["## Broken bonds inside the bands (mean +- sd over the runs)", "", localisation_table(groups), ""]
    fr = os.path.join(res, "isotropic_friction")
    if os.path.isfile(os.path.join(fr, "study.csv")):
        copy_study(fr, os.path.join(DOCS, "isotropic-friction"))
        md += ["## Friction during the isotropic compression (2,500 disks, mean +- sd over seeds)", "", friction(fr),
               "", "![](isotropic_friction.png)", ""]
    with open(os.path.join(DOCS, "tables.md"), "w") as f:
        f.write("\n".join(md))
    print(f"wrote {DOCS}")


if __name__ == "__main__":
    main()
