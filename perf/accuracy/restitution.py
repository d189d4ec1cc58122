#!/usr/bin/python3
"""Restitution against the time step: head-on impacts of two equal disks through the app.

For each integrator, damping ratio zeta and dt_fraction, one `dem-biaxial` run of a state
of NPHASE isolated pairs of equal disks (radius 0.5, density 1: mean diameter 1) in a
periodic cell 20 <d> wide, each pair approaching head-on along x at relative speed 1
(kn = kappa sigma0 = 1000, frictionless, rotation off). The pairs differ only in their
initial gap, 0.05 <d> + (k / NPHASE) times one step's travel (k = 0 .. NPHASE-1), so the
contact's start (and hence its end) falls at NPHASE phases within a step: the error of a
discrete contact jumps with that phase, and one pair alone can hide the worst case. The
pairs are 3 <d> apart in y (more than the neighbour cutoff), so each one is an
independent two-disk impact (the script checks that a pair alone gives the same bits).
NPHASE = 64 is enough: PHASE_CHECK reruns the f_max scan of a few (scheme, zeta) at 16 and
256 phases (16 overestimates f_max by up to 15 %; 256 gives the 64-phase values).

The restitution of pair k is e = (vx_j - vx_i after) / (vx_i - vx_j before), read from
the stage's end state (`state/after/particles.csv`, real velocities), after every contact
has opened. The reference is the linear spring-dashpot's
    e = exp(-pi zeta / sqrt(1 - zeta^2)),
exact for the law as coded (kernels/contact_law.hpp: f_n = kn delta + 2 zeta sqrt(kn
m_eff) d delta/dt while delta >= 0, the total force *not* clipped at zero,
docs/physics.md), since the contact then ends exactly when the overlap
returns to zero, half a damped period after it began. The convergence table (dt_fraction
0.01, 0.001, 0.0001) shows the app's e going to it.

Two parts:
  grid  the tables: worst |e / e_ref - 1| and the signed range over the phases, for
        SCHEMES x ZETAS x FRACTIONS;
  scan  f_max(scheme, zeta): the largest dt_fraction such that every scanned dt_fraction
        up to it keeps the worst error within TOL (a geometric scan from SCAN_LO in steps
        of SCAN_RATIO, 2 %, up to the first failure). The scan is dense because the error
        at a fixed phase is not monotonic in dt: the contact lasts D / dt steps, and the
        errors made where it starts and where it ends add or cancel with the fractional
        part of D / dt, which cycles once whenever dt changes by dt / (D / dt); requiring
        every point below f_max to pass takes the envelope.
  rule  the warning rule's table n_min(zeta) = 1 / f_max (SCAN_ZETAS, f_max made
        non-increasing in zeta), checked at VALIDATE_ZETAS between its rows; n_min carries
        the margin (per scheme, rounded up to 5 %) that covers the largest shortfall there.
Runs are cached in WORK/results.json (keyed by scheme, zeta, dt_fraction, phases), so a
second call only reports; the run folders are deleted after they are read. From scratch:
about 16,000 runs (0.05 to 0.3 s each), some 13 minutes on the 2 shared cores here.

Usage:  /usr/bin/python3 perf/accuracy/restitution.py [--app PATH] [--work DIR]
            [--phases N] [--doc docs/accuracy.md | --no-doc]
The section "Restitution against the time step" of docs/accuracy.md is written between
the markers below (appended at the end of the file when they are absent); the rest of
the page is left as it is.
"""
import argparse
import datetime
import json
import math
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
SCHEMES = ("gear", "verlet")
ZETAS = (0.0, 0.05, 0.1, 0.2, 0.3, 0.5, 0.7)
FRACTIONS = (0.01, 0.02, 0.03, 0.05, 0.07, 0.1, 0.15)
SCAN_ZETAS = (0.0, 0.025, 0.05, 0.075, 0.1, 0.125, 0.15, 0.175, 0.2, 0.225, 0.25, 0.275, 0.3, 0.35, 0.4,
              0.45, 0.5, 0.55, 0.6, 0.65, 0.7, 0.75, 0.8, 0.85, 0.9)   # the rule's table
VALIDATE_ZETAS = (0.0125, 0.0375, 0.0625, 0.1125, 0.1625, 0.2375, 0.2875, 0.325, 0.425, 0.525, 0.575,
                  0.625, 0.725, 0.825)   # between its rows
