#!/usr/bin/env python3
"""Figures of a dem-biaxial run folder (matplotlib): stress-strain curve with the
snapshot points (paper fig. 6 left), force-chain maps of every snapshot (fig. 7) and
the particle diameter histogram (fig. 5 left). Usage: figures.py RUN_DIR [--pdf]

Axis 1 (axial, the loading direction) is drawn vertical, axis 2 horizontal (SPEC.md).
"""
import csv
import os
import sys

import matplotlib
matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.collections import LineCollection  # noqa: E402


def read_timeseries(path):
    with open(path) as f:
        lines = [l for l in f if not l.startswith("#")]
    rows = list(csv.DictReader(lines))
    return rows


def read_csv(path):
    data = np.genfromtxt(path, delimiter=",", names=True)
    return np.atleast_1d(data)


def read_meta(path):
    meta = {}
    with open(path) as f:
        for line in f:
            if "=" in line:
                k, v = line.split("=", 1)
                meta[k.strip()] = v.strip()
    return meta


def matrix(text):
    vals = [float(x) for x in text.strip("[] ").split(",")]
    return np.array([[vals[0], vals[1]], [vals[2], vals[3]]])


def save(fig, out, name, pdf):
    fig.savefig(os.path.join(out, name + ".png"), dpi=130, bbox_inches="tight")
    if pdf:
        fig.savefig(os.path.join(out, name + ".pdf"), bbox_inches="tight")
    plt.close(fig)


def stress_strain(run, out, snaps, pdf):
    rows = [r for r in read_timeseries(os.path.join(run, "timeseries.csv")) if r["stage"] == "biaxial"]
    if not rows:
        return
    e11 = np.array([float(r["eps11"]) for r in rows]) * 100
    q = np.array([float(r["q_over_s0"]) for r in rows])
    ev = np.array([float(r["epsv"]) for r in rows]) * 100
    fig, ax = plt.subplots(figsize=(5.5, 4))
    ax.plot(e11, q, "k-", label=r"$q/\sigma_0$")
    for label, e in snaps:
        qi = np.interp(e * 100, e11, q)
        ax.plot(e * 100, qi, "o", color="tab:red", ms=5)
        ax.annotate(label, (e * 100, qi), textcoords="offset points", xytext=(3, 5), fontsize=8)
    ax.set_xlabel(r"$\varepsilon_{11}$ (%)")
    ax.set_ylabel(r"$(\sigma_{11}-\sigma_{22})/\sigma_0$")
    ax2 = ax.twinx()
    ax2.plot(e11, ev, "b--", label=r"$\varepsilon_v$")
    ax2.set_ylabel(r"$\varepsilon_v$ (%) (contraction > 0)", color="b")
    fig.legend(loc="lower right", bbox_to_anchor=(0.85, 0.15))
    save(fig, out, "stress_strain", pdf)


def force_chains(state_dir, out, name, pdf):
    meta = read_meta(os.path.join(state_dir, "meta.toml"))
    h = matrix(meta["h"])
    c = read_csv(os.path.join(state_dir, "contacts.csv"))
    if c.size == 0:
        return
    # Draw axis 1 vertical: plot (x2, x1). Contacts across the boundary appear on both sides.
    xi = np.stack([c["xi"], c["yi"]], axis=1)
    l = np.stack([c["lx"], c["ly"]], axis=1)
    segs = []
    for shift in (np.zeros(2),):
        a = xi + shift
        b = a + l
        segs.append(np.stack([a, b], axis=1))
    seg = np.concatenate(segs)
    # wrapped copies for contacts leaving the cell
    hinv = np.linalg.inv(h)
    end_s = (hinv @ (xi + l).T).T
    off = np.floor(end_s)
    cross = np.any(off != 0, axis=1)
    back = (h @ off[cross].T).T
    seg2 = np.stack([xi[cross] + l[cross] - back - l[cross], xi[cross] + l[cross] - back], axis=1)
    fel = np.concatenate([c["fel"], c["fel"][cross]])
    coh = np.concatenate([c["cohesive"], c["cohesive"][cross]]) > 0
    seg = np.concatenate([seg, seg2])[:, :, ::-1]  # (x2, x1)
    width = 2.0 * fel / max(fel.mean(), 1e-12) * (3000.0 / max(len(fel), 1)) ** 0.5 * 0.3
    colors = np.where(coh[:, None], np.array([[0.55, 0.55, 0.55, 1]]), np.array([[1.0, 0.5, 0.0, 1]]))
    fig, ax = plt.subplots(figsize=(6, 6 * h[0, 0] / h[1, 1]))
    ax.add_collection(LineCollection(seg, linewidths=width, colors=colors))
    corners = np.array([[0, 0], [1, 0], [1, 1], [0, 1], [0, 0]]) @ h.T
    ax.plot(corners[:, 1], corners[:, 0], "k-", lw=0.5)
    ax.set_aspect("equal")
    ax.set_xlim(corners[:, 1].min(), corners[:, 1].max())
    ax.set_ylim(corners[:, 0].min(), corners[:, 0].max())
    ax.set_xlabel("$x_2$")
    ax.set_ylabel("$x_1$ (axial)")
    ax.set_title(f"{name}: grey cohesive, orange cohesion lost; width ~ $f_{{el}}$", fontsize=9)
    save(fig, out, "force_chains_" + name, pdf)


def diameters(state_dir, out, pdf):
    p = read_csv(os.path.join(state_dir, "particles.csv"))
    fig, ax = plt.subplots(figsize=(4.5, 3.5))
    ax.hist(2 * p["r"], bins=30, color="0.5", edgecolor="k")
    ax.set_xlabel("diameter $d/\\langle d \\rangle$")
    ax.set_ylabel("count")
    save(fig, out, "diameters", pdf)


def main():
    if len(sys.argv) < 2:
        print(__doc__)
        return 2
    run = sys.argv[1]
    pdf = "--pdf" in sys.argv
    out = os.path.join(run, "figures")
    os.makedirs(out, exist_ok=True)
    state = os.path.join(run, "state")
    labels = sorted(d for d in os.listdir(state) if not d.startswith(".")) if os.path.isdir(state) else []
    snaps = []
    for lab in labels:
        meta = read_meta(os.path.join(state, lab, "meta.toml"))
        if lab != "iso" and meta.get("stage", "").strip('"') == "biaxial":
            h, href = matrix(meta["h"]), matrix(meta["h_ref"])
            snaps.append((lab, 1 - h[0, 0] / href[0, 0]))
    stress_strain(run, out, snaps, pdf)
    for lab in labels:
        force_chains(os.path.join(state, lab), out, lab, pdf)
    if "iso" in labels:
        diameters(os.path.join(state, "iso"), out, pdf)
    print(f"figures written to {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
