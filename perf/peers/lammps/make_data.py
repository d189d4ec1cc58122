#!/usr/bin/python3
"""Converts a dem2d state (particles.csv + meta.toml + contacts.csv) tiled k x k into a
LAMMPS data file (atom_style sphere) and an include file with the run parameters.

The tiling is the one of perf/tiled_state.cpp: particle i of tile (tx, ty) sits at the
reduced position (s_i + (tx, ty)) / k of the cell k h, i.e. at the real position
x_i + h (tx, ty). Velocities start at zero (the benchmark builds fresh particles too).

Usage: make_data.py STATE_DIR OUT_DIR [k]
Writes OUT_DIR/system.data and OUT_DIR/params.lmp; prints a one-line JSON summary.
"""
import json
import math
import sys

import numpy as np

KN, KT, MU, ZETA, SKIN = 1000.0, 1000.0, 0.5, 0.1, 0.1  # perf/tiled_state.cpp


def read_h(meta):
    for line in open(meta):
        key, _, val = line.partition("=")
        if key.strip() == "h":
            return [float(v) for v in val.strip().strip("[]").split(",")]
    raise SystemExit(f"no h in {meta}")


def main():
    state, out = sys.argv[1], sys.argv[2]
    k = int(sys.argv[3]) if len(sys.argv) > 3 else 3
    hxx, hxy, hyx, hyy = read_h(f"{state}/meta.toml")
    if hxy != 0 or hyx != 0:
        raise SystemExit("cell is not diagonal; this converter writes an orthogonal LAMMPS box")
    p = np.genfromtxt(f"{state}/particles.csv", delimiter=",", names=True)
    gid, r = p["gid"].astype(int), p["r"]
    s = np.stack([p["sx"], p["sy"]], axis=1) % 1.0  # reduced positions, wrapped
    n0 = len(r)
    m = math.pi * r**2  # 2D disks, density 1 per area

    # Damping: ours is gamma = 2 zeta sqrt(kn m_eff) per pair; LAMMPS's normal damping
    # force is m_eff * gamma_n * v_n with one gamma_n, so gamma_n = 2 zeta sqrt(kn / m_eff)
    # holds for one m_eff only. We match the mean m_eff over the contacts of the state.
    c = np.genfromtxt(f"{state}/contacts.csv", delimiter=",", names=True)
    mass_of = dict(zip(gid, m))
    mi = np.array([mass_of[int(i)] for i in c["i"]])
    mj = np.array([mass_of[int(j)] for j in c["j"]])
    meff = mi * mj / (mi + mj)
    meff_mean = float(meff.mean())
    gamman = 2 * ZETA * math.sqrt(KN / meff_mean)
    ratio = np.sqrt(meff_mean / meff)  # LAMMPS damping / ours, per contact
    dt = 0.1 * math.pi * math.sqrt(m.min() / 2 / KN)  # Simulation::contact_time()

    Lx, Ly = k * hxx, k * hyy
    lines = [f"dem2d state {state} tiled {k}x{k}", "",
             f"{n0 * k * k} atoms", "1 atom types", "",
             f"0 {Lx:.17g} xlo xhi", f"0 {Ly:.17g} ylo yhi", "-0.5 0.5 zlo zhi", "",
             "Atoms # sphere", ""]
    aid = 0
    for ty in range(k):
        for tx in range(k):
            x = (s[:, 0] + tx) * hxx
            y = (s[:, 1] + ty) * hyy
            for i in range(n0):
                aid += 1
                # atom-ID atom-type diameter density x y z; the density is overwritten
                # by `set ... density/disc 1` in the input (mass = pi r^2).
                lines.append(f"{aid} 1 {2 * r[i]:.17g} 1 {x[i]:.17g} {y[i]:.17g} 0")
    with open(f"{out}/system.data", "w") as f:
        f.write("\n".join(lines) + "\n")
    with open(f"{out}/params.lmp", "w") as f:
        f.write(f"variable kn equal {KN}\nvariable kt equal {KT}\nvariable xmu equal {MU}\n"
                f"variable gamman equal {gamman:.17g}\nvariable dt equal {dt:.17g}\n"
                f"variable skin equal {SKIN}\nvariable mass_total_expected equal {float(m.sum()) * k * k:.17g}\n")
    print(json.dumps({"n": n0 * k * k, "box": [Lx, Ly], "dt": dt, "gamman": gamman,
                      "meff_mean": meff_mean, "meff_min": float(meff.min()), "meff_max": float(meff.max()),
                      "damping_ratio_lammps_over_ours": [float(ratio.min()), float(ratio.max())],
                      "mass_total": float(m.sum()) * k * k, "contacts_in_state": int(len(meff)) * k * k}))


if __name__ == "__main__":
    main()