SCAN_LO, SCAN_HI, SCAN_RATIO, SCAN_FLOOR = 0.0005, 0.3, 1.02, 0.0001
CONV_FRACTIONS = (0.01, 0.001, 0.0001)
TOL = 0.02
DEFAULT_FRACTION = 0.1
PHASE_CHECK = (("gear", 0.05), ("gear", 0.15), ("gear", 0.4), ("verlet", 0.1))
PHASE_COUNTS = (16, 256)
NPHASE = 64
L = 20.0          # cell width along the impacts
PITCH = 3.0       # distance between pairs (neighbour cutoff: d_max + skin = 1.1)
GAP0 = 0.05       # smallest initial gap, <d>
V = 1.0           # relative approach speed, <d> / t*
RADIUS = 0.5
KN = 1000.0       # kappa sigma0, kappa = 1000 (the default)
M_EFF = math.pi * RADIUS ** 2 / 2   # half a disk's mass (density 1)
TC = math.pi * math.sqrt(M_EFF / KN)  # the app's contact time: dt = dt_fraction * TC
BEGIN = "<!-- perf/accuracy/restitution.py: begin (written by the script; do not edit) -->"
END = "<!-- perf/accuracy/restitution.py: end -->"
PARTICLE_HEADER = ("gid,r,x,y,vx,vy,theta,omega,dux,duy,sx,sy,imx,imy,s0x,s0y,sdx,sdy,sddx,sddy,"
                   "s3x,s3y,alpha,alpha3")
CONTACT_HEADER = "i,j,xi,yi,lx,ly,fel,fn,ft,cohesive"


def e_ref(zeta):
    """Restitution of the linear spring-dashpot (damper not clipped; contact while delta >= 0)."""
    return math.exp(-math.pi * zeta / math.sqrt(1 - zeta * zeta))


def fmt_g(x):
    return repr(float(x))


def write_state(folder, fraction, nphase):
    """NPHASE pairs; pair k's gap is GAP0 + k/nphase of one step's relative travel."""
    folder.mkdir(parents=True, exist_ok=True)
    dt = fraction * TC
    H = PITCH * nphase
    rows = []
    for k in range(nphase):
        gap = GAP0 + V * dt * k / nphase
        y = PITCH * (k + 0.5)
        for g, x, vx in ((2 * k, L / 2 - RADIUS - gap / 2, V / 2), (2 * k + 1, L / 2 + RADIUS + gap / 2, -V / 2)):
            sx, sy = x / L, y / H
            # reduced velocity s' = h^-1 v; accelerations and Gear's third derivative 0 (free flight)
            rows.append(",".join([str(g), fmt_g(RADIUS), fmt_g(x), fmt_g(y), fmt_g(vx), "0.0", "0.0", "0.0",
                                  "0.0", "0.0", fmt_g(sx), fmt_g(sy), "0", "0", fmt_g(sx), fmt_g(sy),
                                  fmt_g(vx / L), "0.0", "0.0", "0.0", "0.0", "0.0", "0.0", "0.0"]))
    (folder / "particles.csv").write_text(PARTICLE_HEADER + "\n" + "\n".join(rows) + "\n")
    (folder / "contacts.csv").write_text(CONTACT_HEADER + "\n")
    zero = "[0.0, 0.0, 0.0, 0.0]"
    hm = f"[{fmt_g(L)}, 0.0, 0.0, {fmt_g(H)}]"
    (folder / "meta.toml").write_text(
        'format = "dem2d-state"\nversion = 1\nlabel = "impact"\nstage = "none"\nstep = 0\ntime = 0.0\n'
        f"n = {2 * nphase}\ncontacts = 0\nbonds_broken = 0\nh = {hm}\nhd = {zero}\nhdd = {zero}\n"
        f"hddd = {zero}\nh_ref = {hm}\nstress = {zero}\nkn = {fmt_g(KN)}\nkt = {fmt_g(KN)}\nmu = 0.0\n"
        "f0 = 0.0\ndensity = 1.0\n")


def scene_text(scheme, zeta, fraction, nphase, check_stability=True):
    dt = fraction * TC
    # the latest contact starts within (GAP0 + V dt) / V; lasts TC / sqrt(1 - zeta^2) (zeta < 1)
    t_end = (GAP0 + V * dt) / V + 3 * TC / math.sqrt(1 - zeta * zeta) + 4 * dt
    lines = ["# Written by perf/accuracy/restitution.py: head-on impacts, keys docs/scene.md",
             "[sample]", 'placement = "state"', 'state = "impact"', "",
             "[contact]", "kappa = 1000", "",
             "[numerics]", f'integrator = "{scheme}"', f"dt_fraction = {fmt_g(fraction)}"]
    if not check_stability:
        lines.append("check_stability = false")
    lines += ["", "[[stage]]", 'name = "impact"']
    if zeta > 0:
        lines.append(f"zeta = {fmt_g(zeta)}")
    lines += [f"until = {{ time = {fmt_g(t_end)} }}", 'output = { end_state = "after" }', ""]
    return "\n".join(lines)


