#!/usr/bin/python3
"""Speed against accuracy, measured: the quick biaxial scene over a grid of numerical choices.

Run it with `bash perf/accuracy/run.sh` (builds the apps if needed, then this script).

1. Prepares the quick scene's sample once (scenes/quick.toml as it is: 2,500 disks,
   seed 1, shaking, compression, cohesive re-equilibration, loading at I = 1e-3 to 4 %).
   Its `state/iso` is the one isotropic sample every loading-stage run starts from
   (`[start] from_state`), so that dt, integrator, precision, skin, I and zeta are
   compared on an identical sample. The run itself is also the n = 2,500, seed 1 point
   of the sample-size series.
2. Writes one derived scene per grid point into build/accuracy/runs/<name>/scene.toml and
   runs `dem-biaxial` (nice 10, --threads 1, at most --jobs at a time). A run whose
   summary.json exists and whose scene.toml is unchanged is kept (the study resumes);
   a run that fails (a blow-up at a large step) is recorded in failed.json and not retried
   unless --retry-failed.
3. Compares each run's q/sigma0(eps11) curve, peak, final e and z with the factor's
   reference run on a common eps11 grid and writes docs/accuracy.md (tables, defaults)
   and docs/accuracy/cost_error.png, docs/accuracy/curves.png.

Cost: particle-steps of the loading stage (steps x particles; deterministic) is the
primary measure, wall seconds (noisy: the machine is shared) the secondary one.
Sample-size runs do their own preparation, so their cost includes it.
"""
import argparse
import copy
import datetime
import json
import math
import os
import platform
import subprocess
import sys
import threading
import time
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
BASE_SCENE = ROOT / "scenes" / "quick.toml"
PAPER_SCENE = ROOT / "scenes" / "paper.toml"

# The quick scene's numerical choices (docs/scene.md defaults plus scenes/quick.toml).
DEFAULT = dict(dt=0.1, integrator="gear", real="double", skin=0.1, sort=20, I=1e-3, zeta=0.1)
OUTPUT_STRAIN = 2e-4     # one curve row per 0.02 % of eps11 (scene default 5e-4)
E_MAX = 0.04             # the quick scene's final strain
E_PRE = 0.01             # the pre-peak / peak window: [0, 1 %]
GRID = np.linspace(0.0, E_MAX, 401)

# --- the grid ---------------------------------------------------------------------------
# Each factor: the runs (parameter overrides of DEFAULT) and its reference run. Tier 1 is
# the study as committed; tier 2 adds the expensive points (--tier 2).


def P(**kw):
    p = dict(DEFAULT)
    p.update(kw)
    return p


REF_NUM = P(dt=0.01)               # smallest step, gear, double, at the quick scene's I
REF_QS = P(I=1e-4)                 # smallest I of tier 1 (dt 0.1: converged, see dt table)
REF_QS2 = P(I=1e-5)                # tier 2 quasi-static reference

FACTORS = [
    dict(key="dt_gear", title="Time step, Gear", label="dt_fraction", vary="dt", ref=REF_NUM,
         runs=[P(dt=x) for x in (0.01, 0.02, 0.05, 0.1, 0.15, 0.2, 0.3)], tier=1),
    dict(key="dt_verlet", title="Time step, velocity Verlet", label="dt_fraction", vary="dt", ref=REF_NUM,
         runs=[P(dt=x, integrator="verlet") for x in (0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)], tier=1),
    dict(key="precision", title="Precision (float build against double)", label="real, dt_fraction, I",
         vary=("real", "dt", "I"), ref=None,  # each float run against the double run at the same settings
         runs=[P(real="float"), P(real="float", dt=0.02), P(real="float", I=1e-4)], tier=1),
    dict(key="noise", title="Noise floor: dt_fraction changed by 1 %", label="dt_fraction",
         vary="dt", ref=None,
         runs=[P(dt=0.101)], tier=1),
    dict(key="skin", title="Neighbour skin and sort period", label="skin, sort_every", vary=("skin", "sort"),
         ref=P(), runs=[P(skin=x) for x in (0.05, 0.1, 0.2, 0.4)] + [P(sort=0), P(sort=200)], tier=1),
    dict(key="I", title="Inertial number", label="I", vary="I", ref=REF_QS,
         runs=[P(I=x) for x in (1e-2, 3e-3, 1e-3, 3e-4, 1e-4)], tier=1),
    dict(key="zeta", title="Damping ratio", label="zeta, I", vary=("zeta", "I"), ref=REF_QS,
         runs=[P(zeta=z) for z in (0.02, 0.1, 0.3)], tier=1),
    dict(key="zeta_low", title="Damping ratio at I = 1e-4 (tier 2)", label="zeta, I", vary=("zeta", "I"), ref=REF_QS,
         runs=[P(zeta=z, I=1e-4) for z in (0.02, 0.1, 0.3)], tier=2),
    dict(key="I_low", title="Inertial number against I = 1e-5 (tier 2)", label="I", vary="I", ref=REF_QS2,
         runs=[P(I=x) for x in (1e-3, 3e-4, 1e-4, 1e-5)], tier=2),
    dict(key="dt_at_Iref", title="Time step at I = 1e-4 (tier 2)", label="dt_fraction", vary="dt",
         ref=P(I=1e-4, dt=0.02), runs=[P(I=1e-4, dt=x) for x in (0.02, 0.1, 0.2)], tier=2),
]
# For the precision and noise tables: the run each one is compared with.
PAIR_REF = {
    "precision": lambda p: dict(p, real="double"),
    "noise": lambda p: dict(p, dt=round(p["dt"] / 1.01, 6)),
}
SIZES = [(400, (1, 2, 3, 4)), (900, (1, 2, 3, 4)), (2500, (1, 2, 3)), (6400, (1, 2))]
SIZES_TIER2 = [(6400, (3,)), (22500, (1,))]