def read_particles(path):
    with open(path) as f:
        names = f.readline().strip().split(",")
        rows = [list(map(float, line.split(","))) for line in f if line.strip()]
    ig, ivx, ix = names.index("gid"), names.index("vx"), names.index("x")
    by = {int(r[ig]): r for r in rows}
    return by, ivx, ix


def run_one(app, work, scheme, zeta, fraction, nphase, keep=False):
    """One app run of nphase pairs; returns dict(e=[...], refused=bool, warned=bool, version, build)."""
    d = work / "runs" / f"{scheme}-z{zeta:g}-f{fraction:.6g}-p{nphase}"
    shutil.rmtree(d, ignore_errors=True)
    write_state(d / "impact", fraction, nphase)
    refused = False
    (d / "scene.toml").write_text(scene_text(scheme, zeta, fraction, nphase))
    cmd = [str(app), "scene.toml", "-o", "out", "--threads", "1", "--no-figures"]
    p = subprocess.run(cmd, cwd=d, capture_output=True, text=True)
    if p.returncode == 2 and "stability limit" in p.stderr:
        refused = True   # the app refuses it as it stands; measured with the check off
        (d / "scene.toml").write_text(scene_text(scheme, zeta, fraction, nphase, check_stability=False))
        p = subprocess.run(cmd, cwd=d, capture_output=True, text=True)
    if p.returncode != 0:
        raise RuntimeError(f"{d}: exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    warned = "warning: [numerics] dt_fraction" in p.stderr and not refused
    by, ivx, ix = read_particles(d / "out" / "state" / "after" / "particles.csv")
    meta = (d / "out" / "state" / "after" / "meta.toml").read_text()
    if "contacts = 0" not in meta:
        raise RuntimeError(f"{d}: a contact is still closed at the end: lengthen until.time")
    es = []
    for k in range(nphase):
        a, b = by[2 * k], by[2 * k + 1]
        if not (b[ix] - a[ix] > 2 * RADIUS):
            raise RuntimeError(f"{d}: pair {k} not separated at the end")
        es.append((b[ivx] - a[ivx]) / V)
    summ = json.loads((d / "out" / "summary.json").read_text())
    if not keep:
        shutil.rmtree(d)
    return dict(e=es, refused=refused, warned=warned, version=summ.get("version"), build=summ.get("build"))


class Study:
    def __init__(self, app, work, nphase):
        self.app, self.work, self.nphase = app, work, nphase
        self.path = work / "results.json"
        self.res = json.loads(self.path.read_text()) if self.path.exists() else {}
        self.new = 0

    def key(self, scheme, zeta, f):
        return f"{scheme}/{zeta:g}/{f:.6g}/{self.nphase}"

    def get(self, scheme, zeta, f):
        k = self.key(scheme, zeta, f)
        if k not in self.res:
            r = run_one(self.app, self.work, scheme, zeta, f, self.nphase)
            r["utc"] = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%dT%H:%M")
            self.res[k] = r
            self.new += 1
            if self.new % 20 == 0:
                self.save()
        return self.res[k]

    def save(self):
        self.work.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".tmp")
        tmp.write_text(json.dumps(self.res, indent=0))
        os.replace(tmp, self.path)

    def errors(self, scheme, zeta, f):
        r = self.get(scheme, zeta, f)
        ref = e_ref(zeta)
        errs = [e / ref - 1 for e in r["e"]]
        return dict(worst=max(abs(x) for x in errs), lo=min(errs), hi=max(errs),
                    mean=sum(errs) / len(errs), refused=r["refused"], warned=r["warned"],
                    abs_worst=max(abs(e - ref) for e in r["e"]))

    def fmax(self, scheme, zeta):
        """(f_max, first failure, downward): the scan grid's largest f with every scanned
        f' <= f within TOL. When SCAN_LO itself fails, the largest passing f below it, in
        steps of SCAN_RATIO down to SCAN_FLOOR (downward = True; (None, SCAN_LO, True) if none)."""
        last = None
        for f in scan_grid():
            if self.errors(scheme, zeta, f)["worst"] > TOL:
                if last is not None:
                    return last, f, False
                g = f
                while g > SCAN_FLOOR:
                    g = float(f"{g / SCAN_RATIO:.4g}")
                    if self.errors(scheme, zeta, g)["worst"] <= TOL:
                        return g, f, True
                return None, f, True
            last = f
        return last, None, False


def scan_grid():
    """SCAN_LO * SCAN_RATIO^k to SCAN_HI, each rounded to 4 significant digits."""
    fs, k = [], 0
    while True:
        f = float(f"{SCAN_LO * SCAN_RATIO ** k:.4g}")
        if f > SCAN_HI * (1 + 1e-9):
            return fs
        fs.append(f)
        k += 1


# --- the report ---------------------------------------------------------------------------
def pct(x, signed=False):
    v = 100 * x
    if signed:
        return f"{v:+.2f}" if abs(v) < 10 else f"{v:+.1f}"
    return f"{v:.2f}" if abs(v) < 10 else f"{v:.1f}"


def machine():
    out = subprocess.run(["lscpu"], capture_output=True, text=True).stdout
    for line in out.splitlines():
        if line.startswith("Model name:"):
            return line.split(":", 1)[1].strip()
    return "unknown"


def commit():
    p = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short", "HEAD"], capture_output=True, text=True)
    return p.stdout.strip() or "unknown"


def table_grid(st, scheme, fractions, cell, mark=True):
    md = ["| zeta (e_ref) | " + " | ".join(f"{f:g}" for f in fractions) + " |",
          "| --- | " + " | ".join("---" for _ in fractions) + " |"]
    for z in ZETAS:
        cells = []
        for f in fractions:
            r = st.errors(scheme, z, f)
            c = cell(r)
            if r["refused"]:
                c += " (refused)"
            elif mark and r["worst"] > TOL:
                c = f"**{c}**"
            cells.append(c)
        md.append(f"| {z:g} ({e_ref(z):.4g}) | " + " | ".join(cells) + " |")
    return md


def interp(xs, ys, x):
    """Linear interpolation, clamped at the ends."""
    if x <= xs[0]:
        return ys[0]
    for k in range(len(xs) - 1):
        if x <= xs[k + 1]:
            t = (x - xs[k]) / (xs[k + 1] - xs[k])
            return ys[k] + t * (ys[k + 1] - ys[k])
    return ys[-1]


def lookup(fm, scheme, margin=1.0):
    """(zeta, f_max, n_min) rows for C++: f_max made non-increasing in zeta (running minimum),
    n_min = margin / f_max rounded up to 3 significant digits (steps per undamped contact)."""
    rows, run = [], None
    for z in SCAN_ZETAS:
        f = fm[(scheme, z)][0]
        if f is None:
            break
        run = f if run is None else min(run, f)
        n = margin / run
        n_up = float(f"{n:.3g}")
        if n_up < n:
            n_up = float(f"{n_up + 10 ** (math.floor(math.log10(n)) - 2):.3g}")
        rows.append((z, run, n_up))
    return rows


def as_dict(rows):
    return {z: (f, n) for z, f, n in rows}


def table_limit(lk, scheme, zeta):
    """The rule's dt_fraction limit 1 / n_min(zeta), n_min interpolated linearly in zeta."""
    zs = sorted(lk[scheme])
    return float(f"{1 / interp(zs, [lk[scheme][z][1] for z in zs], zeta):.4g}")


def margins(fm):
    """Per scheme: the factor on n_min that covers the shortfall of the plain table between its
    rows (largest table limit / measured f_max over VALIDATE_ZETAS), rounded up to 0.05."""
    raw = {sc: as_dict(lookup(fm, sc)) for sc in SCHEMES}
    out = {}
    for sc in SCHEMES:
        worst = max([table_limit(raw, sc, z) / fm[(sc, z)][0] for z in VALIDATE_ZETAS if fm[(sc, z)][0]],
                    default=1.0)
        out[sc] = max(1.0, math.ceil(worst / 0.05 - 1e-9) * 0.05)
    return raw, out