# --- scenes and runs --------------------------------------------------------------------
def fmt_num(x):
    return f"{x:g}"


def load_name(p):
    return ("load-dt{dt:g}-{integrator}-{real}-skin{skin:g}-sort{sort}-I{I:g}-zeta{zeta:g}".format(**p))


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, int):
        return str(v)
    if isinstance(v, float):
        return repr(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    raise TypeError(v)


def toml_dump(d):
    out = ["# Written by perf/accuracy/study.py from scenes/quick.toml; keys: docs/scene.md"]
    for sec, tab in d.items():
        out.append(f"\n[{sec}]")
        for k, v in tab.items():
            out.append(f"{k} = {toml_value(v)}")
    return "\n".join(out) + "\n"


class Run:
    def __init__(self, name, scene, preset, n, kind, params=None, seed=None):
        self.name, self.scene, self.preset, self.n, self.kind = name, scene, preset, n, kind
        self.params, self.seed = params, seed
        self.dir = None
        self.needs_iso = kind == "load"


def base_scene():
    with open(BASE_SCENE, "rb") as f:
        return tomllib.load(f)


def load_run(p, iso_dir):
    sc = base_scene()
    sc["contact"]["zeta"] = float(p["zeta"])
    sc["numerics"] = dict(integrator=p["integrator"], dt_fraction=float(p["dt"]), skin=float(p["skin"]),
                          sort_every=int(p["sort"]))
    bx = sc["biaxial"]
    bx["inertial_number"] = float(p["I"])
    bx["snapshots"] = []
    bx["output_strain"] = OUTPUT_STRAIN
    sc["start"] = dict(from_state=str(iso_dir))
    sc["output"] = dict(progress_seconds=60.0)
    return Run(load_name(p), sc, "openmp" if p["real"] == "double" else "float", 2500, "load", params=p)


def size_run(n, seed, prep=False):
    sc = base_scene()
    sc["sample"]["n"] = n
    sc["sample"]["seed"] = seed
    if not prep:
        sc["biaxial"]["snapshots"] = []
    sc["biaxial"]["output_strain"] = OUTPUT_STRAIN
    sc["output"] = dict(progress_seconds=60.0)
    return Run(f"size-n{n}-seed{seed}", sc, "openmp", n, "size", seed=seed)


def app_path(preset):
    return ROOT / "build" / preset / "app" / "dem-biaxial"


def loadavg():
    try:
        return os.getloadavg()[0]
    except OSError:
        return float("nan")


def execute(run, args, log):
    """Runs one scene unless its complete result is already there."""
    d = run.dir
    d.mkdir(parents=True, exist_ok=True)
    text = toml_dump(run.scene)
    scene_file = d / "scene.toml"
    same = scene_file.exists() and scene_file.read_text() == text
    if same and (d / "summary.json").exists():
        return "kept"
    if same and (d / "failed.json").exists() and not args.retry_failed:
        return "kept (failed)"
    for f in ("summary.json", "failed.json", "meta.json"):
        (d / f).unlink(missing_ok=True)
    scene_file.write_text(text)
    cmd = ["nice", "-n", str(args.nice), str(app_path(run.preset)), str(scene_file), "-o", str(d / "out"),
           "--threads", str(args.threads), "--no-figures"]
    meta = dict(cmd=cmd, start=datetime.datetime.utcnow().isoformat() + "Z", load_start=loadavg())
    log(f"start {run.name}")
    t0 = time.time()
    with open(d / "run.log", "w") as lf:
        rc = subprocess.call(cmd, stdout=lf, stderr=subprocess.STDOUT, cwd=ROOT)
    meta.update(rc=rc, wall=time.time() - t0, end=datetime.datetime.utcnow().isoformat() + "Z",
                load_end=loadavg())
    (d / "meta.json").write_text(json.dumps(meta, indent=1))
    if rc == 0 and (d / "out" / "summary.json").exists():
        (d / "summary.json").write_text((d / "out" / "summary.json").read_text())
        log(f"done  {run.name} ({meta['wall']:.0f} s)")
        return "ran"
    tail = (d / "run.log").read_text().strip().splitlines()[-3:]
    (d / "failed.json").write_text(json.dumps(dict(rc=rc, log_tail=tail), indent=1))
    log(f"FAIL  {run.name} (rc {rc}): {tail[-1] if tail else ''}")
    return "failed"


def schedule(lanes, args, iso_ready, log):
    """At most args.jobs runs at a time. Worker k takes the next ready run of lane k % len(lanes)
    (lane 0: sample sizes, small first; lane 1: loading runs, cheap first), else of any lane;
    loading runs wait for the iso state."""
    lanes = [list(x) for x in lanes]
    cv = threading.Condition()

    def take(k):
        with cv:
            while True:
                if not any(lanes):
                    return None
                for lane in lanes[k % len(lanes):] + lanes[:k % len(lanes)]:
                    for j, r in enumerate(lane):
                        if not r.needs_iso or iso_ready():
                            return lane.pop(j)
                cv.wait(timeout=5)

    def worker(k):
        while (r := take(k)) is not None:
            try:
                execute(r, args, log)
            finally:
                with cv:
                    cv.notify_all()

    ts = [threading.Thread(target=worker, args=(k,)) for k in range(args.jobs)]
    for t in ts:
        t.start()
    for t in ts:
        t.join()


# --- results ----------------------------------------------------------------------------
def read_result(run):
    d = run.dir
    if (d / "failed.json").exists() and not (d / "summary.json").exists():
        f = json.loads((d / "failed.json").read_text())
        return dict(failed=True, why=(f.get("log_tail") or [""])[-1])
    if not (d / "summary.json").exists():
        return None
    s = json.loads((d / "summary.json").read_text())
    meta = json.loads((d / "meta.json").read_text()) if (d / "meta.json").exists() else {}
    rows = []
    with open(d / "out" / "timeseries.csv") as f:
        header = None
        for line in f:
            if line.startswith("#"):
                continue
            if header is None:
                header = line.strip().split(",")
                continue
            v = line.strip().split(",")
            if v[0] == "biaxial":
                rows.append([float(x) for x in v[1:]])
    cols = {h: k for k, h in enumerate(header[1:])}
    a = np.array(rows)
    eps, q = a[:, cols["eps11"]], a[:, cols["q_over_s0"]]
    first_step = a[0, cols["step"]] - 1      # the first row is written one step into loading
    load_steps = int(s["steps"] - first_step)
    return dict(failed=False, summary=s, eps=eps, q=q, e=a[:, cols["e"]], z=a[:, cols["z"]],
                ke=float(np.mean(a[:, cols["ke"]])),
                qg=np.interp(GRID, eps, q), steps=int(s["steps"]), load_steps=load_steps,
                ps_load=load_steps * s["particles"], ps_total=int(s["steps"]) * s["particles"],
                wall=s["wall_seconds"], load=(meta.get("load_start", float("nan")), meta.get("load_end", float("nan"))),
                peak_q=s["peak"]["q_over_s0"], peak_eps=s["peak"]["eps11"], final_e=s["final"]["e"],
                final_z=s["final"]["z"], iso_e=s["iso"]["e"], iso_z=s["iso"]["z"],
                ctrl=s.get("control", {}).get("lateral_stress_error_max", float("nan")),
                residual=s["residual"]["q_over_s0"])


def errors(r, ref):
    dq = r["qg"] - ref["qg"]
    pre = GRID <= E_PRE + 1e-12
    return dict(rms_pre=float(np.sqrt(np.mean(dq[pre] ** 2))), rms_all=float(np.sqrt(np.mean(dq ** 2))),
                max_all=float(np.max(np.abs(dq))), d_peak_q=r["peak_q"] - ref["peak_q"],
                d_peak_eps=100 * (r["peak_eps"] - ref["peak_eps"]), d_e=r["final_e"] - ref["final_e"],
                d_z=r["final_z"] - ref["final_z"], ke_ratio=r["ke"] / ref["ke"] if ref["ke"] > 0 else float("nan"))


# --- report -----------------------------------------------------------------------------
def unstable_run(er):
    """A run the app's blow-up check (overlap > a radius) did not stop but whose integration is
    unstable: mean kinetic energy ten times the reference's at the same I, or a curve that is not
    the reference's even before the peak."""
    return (er["ke_ratio"] > 10 and er["rms_pre"] > 0.1) or er["rms_pre"] > 0.5


def g3(x):
    if x is None or (isinstance(x, float) and math.isnan(x)):
        return "-"
    return f"{x:.3g}"


def sgn(x, nd=3):
    return f"{x:+.{nd}g}" if x is not None else "-"


def choice_label(p, vary):
    keys = vary if isinstance(vary, tuple) else (vary,)
    names = dict(dt="dt_fraction", integrator="integrator", real="real", skin="skin", sort="sort_every", I="I",
                 zeta="zeta")
    return ", ".join(f"{p[k]:g}" if isinstance(p[k], float) else str(p[k]) for k in keys) if keys else ""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--work", default=str(ROOT / "build" / "accuracy"), help="work folder (default build/accuracy)")
    ap.add_argument("--jobs", type=int, default=2, help="runs at a time (default 2)")
    ap.add_argument("--threads", type=int, default=1, help="threads per run (default 1)")
    ap.add_argument("--nice", type=int, default=10, help="nice level of the runs (default 10)")
    ap.add_argument("--tier", type=int, default=1, help="1: the committed grid; 2: add the expensive points")
    ap.add_argument("--report-only", action="store_true", help="no runs; tables and figures from what exists")
    ap.add_argument("--retry-failed", action="store_true", help="rerun runs recorded as failed")
    ap.add_argument("--only", default="", help="comma-separated factor keys (and 'size') to run; default all")
    args = ap.parse_args()
    work = Path(args.work)
    (work / "runs").mkdir(parents=True, exist_ok=True)
    logf = open(work / "study.log", "a")
    lk = threading.Lock()

    def log(msg):
        line = f"{datetime.datetime.utcnow():%H:%M:%S} {msg}"
        with lk:
            print(line, flush=True)
            logf.write(line + "\n")
            logf.flush()

    prep = size_run(2500, 1, prep=True)
    prep.scene = base_scene()          # scenes/quick.toml unchanged, apart from the curve resolution
    prep.scene["biaxial"]["output_strain"] = OUTPUT_STRAIN
    prep.scene["output"] = dict(progress_seconds=60.0)
    prep.dir = work / "runs" / prep.name
    iso_dir = prep.dir / "out" / "state" / "iso"

    only = set(filter(None, args.only.split(",")))
    factors = [f for f in FACTORS if f["tier"] <= args.tier]
    runs, seen = [prep], {prep.name}

    def add(r):
        if r.name not in seen:
            seen.add(r.name)
            r.dir = work / "runs" / r.name
            runs.append(r)
        return next(x for x in runs if x.name == r.name)

    load_runs = {}
    for f in factors:
        ps = list(f["runs"])
        if f["ref"] is not None:
            ps.append(f["ref"])
        if f["key"] in PAIR_REF:
            ps += [PAIR_REF[f["key"]](p) for p in f["runs"]]
        for p in ps:
            r = load_run(p, iso_dir)
            if not only or f["key"] in only:
                load_runs[r.name] = add(r)
            else:
                r.dir = work / "runs" / r.name
                load_runs.setdefault(r.name, r)
    merged = {}
    for n, seeds in SIZES + (SIZES_TIER2 if args.tier >= 2 else []):
        merged.setdefault(n, []).extend(seeds)
    sizes = sorted(merged.items())
    size_runs = {}
    for n, seeds in sizes:
        for s in seeds:
            r = prep if (n, s) == (2500, 1) else size_run(n, s)
            if r is not prep and (not only or "size" in only):
                r = add(r)
            r.dir = work / "runs" / r.name
            size_runs[(n, s)] = r

    if not args.report_only:
        # Lane 0: the preparation, then the sample sizes, small first; lane 1: the loading runs,
        # cheap first (cost ~ 1 / (dt I)).
        sizes_lane = [prep] + sorted((r for r in runs[1:] if r.kind == "size"), key=lambda r: (r.n, r.seed))
        load_lane = sorted((r for r in runs if r.kind == "load"), key=lambda r: 1 / (r.params["dt"] * r.params["I"]))
        log(f"{len(runs)} runs in {work}")
        schedule([sizes_lane, load_lane], args, lambda: (prep.dir / "summary.json").exists(), log)

    make_report(args, factors, load_runs, size_runs, sizes, prep, iso_dir, work)


def make_report(args, factors, load_runs, size_runs, sizes, prep, iso_dir, work):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    res = {}

    def R(p):
        name = load_name(p)
        if name not in res:
            res[name] = read_result(load_runs[name]) if name in load_runs else None
        return res[name]

    docs = ROOT / "docs"
    figdir = docs / "accuracy"
    figdir.mkdir(parents=True, exist_ok=True)
    md = []
    w = md.append
    now = datetime.datetime.utcnow()
    # Machine and load, from the run metadata.
    metas = []
    for r in list(load_runs.values()) + list(size_runs.values()):
        m = r.dir / "meta.json"
        if m.exists():
            metas.append(json.loads(m.read_text()))
    loads = [x for m in metas for x in (m.get("load_start"), m.get("load_end")) if x is not None]
    dates = sorted(m["start"] for m in metas)
    cpu = "unknown CPU"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    total_wall = sum(m.get("wall", 0) for m in metas)

    w("# Speed against accuracy, measured\n")
    w("Generated by `bash perf/accuracy/run.sh` (driver `perf/accuracy/study.py`; runs in "
      "`build/accuracy/runs/`, resumable; `--report-only` rewrites this page and the figures from "
      "existing runs). Do not edit by hand: the prose with numbers is written by the script.\n")
    w(f"Machine: {cpu}, {os.cpu_count()} cores, shared with other jobs; each run `nice -n {args.nice}`, "
      f"`--threads {args.threads}`, {args.jobs} runs at a time. Runs from {dates[0][:16] if dates else '-'} to "
      f"{dates[-1][:16] if dates else '-'} UTC, {len(metas)} runs, {total_wall / 60:.0f} min of run wall time in all; "
      f"1-minute load average at the runs' starts and ends {min(loads) if loads else 0:.1f} to "
      f"{max(loads) if loads else 0:.1f}. Wall seconds are therefore noisy (other agents were building "
      "and benchmarking); particle-steps (steps x particles, deterministic) are the primary cost.\n")

    w("## Method\n")
    w("- Scene: `scenes/quick.toml` (2,500 disks, r_max/r_min = 5/3, kappa = 1000, kn/kt = 1, mu = 0.5, "
      "F0 = <d> sigma0, loading to eps11 = 4 %). Its defaults: " +
      ", ".join(f"{k} = {v}" for k, v in DEFAULT.items()) + " (dt as `[numerics] dt_fraction` of the contact "
      "time `pi sqrt(m_eff,min/kn)`).")
    w("- The quick scene is run once as it is; its `state/iso` (after compression and cohesive "
      "re-equilibration) is the start of every loading-stage run (`[start] from_state`), so the loading "
      "choices are compared on one identical sample. Sample-size runs prepare their own sample per seed.")
    w("- One factor at a time around the defaults. Curves `q/sigma0(eps11)` are interpolated on a common "
      f"grid (0 to {100 * E_MAX:g} %, step 0.01 %; rows every {100 * OUTPUT_STRAIN:g} %). Errors against the "
      f"factor's reference: RMS difference of q/sigma0 on [0, {100 * E_PRE:g} %] (elastic rise and peak) and "
      f"on [0, {100 * E_MAX:g} %] (whole curve), the maximum difference, peak q/sigma0 and peak strain, "
      "void ratio e and coordination z at 4 %.")
    w("- Dense cohesive packings are chaotic: after the peak, where cohesive contacts break and a band "
      "forms, any perturbation (a rounding difference) grows to a different post-peak path. The *noise floor* "
      "table measures this: dt changed by 1 % (a negligible truncation change) gives curves as far apart as "
      "any two statistically equivalent runs. An error at or below that floor is not a measurable error of the "
      "choice. The sample-to-sample spread (seeds) at the same size is the physical yardstick.\n")

    # --- per-factor tables ----------------------------------------------------------
    series = {}  # factor key -> list of (cost, err dict, label)

    def table(f):
        w(f"## {f['title']}\n")
        refp = f["ref"]
        if refp is not None:
            w(f"Reference: {load_name(refp)}.\n")
        else:
            w("Each run against the run that differs from it only in the factor ("
              + ("double precision" if f["key"] == "precision" else "dt_fraction / 1.01") + ").\n")
        w(f"| {f['label']} | loading steps | particle-steps | wall s | RMS dq 0-1 % | RMS dq 0-4 % | max dq | "
          "d peak q | d peak eps11 (%) | d e(4 %) | d z(4 %) | KE / ref KE | peak q | peak eps11 (%) | e(4 %) | z(4 %) |")
        w("|" + " --- |" * 16)
        pts = []
        for p in f["runs"] + ([refp] if refp is not None and refp not in f["runs"] else []):
            r = R(p)
            lab = choice_label(p, f["vary"])
            rp = refp if refp is not None else PAIR_REF[f["key"]](p)
            ref = R(rp)
            if r is None:
                w(f"| {lab} | not run |" + " |" * 14)
                continue
            if r["failed"]:
                w(f"| {lab} | failed: {r['why'][:90].replace('|', '/')} |" + " |" * 14)
                continue
            is_ref = load_name(p) == load_name(rp)
            if ref is None or ref["failed"]:
                er = None
            else:
                er = errors(r, ref)
            unstable = er is not None and not is_ref and unstable_run(er)
            cols = [lab + (" (ref)" if is_ref else "") + (" **unstable**" if unstable else ""), str(r["load_steps"]),
                    f"{r['ps_load']:.3g}", f"{r['wall']:.0f}"]
            if er is None or is_ref:
                cols += ["-"] * 8
            else:
                cols += [g3(er["rms_pre"]), g3(er["rms_all"]), g3(er["max_all"]), sgn(er["d_peak_q"]),
                         sgn(er["d_peak_eps"]), sgn(er["d_e"]), sgn(er["d_z"]), g3(er["ke_ratio"])]
                pts.append((r["ps_load"], er, lab, p))
            cols += [f"{r['peak_q']:.3f}", f"{100 * r['peak_eps']:.3f}", f"{r['final_e']:.4f}", f"{r['final_z']:.3f}"]
            w("| " + " | ".join(cols) + " |")
        w("")
        series[f["key"]] = pts
        return pts

    for f in factors:
        table(f)

    # --- sample size ------------------------------------------------------------------
    w("## Sample size (REV) and seeds\n")
    w("Each seed is its own sample (radii, shaking velocities), prepared and loaded at the quick "
      "scene's settings. Mean and standard deviation (sample std, ddof = 1) between seeds; the curve "
      "spread is the RMS over eps11 of the between-seed std of q/sigma0. Cost per run includes the "
      "preparation.\n")
    w("| n | seeds | particle-steps per run | of which loading | wall s per run | iso e | iso z | peak q | "
      "peak eps11 (%) | e(4 %) | z(4 %) | residual q | curve std 0-1 % | curve std 0-4 % |")
    w("|" + " --- |" * 14)
    size_stats = {}
    for n, seeds in sizes:
        rs = [read_result(size_runs[(n, s)]) for s in seeds]
        rs = [x for x in rs if x and not x["failed"]]
        if not rs:
            w(f"| {n} | not run |" + " |" * 12)
            continue

        def ms(key, scale=1.0, nd=3):
            v = np.array([x[key] for x in rs]) * scale
            sd = v.std(ddof=1) if len(v) > 1 else float("nan")
            return f"{v.mean():.{nd}f} +/- {sd:.{nd}f}" if len(v) > 1 else f"{v.mean():.{nd}f}", sd
        qs = np.array([x["qg"] for x in rs])
        cs = qs.std(axis=0, ddof=1) if len(rs) > 1 else np.full(GRID.shape, np.nan)
        pre = GRID <= E_PRE + 1e-12
        c_pre, c_all = float(np.sqrt(np.mean(cs[pre] ** 2))), float(np.sqrt(np.mean(cs ** 2)))
        cells = [str(n), str(len(rs)), f"{np.mean([x['ps_total'] for x in rs]):.3g}",
                 f"{np.mean([x['ps_load'] for x in rs]):.3g}", f"{np.mean([x['wall'] for x in rs]):.0f}"]
        stats = {}
        for key, scale, nd in (("iso_e", 1, 4), ("iso_z", 1, 3), ("peak_q", 1, 3), ("peak_eps", 100, 3),
                               ("final_e", 1, 4), ("final_z", 1, 3), ("residual", 1, 3)):
            txt, sd = ms(key, scale, nd)
            cells.append(txt)
            stats[key] = (float(np.mean([x[key] for x in rs]) * scale), sd)
        cells += [g3(c_pre), g3(c_all)]
        w("| " + " | ".join(cells) + " |")
        size_stats[n] = dict(stats=stats, c_pre=c_pre, c_all=c_all, ps=float(np.mean([x["ps_total"] for x in rs])),
                             ps_load=float(np.mean([x["ps_load"] for x in rs])), k=len(rs),
                             curves=qs)
    w("")

    # --- figures --------------------------------------------------------------------------
    fig, axs = plt.subplots(1, 2, figsize=(13, 5.2))
    styles = dict(dt_gear=("o-", "C0"), dt_verlet=("s-", "C1"), precision=("^", "C2"), noise=("x", "k"),
                  skin=("d", "C4"), I=("v-", "C3"), zeta=("P", "C5"), I_low=("v--", "C6"), dt_at_Iref=("o--", "C7"))
    names = dict(dt_gear="dt, Gear", dt_verlet="dt, Verlet", precision="float vs double", noise="noise (dt x 1.01)",
                 skin="skin / sort_every", I="inertial number I", zeta="zeta (vs I = 1e-4)",
                 I_low="I (vs I = 1e-5)", dt_at_Iref="dt at I = 1e-4")
    for ax, key, what in ((axs[0], "rms_pre", "RMS of q/sigma0 difference, eps11 in [0, 1 %]"),
                          (axs[1], "rms_all", "RMS of q/sigma0 difference, eps11 in [0, 4 %]")):
        for fk, pts in series.items():
            pts = [x for x in pts if x[1][key] > 0]
            if not pts:
                continue
            mk, col = styles.get(fk, ("o", None))
            pts.sort(key=lambda x: x[0])
            ax.plot([x[0] for x in pts], [x[1][key] for x in pts], mk, color=col, label=names.get(fk, fk), ms=7)
            for c, er, lab, p in pts:
                ax.annotate(lab.split(",")[0] if fk not in ("zeta", "precision", "skin") else lab, (c, er[key]),
                            fontsize=6.5, xytext=(3, 3), textcoords="offset points", color=col)
        if size_stats:
            ns = sorted(size_stats)
            ax.plot([size_stats[n]["ps"] for n in ns], [size_stats[n]["c_pre" if key == "rms_pre" else "c_all"]
                                                          for n in ns], "*-", color="C8", ms=10,
                    label="seed spread (std), sample size")
            for n in ns:
                ax.annotate(f"n={n}", (size_stats[n]["ps"], size_stats[n]["c_pre" if key == "rms_pre" else "c_all"]),
                            fontsize=6.5, xytext=(3, -9), textcoords="offset points", color="C8")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_xlabel("cost: particle-steps (loading stage; sample sizes: whole run)")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
    axs[0].legend(fontsize=7.5, loc="best")
    fig.suptitle("Cost against error, quick biaxial scene (2,500 disks unless n is given)")
    fig.tight_layout()
    fig.savefig(figdir / "cost_error.png", dpi=130)
    plt.close(fig)

    # Curves per factor.
    keys = [f for f in factors if f["key"] not in ("noise",)]
    ncol = 3
    nrow = (len(keys) + 1 + ncol - 1) // ncol
    fig, axs = plt.subplots(nrow, ncol, figsize=(15, 4.0 * nrow), squeeze=False)
    for ax, f in zip(axs.flat, keys):
        ps = f["runs"] + ([f["ref"]] if f["ref"] is not None and f["ref"] not in f["runs"] else [])
        if f["key"] in PAIR_REF:
            ps = [x for p in f["runs"] for x in (p, PAIR_REF[f["key"]](p))]
        for p in ps:
            r = R(p)
            if r and not r["failed"]:
                lab = load_name(p).replace("load-", "") if f["key"] in PAIR_REF else choice_label(p, f["vary"])
                ax.plot(100 * r["eps"], r["q"], lw=1.6 if f["ref"] == p else 1.0,
                        label=lab + (" (ref)" if f["ref"] == p else ""))
        ax.set_title(f["title"], fontsize=10)
        ax.set_xlabel("eps11 (%)")
        ax.set_ylabel("q / sigma0")
        ax.legend(fontsize=6.5)
        ax.grid(alpha=0.3)
    ax = axs.flat[len(keys)]
    for k, n in enumerate(sorted(size_stats)):
        for j, q in enumerate(size_stats[n]["curves"]):
            ax.plot(100 * GRID, q, color=f"C{k}", lw=0.9, label=f"n = {n}" if j == 0 else None)
    ax.set_title("Sample size, seeds", fontsize=10)
    ax.set_xlabel("eps11 (%)")
    ax.set_ylabel("q / sigma0")
    ax.legend(fontsize=7)
    ax.grid(alpha=0.3)
    for ax in list(axs.flat)[len(keys) + 1:]:
        ax.axis("off")
    fig.tight_layout()
    fig.savefig(figdir / "curves.png", dpi=110)
    plt.close(fig)

    w("## Cost against error\n")
    w("![cost against error](accuracy/cost_error.png)\n")
    w("Left: error on the rise and peak (eps11 <= 1 %); right: whole curve to 4 %. Crosses: the noise "
      "floor (dt x 1.01); stars: between-seed std at each sample size (cost of one whole run). "
      "Reference runs (zero error) are not drawn.\n")
    w("![curves](accuracy/curves.png)\n")

    # --- defaults ----------------------------------------------------------------------------
    w(defaults_text(R, size_stats))
    (docs / "accuracy.md").write_text("\n".join(md) + "\n")
    # Machine-readable numbers for later use.
    out = {}
    for f in factors:
        out[f["key"]] = [dict(choice=choice_label(p, f["vary"]), ps=c, **er) for c, er, lab, p in series.get(f["key"], [])]
    out["size"] = {str(n): dict(c_pre=v["c_pre"], c_all=v["c_all"], ps=v["ps"], stats=v["stats"])
                   for n, v in size_stats.items()}
    (figdir / "results.json").write_text(json.dumps(out, indent=1, default=float))
    print(f"wrote {docs / 'accuracy.md'}, {figdir}/cost_error.png, curves.png, results.json")


def defaults_text(R, size_stats):
    """The defaults section: the rule and its outcome for each choice, numbers from the runs."""
    L = []
    w = L.append
    w("## Defaults chosen from the data\n")
    ref = R(REF_NUM)
    floor = [errors(R(P(dt=0.101)), R(P())) if R(P(dt=0.101)) and R(P()) and not R(P(dt=0.101))["failed"] else None,
             errors(R(P(dt=0.0101)), ref) if R(P(dt=0.0101)) and ref and not R(P(dt=0.0101))["failed"] else None]
    floor = [x for x in floor if x]
    if not ref or not floor:
        w("(incomplete: the reference or noise-floor runs are missing)\n")
        return "\n".join(L)
    f_pre = max(x["rms_pre"] for x in floor)
    f_all = max(x["rms_all"] for x in floor)
    f_pk = max(abs(x["d_peak_q"]) for x in floor)
    spread = size_stats.get(2500)
    s_pre = spread["c_pre"] if spread else float("nan")
    s_all = spread["c_all"] if spread else float("nan")
    s_pk = spread["stats"]["peak_q"][1] if spread else float("nan")
    w(f"Yardsticks: the noise floor (dt x 1.01) is RMS dq = {f_pre:.3g} on [0, 1 %] and {f_all:.3g} on "
      f"[0, 4 %], |d peak q| up to {f_pk:.3g}; the between-seed std at n = 2,500 is {s_pre:.3g} on [0, 1 %], "
      f"{s_all:.3g} on [0, 4 %] and {s_pk:.3g} in peak q. Rule: a choice is *accurate enough* when its error on "
      "[0, 1 %] is at most twice the noise floor and its whole-curve error and peak error are below half the "
      "between-seed spread at the quick scene's size; among those the cheapest is chosen.\n")

    def ok(p, refr):
        r = R(p)
        if not r or r["failed"] or not refr:
            return None
        e = errors(r, refr)
        good = e["rms_pre"] <= 2 * max(f_pre, 1e-12) and e["rms_all"] <= 0.5 * s_all and abs(e["d_peak_q"]) <= 0.5 * s_pk
        return good, e, r

    lines = []
    for integ, dts in (("gear", (0.3, 0.2, 0.1, 0.05, 0.02)), ("verlet", (0.3, 0.2, 0.1, 0.05, 0.02))):
        best = None
        for dt in dts:
            o = ok(P(dt=dt, integrator=integ), ref)
            if o and o[0]:
                best = (dt, o)
                break
        if best:
            dt, (g, e, r) = best
            lines.append((integ, dt, e, r))
            w(f"- {integ}: largest accurate-enough dt_fraction = {dt:g} (RMS dq {e['rms_pre']:.3g} / "
              f"{e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}, {r['ps_load']:.3g} particle-steps, "
              f"{r['wall']:.0f} s).")
        else:
            w(f"- {integ}: no tested dt_fraction met the rule.")
    w("")
    return "\n".join(L)


if __name__ == "__main__":
    main()