def report(st, args, fm, ident, pc, t0, t1):
    runs = list(st.res.values())
    by_n = {}
    for k in st.res:
        n = int(k.split("/")[-1])
        by_n[n] = by_n.get(n, 0) + 1
    phase_text = "f_max with " + ", ".join(
        f"{s} zeta {z:g}: " + ", ".join(f"{fm_n[0]:.4g} ({n} phases)" for n, fm_n in v.items())
        for (s, z), v in pc.items())
    versions = sorted({(r.get("version"), r.get("build")) for r in runs})
    D = DEFAULT_FRACTION
    md = [BEGIN, "", "## Restitution against the time step", ""]
    md.append(
        f"Generated by `/usr/bin/python3 perf/accuracy/restitution.py --app {args.app_shown}` "
        f"(method in its docstring; runs cached in `{args.work_shown}/results.json`, so a second "
        f"call only rewrites this section; the rest of the page is `study.py`'s and is left as it "
        f"is; `study.py` rewrites the whole page, so rerun this script after it). Machine: {machine()}, {os.cpu_count()} cores, shared with a build; each run "
        f"`--threads 1 --no-figures`. Commit {commit()}; the app's `summary.json` version and build: "
        + "; ".join(f"{v}, {b}" for v, b in versions) + ". "
        f"Runs from {t0} to {t1} UTC: {by_n.get(st.nphase, 0)} app runs of {st.nphase} impacts each, "
        + ", ".join(f"{by_n.get(n, 0)} of {n}" for n in PHASE_COUNTS) + " for the phase-count check.")
    md += ["",
           "**Method.** Head-on impacts of two equal disks (radius 0.5, density 1, `kappa = 1000`, "
           "frictionless: no rotation), approaching at relative speed 1, through the app: a state "
           "folder written by the script (`[sample] placement = \"state\"`), one stage with "
           "`zeta`, every cell component fixed, `until.time` three contact times past the last "
           f"impact, `end_state`. Each run holds {st.nphase} pairs 3 `<d>` apart (more than the "
           "neighbour cutoff) whose initial gaps differ by "
           f"1/{st.nphase} of one step's travel, so that the contact's start falls at {st.nphase} "
           "phases within a step (a pair alone gives the same bits as in the set: "
           + ", ".join(f"{s} e = {a!r} and {b!r}" for s, (a, b) in ident.items()) + "). `e` = "
           "relative velocity after the contact (end state, every contact open) over the one "
           "before; error = `e / e_ref - 1`, `e_ref = exp(-pi zeta / sqrt(1 - zeta^2))`. That "
           "reference is exact for the law as coded: the damping force `2 zeta sqrt(kn m_eff) "
           "d delta/dt` is not clipped (the normal force may pull at the end of the impact, "
           "docs/physics.md) and the contact lasts while `delta >= 0`, so it ends when the linear "
           "oscillator's overlap returns to zero; the convergence table below shows the app's `e` "
           "going to it. The linear law makes the error independent of the impact speed and of "
           "`kn`: it depends on the scheme, `zeta` and `dt_fraction` alone (`dt / tc`, "
           "`tc = pi sqrt(m_eff / kn)`, `1 / dt_fraction` steps per undamped contact, "
           "`1 / (dt_fraction sqrt(1 - zeta^2))` per damped one).", ""]
    # numbers for the prose
    g1, v1 = st.errors("gear", 0.1, D), st.errors("verlet", 0.1, D)
    g3, v3 = st.errors("gear", 0.3, D), st.errors("verlet", 0.3, D)
    prod = {s: [(z, z * fm[(s, z)][0]) for z in SCAN_ZETAS if z >= 0.05 and fm[(s, z)][0]] for s in SCHEMES}
    md += ["**Summary.**", "",
           f"- At the default dt_fraction {D:g} the worst error over the phases is {pct(g1['worst'])} % (Gear) "
           f"and {pct(v1['worst'])} % (Verlet) at zeta 0.1 (the shipped scenes' value), {pct(g3['worst'])} % "
           f"and {pct(v3['worst'])} % at zeta 0.3 (Gear's phases give {pct(g3['lo'], True)} to "
           f"{pct(g3['hi'], True)} %, Verlet's {pct(v3['lo'], True)} to {pct(v3['hi'], True)} %). "
           f"Only undamped impacts (zeta 0) are within {100 * TOL:g} % there "
           f"({pct(st.errors('gear', 0.0, D)['worst'])} %, {pct(st.errors('verlet', 0.0, D)['worst'])} %).",
           "- The error is first order in dt for zeta > 0, whatever the scheme's order: the damper's "
           "force `2 zeta sqrt(kn m_eff) v` jumps at the contact's start and end, which fall between "
           "steps (convergence table: about a factor 10 per decade of dt_fraction). Hence "
           f"`f_max` falls about as 1/zeta: zeta f_max is {min(p for _, p in prod['gear']):.4f} to "
           f"{max(p for _, p in prod['gear']):.4f} for Gear (zeta 0.05 to 0.9) and "
           f"{min(p for _, p in prod['verlet']):.4f} to {max(p for _, p in prod['verlet']):.4f} for Verlet "
           "(falling with zeta: Verlet's damper takes the half-step velocity, a lag that adds "
           "dissipation, the error's sign at large zeta).",
           "- At a fixed phase the error is not monotonic in dt_fraction: the errors made where the "
           "contact starts and where it ends add or cancel with the fractional part of the number of "
           "steps per contact, which cycles as dt changes (the tables show single entries well inside "
           f"{100 * TOL:g} % between failing neighbours). A scene's contacts have every phase and "
           "several durations, so the worst case over phases and over nearby steps (the f_max scan's "
           "envelope) is the one to guard against.",
           ""]
    for s, title in (("gear", "Gear 4-value predictor-corrector"), ("verlet", "velocity Verlet")):
        md += [f"### Worst |e / e_ref - 1| in %, {title}", "",
               f"Worst over {st.nphase} impact phases; rows zeta (e_ref), columns dt_fraction; **bold**: above "
               f"{100 * TOL:g} %; (refused): beyond the scheme's single-contact stability limit, which the "
               "app refuses (measured with `check_stability = false`).", ""]
        md += table_grid(st, s, FRACTIONS, lambda r: pct(r["worst"]))
        md += ["", f"Mean and range (min to max over the phases) of the signed error in %, {title}:", ""]
        md += table_grid(st, s, FRACTIONS, lambda r: f"{pct(r['mean'], True)} ({pct(r['lo'], True)} to "
                                                      f"{pct(r['hi'], True)})", mark=False)
        md.append("")
    md += ["### Convergence to the reference", "",
           f"Worst error in % over {st.nphase} phases at dt_fraction 0.01, 0.001 and 0.0001 (100 to 10,000 "
           "steps per contact):", "",
           "| zeta | " + " | ".join(f"{s} {f:g}" for s in SCHEMES for f in CONV_FRACTIONS) + " |",
           "| --- | " + " | ".join("---" for _ in SCHEMES for _ in CONV_FRACTIONS) + " |"]
    for z in ZETAS:
        md.append(f"| {z:g} | " + " | ".join(f"{100 * st.errors(s, z, f)['worst']:.3g}"
                                              for s in SCHEMES for f in CONV_FRACTIONS) + " |")
    md.append("")
    # f_max
    raw, marg = margins(fm)
    lk = {sc: as_dict(lookup(fm, sc, marg[sc])) for sc in SCHEMES}
    md += [f"### Largest dt_fraction within {100 * TOL:g} %", "",
           f"`f_max(scheme, zeta)`: the largest dt_fraction on the scan grid such that every grid value "
           f"up to it keeps the worst error over {st.nphase} phases within {100 * TOL:g} %. Grid: "
           f"{SCAN_LO:g} times {SCAN_RATIO:g}^k (steps of {100 * (SCAN_RATIO - 1):g} %, its resolution) to "
           f"{SCAN_HI:g}, up to the first failure (given with its error). Where {SCAN_LO:g} itself fails, "
           f"the largest passing value below it, in the same steps (marked *). `abs de` = `|e - e_ref|` "
           f"at f_max: at large zeta `e_ref` is small, and {100 * TOL:g} % of it is a small absolute "
           "error. `n_min`: the rule's table (below): `1 / f_max` after a running minimum of `f_max` over "
           "zeta, times a margin for what varies between the rows, rounded up to 3 digits. Phase count: " + phase_text + ".", "",
           "| zeta | e_ref | gear f_max | worst % | abs de | first failure (%) | gear n_min | "
           "verlet f_max | worst % | abs de | first failure (%) | verlet n_min |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for z in SCAN_ZETAS:
        row = [f"{z:g}", f"{e_ref(z):.3g}"]
        for sc in SCHEMES:
            last, fail, down = fm[(sc, z)]
            ff = (f"{fail:.4g} ({pct(st.errors(sc, z, fail)['worst'])})" if fail is not None
                  else f"none to {SCAN_HI:g}")
            if last is None:
                row += [f"< {SCAN_FLOOR:g}", "-", "-", ff, "-"]
                continue
            r = st.errors(sc, z, last)
            row += [f"{last:.4g}" + ("*" if down else ""), pct(r["worst"]), f"{r['abs_worst']:.2g}", ff,
                    f"{lk[sc][z][1]:g}" if z in lk[sc] else "-"]
        md.append("| " + " | ".join(row) + " |")
    md.append("")
    md += recommendation(st, fm, lk, raw, marg)
    md += ["", END]
    return "\n".join(md) + "\n"


def recommendation(st, fm, lk, raw, marg):
    D = DEFAULT_FRACTION
    g01, g03 = fm[("gear", 0.1)][0], fm[("gear", 0.3)][0]
    worst_default = st.errors("gear", 0.1, D)["worst"]
    gear_prod = [z * fm[("gear", z)][0] for z in SCAN_ZETAS if z >= 0.05 and fm[("gear", z)][0]]
    md = ["### What the run does: a warning, not a new default", "",
          f"No default dt_fraction keeps every allowed zeta (0 to 0.99) within {100 * TOL:g} %: `f_max` "
          f"goes to zero as zeta grows. At the shipped scenes' zeta 0.1 it would take dt_fraction "
          f"{g01:.4g} with Gear ({D / g01:.1f} times the steps of {D:g}), at zeta 0.3 {g03:.4g} "
          f"({D / g03:.1f} times), and any larger zeta would still fail. Yet dt_fraction {D:g} is "
          "accurate for what the shipped scenes measure: the dense-packing study above finds the "
          "loading curve at 0.1 within the chaotic noise floor of 0.01, and zeta itself (0.02 to 0.3) "
          "moving the peak by less than the seed spread; there the damper is a dissipation mechanism, "
          "not a restitution anyone reads off. **So the default stays dt_fraction 0.1, and the run "
          "(and `dem-biaxial --check`) prints a warning, once per damping ratio of its stages (a "
          "shaking stage counts as zeta 0), when `1 / dt_fraction < n_min(zeta, scheme)`**: it costs "
          "nothing, and a scene that models impacts (a collisional flow, a restitution calibration) "
          "learns the step it needs. The shipped scenes (Gear, 0.1, zeta 0.1) get it: their binary "
          f"impacts rebound with up to {pct(worst_default)} % error (the single impact first "
          "reported, within 2 % at zeta 0.1, was one favourable phase).", "",
          "**The rule.** `n_min(zeta)` from the table below (the `n_min` column above: the measured "
          "`1 / f_max` with the margin of the check that follows) by linear interpolation in zeta, "
          "clamped at the ends (`dem::restitution_dt_fraction` in kernels/stability.cpp, asked by "
          "app/run.cpp next to the stability check); warn when "
          "`1 / dt_fraction < n_min(zeta)`. Interpolate `n_min` (steps per undamped contact), not "
          "`f_max`: `n_min` is nearly linear in zeta, while `f_max` (about 1/zeta) is convex and its "
          "chords lie above it. In closed form, roughly: worst relative error about "
          f"{TOL / (sum(gear_prod) / len(gear_prod)):.1f} zeta dt_fraction (Gear, zeta 0.05 to "
          f"0.9: zeta f_max {min(gear_prod):.4f} to {max(gear_prod):.4f}), which is the first-order "
          "impulse error of the damper's jump that tests/test_normal_impact.cpp estimates as "
          "`zeta omega0 dt`; the table is the safer form (Verlet's falls faster, and small zeta "
          "meets the undamped error).", "",
          "```cpp"]
    for sc in SCHEMES:
        zs = sorted(lk[sc])
        md.append(f"// {sc}: warn when 1 / dt_fraction < n_min(zeta), linear in zeta, clamped at the ends")
        md.append(f"constexpr double k{sc.capitalize()}RestitutionZeta[] = {{"
                  + ", ".join(f"{z:g}" for z in zs) + "};")
        md.append(f"constexpr double k{sc.capitalize()}RestitutionSteps[] = {{"
                  + ", ".join(f"{lk[sc][z][1]:g}" for z in zs) + "};")
    md += ["```", ""]
    # the check of the interpolation, at zetas between the rows
    md += ["**Between the rows.** f_max is not smooth in zeta (the worst phase's cancellations move "
           "with zeta as they do with dt), so the plain table (`1 / f_max` after the running minimum) "
           f"was checked at {len(VALIDATE_ZETAS)} zetas between its rows, scanned as above: its "
           "interpolated limit `1 / n_min(zeta)` against the f_max measured there (ratio above 1: the "
           f"rule would let through a step whose worst error exceeds {100 * TOL:g} %). The table's "
           "`n_min` carries the margin that covers the largest such ratio, rounded up to 5 %: "
           + ", ".join(f"{marg[sc]:.2f} ({sc})" for sc in SCHEMES) + ".", "",
           "| zeta | gear plain limit | gear f_max | ratio | gear limit with margin | ratio | "
           "verlet plain limit | verlet f_max | ratio | verlet limit with margin | ratio |",
           "| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |"]
    for z in VALIDATE_ZETAS:
        row = [f"{z:g}"]
        for sc in SCHEMES:
            f = fm[(sc, z)][0]
            lim0, lim = table_limit(raw, sc, z), table_limit(lk, sc, z)
            if f is None:
                row += [f"{lim0:.4g}", "-", "-", f"{lim:.4g}", "-"]
                continue
            row += [f"{lim0:.4g}", f"{f:.4g}", f"{lim0 / f:.3f}", f"{lim:.4g}", f"{lim / f:.3f}"]
        md.append("| " + " | ".join(row) + " |")
    md.append("")
    last_v = max(lk["verlet"]) if lk["verlet"] else None
    miss = [z for z in SCAN_ZETAS if fm[("verlet", z)][0] is None]
    md.append(
        f"Zeta above {SCAN_ZETAS[-1]:g} (up to the allowed 0.99) is not tabulated: there `e_ref` is below "
        f"{e_ref(SCAN_ZETAS[-1]):.2g}, a rebound nobody resolves, and clamping at the last row still "
        "warns at every step a scene would use."
        + (f" Verlet at zeta {', '.join(f'{z:g}' for z in miss)} fails even at {SCAN_FLOOR:g}; its "
           f"table ends at {last_v:g}." if miss and last_v is not None else ""))
    md.append("")
    quiet = float(f"{0.9 * table_limit(lk, 'gear', 0.1):.2g}")
    md.append(
        "The warning: `warning: [numerics] dt_fraction = F is above L, the largest at which a head-on "
        "impact with zeta = Z rebounds within 2 % of its restitution E with the SCHEME scheme (the "
        "stage NAME; docs/accuracy.md, ...)`. Tests: `NormalImpact.RestitutionWithinTwoPercentAtTheTimeStepLimit` "
        "(tests/test_normal_impact.cpp) runs the kernels' impact at the table's limit for zeta 0, "
        "0.05, 0.1, 0.3 and 0.6 with both schemes at 16 phases (within 2 %), and at the default step "
        "with zeta 0.1 (beyond it); `App.RestitutionBeyondTheTimeStepLimitWarns`: Gear, zeta 0.1, "
        f"dt_fraction 0.1 warns, {quiet:g} does not. The unit tests' other impacts (200 steps a "
        "contact, zeta up to 0.3) are "
        + ("within" if all(1 / table_limit(lk, sc, 0.3) <= 200 for sc in SCHEMES) else "not within")
        + " the rule.")
    return md


def write_doc(doc, section):
    text = doc.read_text() if doc.exists() else ""
    if BEGIN in text and END in text:
        a = text.index(BEGIN)
        b = text.index(END) + len(END)
        rest = text[b:]
        if rest.startswith("\n"):
            rest = rest[1:]
        text = text[:a] + section + rest
    else:
        text = text.rstrip("\n") + "\n\n" + section
    tmp = doc.with_suffix(".md.tmp")
    tmp.write_text(text)
    os.replace(tmp, doc)


def identity(app, work, nphase):
    """A pair alone against pair 0 (same gap) of the nphase-pair state: e, both schemes."""
    out = {}
    for scheme in SCHEMES:
        many = run_one(app, work, scheme, 0.3, DEFAULT_FRACTION, nphase)["e"][0]
        one = run_one(app, work, scheme, 0.3, DEFAULT_FRACTION, 1)["e"][0]
        if one != many:
            raise RuntimeError(f"{scheme}: a pair alone gives e = {one!r}, among {nphase} {many!r}")
        out[scheme] = (one, many)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--app", default="build/openmp/app/dem-biaxial", help="the app (default: the openmp build's)")
    ap.add_argument("--work", default=str(ROOT / "build" / "accuracy" / "restitution"))
    ap.add_argument("--phases", type=int, default=NPHASE)
    ap.add_argument("--doc", default=str(ROOT / "docs" / "accuracy.md"))
    ap.add_argument("--no-doc", action="store_true", help="print the section instead of writing it")
    args = ap.parse_args()
    app = Path(args.app) if Path(args.app).is_absolute() else ROOT / args.app
    work = Path(args.work).resolve()
    work.mkdir(parents=True, exist_ok=True)
    args.app_shown = args.app
    try:
        args.work_shown = str(work.relative_to(ROOT))
    except ValueError:
        args.work_shown = str(work)
    st = Study(app, work, args.phases)
    ident = identity(app, work, args.phases)
    for s in SCHEMES:
        for z in ZETAS:
            for f in FRACTIONS + CONV_FRACTIONS:
                st.get(s, z, f)
        st.save()
        print(f"grid {s} done ({st.new} new runs)", flush=True)
    fm = {}
    for s in SCHEMES:
        for z in SCAN_ZETAS + VALIDATE_ZETAS:
            fm[(s, z)] = st.fmax(s, z)
            print(f"f_max {s} zeta {z:g}: {fm[(s, z)]}", flush=True)
        st.save()
    pc = {}
    for s, z in PHASE_CHECK:
        pc[(s, z)] = {}
        for n in sorted(PHASE_COUNTS + (args.phases,)):
            other = st if n == args.phases else Study(app, work, n)
            other.res = st.res   # one cache (the keys hold the phase count)
            pc[(s, z)][n] = other.fmax(s, z)
            print(f"f_max {s} zeta {z:g} with {n} phases: {pc[(s, z)][n]}", flush=True)
        st.save()
    t0, t1 = min(r["utc"] for r in st.res.values()), max(r["utc"] for r in st.res.values())
    section = report(st, args, fm, ident, pc, t0, t1)
    if args.no_doc:
        print(section)
    else:
        write_doc(Path(args.doc), section)
        print(f"wrote the section into {args.doc}")


if __name__ == "__main__":
    main()
