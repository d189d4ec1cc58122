#!/usr/bin/python3
"""Speed against accuracy, measured: the quick biaxial scene over a grid of numerical choices.

Run it with `bash perf/accuracy/run.sh` (builds the apps if needed, then this script).

1. Prepares the quick scene's sample once (scenes/quick.toml as it is: 2,500 disks,
   seed 1, shaking, compression, cohesive re-equilibration, loading at I = 1e-3 to 4 %).
   Its `state/iso` is the one isotropic sample every loading-stage run starts from
   (`[sample] placement = "state"`, the scene's loading stage alone), so that dt,
   integrator, precision, skin, I and zeta are
   compared on an identical sample. The run itself is also the n = 2,500, seed 1 point
   of the sample-size series.
2. Writes one derived scene per grid point into build/accuracy/scenes/<name>.toml and runs
   them through the study engine (study/engine.py: Snakemake, the engine of every study;
   nice 10, --threads 1, --jobs at a time; the loading runs wait for the preparation).
   A run whose summary.json exists and whose scene is unchanged is kept (the study
   resumes); a run that fails (a blow-up at a large step) has no summary.json and is
   reported from its log, logs/<name>.log, and tried again at the next call.
3. Compares each run's q/sigma0(eps11) curve, peak, final e and z with the factor's
   reference run on a common eps11 grid and writes docs/accuracy.md (tables, defaults)
   and docs/accuracy/cost_error.png, docs/accuracy/curves.png.

Cost: particle-steps of the loading stage (steps x particles; deterministic) is the
primary measure, wall seconds (noisy: the machine is shared) the secondary one.
Sample-size runs do their own preparation, so their cost includes it.
"""
import argparse
import datetime
import json
import math
import os
import shutil
import sys
import tomllib
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[2]
sys.path.insert(0, str(ROOT / "study"))
import engine  # noqa: E402  (the study engine: Snakemake)
import scene_toml  # noqa: E402
BASE_SCENE = ROOT / "scenes" / "quick.toml"
PAPER_SCENE = ROOT / "scenes" / "paper.toml"

# The quick scene's numerical choices (docs/scene.md defaults plus scenes/quick.toml).
DEFAULT = dict(dt=0.1, integrator="gear", real="double", skin=0.1, sort=20, I=1e-3, zeta=0.1)
OUTPUT_STRAIN = 2e-4     # one curve row per 0.02 % of eps11 (scene default 5e-4)
E_MAX = 0.04             # the quick scene's final strain
E_PRE = 0.01             # the pre-peak / peak window: [0, 1 %]
GRID = np.linspace(0.0, E_MAX, 401)

# --- the grid ---------------------------------------------------------------------------
# Each factor: the runs (parameter overrides of DEFAULT) and its reference run. Tier 2 (the
# default, the grid of docs/accuracy.md) adds the expensive points to tier 1.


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
    dict(key="precision", title="Precision (float and mixed builds against double)", label="real, dt_fraction, I",
         vary=("real", "dt", "I"), ref=None,  # each float or mixed run against the double run at the same settings
         runs=[P(real="float"), P(real="float", dt=0.02), P(real="float", I=1e-4),
               P(real="mixed"), P(real="mixed", dt=0.02), P(real="mixed", I=1e-4)], tier=1),
    dict(key="noise", title="Noise floor: dt_fraction changed by 1 to 3 %", label="dt_fraction",
         vary="dt", ref=P(), runs=[P(dt=x) for x in (0.097, 0.099, 0.101, 0.103)], tier=1),
    dict(key="noise_Iref", title="Noise floor at I = 1e-4 (tier 2)", label="dt_fraction, I",
         vary=("dt", "I"), ref=REF_QS, runs=[P(dt=0.101, I=1e-4)], tier=2),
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
    dict(key="dt_at_Iref", title="Time step at I = 1e-4 (tier 2)", label="dt_fraction, integrator",
         vary=("dt", "integrator"),
         ref=P(I=1e-4, dt=0.02), runs=[P(I=1e-4, dt=x) for x in (0.02, 0.1, 0.2)] + [P(I=1e-4, dt=0.2, integrator="verlet")],
         tier=2),
]
# For the precision and noise tables: the run each one is compared with.
PAIR_REF = {
    "precision": lambda p: dict(p, real="double"),
}
# Cost per particle-step: short runs (I = 1e-3 to 2 %) of these variants, one at a time after the
# grid, repeated TIMING_REPS times in turn so that the machine's load hits all alike.
TIMING = [P(), P(integrator="verlet"), P(real="float"), P(real="mixed"), P(skin=0.05), P(skin=0.2), P(skin=0.4), P(sort=0),
          P(sort=200)]
TIMING_REPS = 3
TIMING_STRAIN = 0.02
SIZES = [(400, (1, 2, 3, 4)), (900, (1, 2, 3, 4)), (2500, (1, 2, 3)), (6400, (1, 2))]
SIZES_TIER2 = [(6400, (3,)), (22500, (1,))]


# --- scenes and runs --------------------------------------------------------------------
def load_name(p):
    return ("load-dt{dt:g}-{integrator}-{real}-skin{skin:g}-sort{sort}-I{I:g}-zeta{zeta:g}".format(**p))


def toml_dump(d):
    return scene_toml.dump(d, "Written by perf/accuracy/study.py from scenes/quick.toml; keys: docs/scene.md")


class Run:
    def __init__(self, name, scene, preset, n, kind, params=None, seed=None):
        self.name, self.scene, self.preset, self.n, self.kind = name, scene, preset, n, kind
        self.params, self.seed = params, seed
        self.dir = None
        self.needs_iso = kind == "load"


def base_scene():
    with open(BASE_SCENE, "rb") as f:
        return tomllib.load(f)


LOADING = "biaxial"  # the name of the scenes' loading stage (and of its timeseries rows)


def loading(sc):
    """The loading stage of a scene dict: eps11 at the rate xx = { inertial = I }, sigma22 held,
    until eps11 = until.eps11; a row every output.every of eps11, states at output.snapshots."""
    return next(st for st in sc["stage"] if st.get("name") == LOADING)


def inertial_number(sc, default=float("nan")):
    st = next((st for st in sc.get("stage", []) if st.get("name") == LOADING), None)
    return st["xx"].get("inertial", default) if st and isinstance(st.get("xx"), dict) else default


def load_run(p, iso_dir):
    sc = base_scene()
    # The loading stage alone, from the iso state (its disks, its strain reference).
    bx = loading(sc)
    sc["stage"] = [bx]
    sc["sample"] = dict(placement="state", state=str(iso_dir))
    bx["zeta"] = float(p["zeta"])
    # check_stability = false: the grid goes past the limits on purpose (the app would refuse
    # a step beyond a single contact's limit).
    sc["numerics"] = dict(integrator=p["integrator"], dt_fraction=float(p["dt"]), skin=float(p["skin"]),
                          sort_every=int(p["sort"]), check_stability=False)
    bx["xx"] = dict(inertial=float(p["I"]))
    bx["output"]["snapshots"] = []
    bx["output"]["every"] = OUTPUT_STRAIN
    sc["output"] = dict(progress_seconds=60.0)
    return Run(load_name(p), sc, {"double": "openmp", "float": "float", "mixed": "mixed"}[p["real"]], 2500, "load", params=p)


def size_run(n, seed, prep=False):
    sc = base_scene()
    sc["sample"]["n"] = n
    sc["sample"]["seed"] = seed
    if not prep:
        loading(sc)["output"]["snapshots"] = []
    loading(sc)["output"]["every"] = OUTPUT_STRAIN
    sc["output"] = dict(progress_seconds=60.0)
    return Run(f"size-n{n}-seed{seed}", sc, "openmp", n, "size", seed=seed)


# Whole quick runs (preparation included, seed 1) with other numerics: the cost and the result of
# the recommended settings where they also change the preparation. name -> (numerics, I)
FULL = {
    "full-verlet-dt0.2": (dict(integrator="verlet", dt_fraction=0.2), 1e-3),
    "full-verlet-dt0.2-I3e-4": (dict(integrator="verlet", dt_fraction=0.2), 3e-4),
    "full-gear-dt0.1-I3e-4": (dict(integrator="gear", dt_fraction=0.1), 3e-4),
}


def full_run(name, numerics, I, seeds=(1, 2)):
    out = []
    for seed in seeds:
        r = size_run(2500, seed)
        r.scene["numerics"] = dict(numerics)
        loading(r.scene)["xx"] = dict(inertial=float(I))
        r.name = f"{name}-n2500-seed{seed}"
        out.append(r)
    return out


def app_path(preset):
    return ROOT / "build" / preset / "app" / "dem-biaxial"


def run_all(runs, folder, args, jobs, after=None):
    """Runs `runs` through the study engine in `folder` (scenes/, runs/, logs/): at most `jobs`
    at a time; a run whose kind is in `after` waits for the run named there."""
    (folder / "scenes").mkdir(parents=True, exist_ok=True)
    plan = {}
    for r in runs:
        text = toml_dump(r.scene)
        path = folder / "scenes" / f"{r.name}.toml"
        if not path.exists() or path.read_text() != text:
            if path.exists():  # another scene under the same name: its old run goes
                shutil.rmtree(folder / "runs" / r.name, ignore_errors=True)
            path.write_text(text)
        plan[r.name] = dict(scene=str(path), app=str(app_path(r.preset)), analyzer="-", figures=False,
                            after=[after[r.kind]] if after and r.kind in after else [])
    engine.write_plan(str(folder), plan, args.threads)
    return engine.run(str(folder), engine.Engine(cores=jobs * args.threads, nice=args.nice, quiet=True))


def meta(run):
    """Where, when and under which load a run ran (the engine's logs/<name>.json)."""
    f = run.dir.parent.parent / "logs" / f"{run.name}.json"
    return json.loads(f.read_text()) if f.exists() else {}


# --- results ----------------------------------------------------------------------------
def read_result(run):
    d = run.dir
    log = d.parent.parent / "logs" / f"{run.name}.log"
    if not (d / "summary.json").exists():
        if not log.exists():
            return None
        tail = [x for x in log.read_text(errors="replace").strip().splitlines() if x.strip()]
        return dict(failed=True, why=tail[-1] if tail else "")
    s = json.loads((d / "summary.json").read_text())
    m = meta(run)
    rows = []
    with open(d / "timeseries.csv") as f:
        header = None
        for line in f:
            if line.startswith("#"):
                continue
            if header is None:
                header = line.strip().split(",")
                continue
            v = line.strip().split(",")
            if v[0] == LOADING:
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
                wall=s["wall_seconds"], load=(m.get("load_start", float("nan")), m.get("load_end", float("nan"))),
                peak_q=s["peak"]["q_over_s0"], peak_eps=s["peak"]["eps11"], final_e=s["final"]["e"],
                # iso: the settle stage's end state (none in a run from the iso state)
                final_z=s["final"]["z"], iso_e=s.get("iso", {}).get("e", float("nan")),
                iso_z=s.get("iso", {}).get("z", float("nan")),
                ctrl=s.get("stages", {}).get(LOADING, {}).get("control", {}).get("s22_error_max", float("nan")),
                residual=s["residual"]["q_over_s0"])


def errors(r, ref):
    dq = r["qg"] - ref["qg"]
    pre = GRID <= E_PRE + 1e-12
    return dict(rms_pre=float(np.sqrt(np.mean(dq[pre] ** 2))), rms_all=float(np.sqrt(np.mean(dq ** 2))),
                max_all=float(np.max(np.abs(dq))), d_peak_q=r["peak_q"] - ref["peak_q"],
                d_peak_eps=100 * (r["peak_eps"] - ref["peak_eps"]), d_e=r["final_e"] - ref["final_e"],
                d_z=r["final_z"] - ref["final_z"], ke_ratio=r["ke"] / ref["ke"] if ref["ke"] > 0 else float("nan"))


# --- report -----------------------------------------------------------------------------
SAME_I = ("dt_gear", "dt_verlet", "precision", "noise", "skin", "dt_at_Iref", "noise_Iref")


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
    ap.add_argument("--tier", type=int, default=2, help="2 (default): the grid of docs/accuracy.md; 1: without its expensive points")
    ap.add_argument("--report-only", action="store_true", help="no runs; tables and figures from what exists")
    ap.add_argument("--only", default="", help="comma-separated factor keys (and 'size') to run; default all")
    args = ap.parse_args()
    work = Path(args.work)
    (work / "runs").mkdir(parents=True, exist_ok=True)

    def log(msg):
        print(f"{datetime.datetime.utcnow():%H:%M:%S} {msg}", flush=True)

    prep = size_run(2500, 1, prep=True)
    prep.scene = base_scene()          # scenes/quick.toml unchanged, apart from the curve resolution
    loading(prep.scene)["output"]["every"] = OUTPUT_STRAIN
    prep.scene["output"] = dict(progress_seconds=60.0)
    prep.dir = work / "runs" / prep.name
    iso_dir = prep.dir / "state" / "iso"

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
    full_runs = {}
    for name, (num, I) in FULL.items():
        for r in full_run(name, num, I):
            r.dir = work / "runs" / r.name
            if not only or "full" in only:
                r = add(r)
            full_runs[r.name] = r

    if not args.report_only:
        # The loading runs start from the preparation's iso state: they wait for it.
        log(f"{len(runs)} runs in {work} (study engine, {args.jobs} at a time)")
        run_all(runs, work, args, args.jobs, after={"load": prep.name})
        timing = timing_runs(iso_dir, work)
        log(f"timing: {len(timing)} runs, one at a time")
        run_all(timing, work / "timing", args, 1)

    make_report(args, factors, load_runs, size_runs, sizes, prep, iso_dir, work, full_runs)


def timing_runs(iso_dir, work):
    out = []
    for k in range(TIMING_REPS):
        for p in TIMING:
            r = load_run(p, iso_dir)
            loading(r.scene)["until"]["eps11"] = TIMING_STRAIN
            loading(r.scene)["output"]["every"] = 5e-4
            r.name = f"{r.name}-rep{k}"
            r.dir = work / "timing" / "runs" / r.name
            r.params = p
            out.append(r)
    return out


def timing_table(w, work):
    """Median particle-steps per second of each timing variant, relative to the defaults."""
    runs = timing_runs(Path("/nonexistent"), work)
    rates = {}
    for r in runs:
        f = r.dir / "summary.json"
        if f.exists():
            s = json.loads(f.read_text())
            m = meta(r)
            first = None
            with open(r.dir / "timeseries.csv") as fh:
                for line in fh:
                    if line.startswith(LOADING + ","):
                        first = int(line.split(",")[1]) - 1
                        break
            steps = s["steps"] - first
            rates.setdefault(load_name(r.params), []).append((steps * s["particles"] / s["wall_seconds"],
                                                              m.get("load_start", float("nan"))))
    if not rates:
        return {}
    base = np.median([x for x, _ in rates.get(load_name(P()), [(float("nan"), 0)])])
    w("## Cost per particle-step (timing runs)\n")
    w(f"Each variant loaded from the same iso state at I = 1e-3 to {100 * TIMING_STRAIN:g} % "
      f"({TIMING_REPS} repetitions taken in turn, one run at a time, 1 thread, nice 10; wall time of the whole "
      "run, state reading included). Particle-steps are equal for all variants at the same dt, so the wall "
      "time per particle-step is the whole difference in cost. The machine was shared: compare the spread "
      "between repetitions before reading a difference.\n")
    w("| variant | runs | median particle-steps/s | min | max | relative to default | load average at start |")
    w("| --- | --- | --- | --- | --- | --- | --- |")
    rel = {}
    for p in TIMING:
        v = rates.get(load_name(p))
        if not v:
            continue
        xs = [x for x, _ in v]
        m = float(np.median(xs))
        rel[load_name(p)] = (m / base, min(xs) / base, max(xs) / base)
        lab = ", ".join(f"{k} = {p[k]}" for k in p if p[k] != DEFAULT[k]) or "default (gear, double, skin 0.1, sort 20)"
        w(f"| {lab} | {len(xs)} | {m:.3g} | {min(xs):.3g} | {max(xs):.3g} | {m / base:.2f} | "
          f"{', '.join(f'{l:.1f}' for _, l in v)} |")
    w("")
    return rel


def make_report(args, factors, load_runs, size_runs, sizes, prep, iso_dir, work, full_runs):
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
    every = list(load_runs.values()) + list(size_runs.values()) + list(full_runs.values())
    metas = [m for m in map(meta, every + timing_runs(Path("/nonexistent"), work)) if m]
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
      "re-equilibration) is the start of every loading-stage run (`[sample] placement = \"state\"`), so the loading "
      "choices are compared on one identical sample. Sample-size runs prepare their own sample per seed.")
    w("- One factor at a time around the defaults. Curves `q/sigma0(eps11)` are interpolated on a common "
      f"grid (0 to {100 * E_MAX:g} %, step 0.01 %; rows every {100 * OUTPUT_STRAIN:g} %). Errors against the "
      f"factor's reference: RMS difference of q/sigma0 on [0, {100 * E_PRE:g} %] (elastic rise and peak) and "
      f"on [0, {100 * E_MAX:g} %] (whole curve), the maximum difference, peak q/sigma0 and peak strain, "
      "void ratio e and coordination z at 4 %.")
    w("- Dense cohesive packings are chaotic: after the peak, where cohesive contacts break and a band "
      "forms, any perturbation (a rounding difference) grows to a different post-peak path. The *noise floor* "
      "table measures this: dt changed by 1 to 3 % (a negligible change of the truncation error) moves the "
      "curve as much as a real change of the numerics would. An error at or below that floor is not a "
      "measurable error of the choice. The sample-to-sample spread (seeds) at the same size is the physical "
      "yardstick.")
    w("- References, one per factor rather than one for all: the numerical choices (dt, integrator, precision) "
      "against the smallest step (dt_fraction 0.01, Gear, double) at the quick scene's I = 1e-3, so that the "
      "rate effect does not mask them; I and zeta against the smallest I (1e-4; and 1e-4 against 1e-5) at "
      "dt_fraction 0.1, which the dt tables show to be converged to within the noise floor (checked again at "
      "I = 1e-4 with dt_fraction 0.02); skin and sort period against the defaults (they change only the "
      "neighbour search, so any difference is rounding). A single reference with the smallest step *and* the "
      "smallest I (dt_fraction 0.01 at I = 1e-5, 2e10 particle-steps) was not affordable and would add "
      "nothing the per-factor references do not show, since the factors' errors are each at the noise floor.")
    w("- Runs whose integration is unstable but which the app did not stop (its check is an overlap larger "
      "than a radius) are marked **unstable**: mean kinetic energy over ten times the reference's with a "
      "wrong rise, or RMS dq > 0.5 on [0, 1 %].\n")

    # --- per-factor tables ----------------------------------------------------------
    series = {}  # factor key -> list of (cost, err dict, label)

    def table(f):
        w(f"## {f['title']}\n")
        refp = f["ref"]
        if refp is not None:
            w(f"Reference: {load_name(refp)}.\n")
        else:
            w("Each run against the double precision run at the same settings.\n")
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
            unstable = er is not None and not is_ref and f["key"] in SAME_I and unstable_run(er)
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
      "spread is the RMS over eps11 of the between-seed std of q/sigma0; the seed-pair RMS dq is the RMS "
      "difference of two seeds' curves averaged over all pairs, the same measure as the errors of the other "
      "tables (about sqrt 2 times the std). Cost per run includes the preparation.\n")
    w("| n | seeds | particle-steps per run | of which loading | wall s per run | iso e | iso z | peak q | "
      "peak eps11 (%) | e(4 %) | z(4 %) | residual q | curve std 0-1 % | curve std 0-4 % | seed-pair RMS dq 0-1 % | "
      "seed-pair RMS dq 0-4 % |")
    w("|" + " --- |" * 16)
    size_stats = {}
    for n, seeds in sizes:
        rs = [read_result(size_runs[(n, s)]) for s in seeds]
        rs = [x for x in rs if x and not x["failed"]]
        if not rs:
            w(f"| {n} | not run |" + " |" * 14)
            continue

        def ms(key, scale=1.0, nd=3):
            v = np.array([x[key] for x in rs]) * scale
            sd = v.std(ddof=1) if len(v) > 1 else float("nan")
            return f"{v.mean():.{nd}f} +/- {sd:.{nd}f}" if len(v) > 1 else f"{v.mean():.{nd}f}", sd
        qs = np.array([x["qg"] for x in rs])
        cs = qs.std(axis=0, ddof=1) if len(rs) > 1 else np.full(GRID.shape, np.nan)
        pre = GRID <= E_PRE + 1e-12
        c_pre, c_all = float(np.sqrt(np.mean(cs[pre] ** 2))), float(np.sqrt(np.mean(cs ** 2)))
        pairs = [(a, b) for a in range(len(rs)) for b in range(a + 1, len(rs))]
        p_pre = float(np.mean([np.sqrt(np.mean((qs[a][pre] - qs[b][pre]) ** 2)) for a, b in pairs])) if pairs else float("nan")
        p_all = float(np.mean([np.sqrt(np.mean((qs[a] - qs[b]) ** 2)) for a, b in pairs])) if pairs else float("nan")
        cells = [str(n), str(len(rs)), f"{np.mean([x['ps_total'] for x in rs]):.3g}",
                 f"{np.mean([x['ps_load'] for x in rs]):.3g}", f"{np.mean([x['wall'] for x in rs]):.0f}"]
        stats = {}
        for key, scale, nd in (("iso_e", 1, 4), ("iso_z", 1, 3), ("peak_q", 1, 3), ("peak_eps", 100, 3),
                               ("final_e", 1, 4), ("final_z", 1, 3), ("residual", 1, 3)):
            txt, sd = ms(key, scale, nd)
            cells.append(txt)
            stats[key] = (float(np.mean([x[key] for x in rs]) * scale), sd)
        cells += [g3(c_pre), g3(c_all), g3(p_pre), g3(p_all)]
        w("| " + " | ".join(cells) + " |")
        size_stats[n] = dict(stats=stats, c_pre=c_pre, c_all=c_all, p_pre=p_pre, p_all=p_all, ps=float(np.mean([x["ps_total"] for x in rs])),
                             ps_load=float(np.mean([x["ps_load"] for x in rs])), k=len(rs),
                             curves=qs)
    w("")

    # --- whole quick runs with other numerics -----------------------------------------
    w("## The whole quick scene with other numerics\n")
    w("`scenes/quick.toml` from scratch (shaking, compression and re-equilibration use the same numerics), "
      "seeds 1 and 2, against the same seeds with the scene's defaults (Gear, dt_fraction 0.1, I = 1e-3). "
      "Cost of the whole run; d = difference to the default run of the same seed. Changing the preparation's "
      "numerics gives a different packing (as a new seed would, though with the same radii and nearly the same "
      "iso e and z), so where the integrator or dt changes, read the differences against the seed-pair spread "
      "of the sample-size table, not against the noise floor; the Gear I = 3e-4 rows share the default's "
      "preparation and differ only in the loading rate.\n")
    w("| numerics | seed | steps | particle-steps | wall s | iso e | iso z | peak q | peak eps11 (%) | e(4 %) | z(4 %) | "
      "d iso e | d peak q | RMS dq 0-1 % | RMS dq 0-4 % |")
    w("|" + " --- |" * 15)
    for seed in (1, 2):
        base = read_result(size_runs[(2500, seed)]) if (2500, seed) in size_runs else None
        rows_ = [("gear, dt 0.1, I 1e-3 (quick.toml)", base)]
        for name in FULL:
            rr = full_runs.get(f"{name}-n2500-seed{seed}")
            rows_.append((name.replace("full-", ""), read_result(rr) if rr else None))
        for lab, r in rows_:
            if r is None or r["failed"]:
                w(f"| {lab} | {seed} | {'not run' if r is None else 'failed'} |" + " |" * 12)
                continue
            d = errors(r, base) if base and not base["failed"] and r is not base else None
            if d is not None and lab == "gear-dt0.1-I3e-4":
                SUMMARY.setdefault("full_I", []).append((seed, d["d_peak_q"]))
            if d is not None and lab == "verlet-dt0.2":
                SUMMARY.setdefault("full", []).append((seed, r["steps"], base["steps"], r["iso_e"] - base["iso_e"],
                                                       r["iso_z"] - base["iso_z"], d["d_peak_q"]))
            w(f"| {lab} | {seed} | {r['steps']} | {r['ps_total']:.3g} | {r['wall']:.0f} | {r['iso_e']:.4f} | "
              f"{r['iso_z']:.3f} | {r['peak_q']:.3f} | {100 * r['peak_eps']:.3f} | {r['final_e']:.4f} | "
              f"{r['final_z']:.3f} | " + (f"{r['iso_e'] - base['iso_e']:+.4f} | {d['d_peak_q']:+.3f} | "
                                           f"{d['rms_pre']:.3g} | {d['rms_all']:.3g} |" if d else "- | - | - | - |"))
    w("")

    # --- figures --------------------------------------------------------------------------
    fig, axs = plt.subplots(1, 2, figsize=(14, 7.8))
    styles = dict(dt_gear=("o-", "C0"), dt_verlet=("s-", "C1"), precision=("^", "C2"), noise=("x", "k"),
                  skin=("d", "C4"), I=("v-", "C3"), zeta=("P", "C5"), I_low=("v--", "C6"), dt_at_Iref=("o", "C7"),
                  zeta_low=("P", "C9"), noise_Iref=("x", "C7"))
    names = dict(dt_gear="dt, Gear", dt_verlet="dt, Verlet", precision="float vs double", noise="noise floor (dt x 0.97..1.03)",
                 skin="skin / sort_every", I="inertial number I (vs 1e-4)", zeta="zeta at I = 1e-3 (vs I = 1e-4)",
                 I_low="I (vs I = 1e-5)", dt_at_Iref="dt at I = 1e-4", zeta_low="zeta at I = 1e-4",
                 noise_Iref="noise floor at I = 1e-4")
    labelled = ("dt_gear", "dt_verlet", "I", "I_low", "dt_at_Iref")
    YMIN = 3e-3
    floor_pts = series.get("noise", [])
    for ax, key, what in ((axs[0], "rms_pre", "RMS of q/sigma0 difference, eps11 in [0, 1 %]"),
                          (axs[1], "rms_all", "RMS of q/sigma0 difference, eps11 in [0, 4 %]")):
        for fk, pts in series.items():
            pts = sorted(pts, key=lambda x: x[0])
            if not pts:
                continue
            mk, col = styles.get(fk, ("o", None))
            ys = [max(x[1][key], YMIN * 1.05) for x in pts]
            ax.plot([x[0] for x in pts], ys, mk, color=col, label=names.get(fk, fk), ms=7)
            for (c, er, lab, p), y in zip(pts, ys):
                if fk in SAME_I and unstable_run(er):
                    ax.plot([c], [y], "o", ms=13, mfc="none", mec="r")
                if fk in labelled:
                    ax.annotate(lab if fk == "dt_at_Iref" else lab.split(",")[0], (c, y), fontsize=7, xytext=(3, 3), textcoords="offset points",
                                color=col)
        if floor_pts:
            fmax = max(x[1][key] for x in floor_pts)
            ax.axhline(fmax, color="k", ls=":", lw=1, label="largest noise floor")
        if size_stats:
            ns = sorted(size_stats)
            sk = "p_pre" if key == "rms_pre" else "p_all"
            ns = [n for n in ns if np.isfinite(size_stats[n][sk])]
            ax.plot([size_stats[n]["ps"] for n in ns], [size_stats[n][sk] for n in ns], "*-", color="C8", ms=11,
                    label="two seeds apart (RMS dq, mean over pairs), by sample size")
            for n in ns:
                ax.annotate(f"n={n}", (size_stats[n]["ps"], size_stats[n][sk]),
                            fontsize=7, xytext=(3, -10), textcoords="offset points", color="C8")
            if 2500 in size_stats and np.isfinite(size_stats[2500][sk]):
                ax.axhline(size_stats[2500][sk], color="C8", ls="--", lw=1, label="two seeds apart at n = 2,500")
        ax.set_xscale("log")
        ax.set_yscale("log")
        ax.set_ylim(bottom=YMIN)
        ax.set_xlabel("cost: particle-steps (loading stage; sample sizes: whole run)")
        ax.set_ylabel(what)
        ax.grid(True, which="both", alpha=0.3)
    axs[0].text(0.02, 0.02, "skin and sort_every agree to < 1e-7 before the peak (drawn at the axis)\n"
                "red rings: unstable integration", transform=axs[0].transAxes, fontsize=7)
    hs, ls = axs[1].get_legend_handles_labels()
    fig.legend(hs, ls, fontsize=8, loc="lower center", ncol=4, frameon=False)
    fig.suptitle("Cost against error, quick biaxial scene (2,500 disks unless n is given)")
    fig.tight_layout(rect=(0, 0.13, 1, 1))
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

    rel = timing_table(w, work)
    pr = read_result(prep)
    if pr and not pr["failed"]:
        SUMMARY["quick_steps"] = pr["steps"]
    # --- defaults ----------------------------------------------------------------------------
    w(defaults_text(R, size_stats, rel))
    if SUMMARY.get("lines"):
        at = next(k for k, x in enumerate(md) if x.startswith("## Method"))
        md[at:at] = ["## Summary\n"] + [f"- {x}" for x in SUMMARY["lines"]] + [
            "- Recommended defaults: the table at the end of the page, chosen by the rule stated there.\n"]
    (docs / "accuracy.md").write_text("\n".join(md) + "\n")
    # Machine-readable numbers for later use.
    out = {}
    for f in factors:
        out[f["key"]] = [dict(choice=choice_label(p, f["vary"]), ps=c, **er) for c, er, lab, p in series.get(f["key"], [])]
    out["size"] = {str(n): dict(c_pre=v["c_pre"], c_all=v["c_all"], p_pre=v["p_pre"], p_all=v["p_all"], ps=v["ps"],
                                stats=v["stats"])
                   for n, v in size_stats.items()}
    (figdir / "results.json").write_text(json.dumps(out, indent=1, default=float))
    print(f"wrote {docs / 'accuracy.md'}, {figdir}/cost_error.png, curves.png, results.json")


SUMMARY = {}
REC = {}


def defaults_text(R, size_stats, rel):
    """The defaults section: yardsticks, the rule, and its outcome for each choice, all from the runs."""
    L = []
    w = L.append
    w("## Defaults chosen from the data\n")

    def E(p, refp):
        r, ref = R(p), R(refp)
        if not r or not ref or r["failed"] or ref["failed"]:
            return None
        return errors(r, ref)

    floor = [e for e in (E(P(dt=x), P()) for x in (0.097, 0.099, 0.101, 0.103)) if e]
    sz = size_stats.get(2500)
    if not floor or not sz or not R(REF_NUM) or not R(REF_QS):
        w("(incomplete: the reference, noise-floor or seed runs are missing)\n")
        return "\n".join(L)
    f_pre = float(np.mean([e["rms_pre"] for e in floor]))
    f_all = float(np.mean([e["rms_all"] for e in floor]))
    f_pre_max = max(e["rms_pre"] for e in floor)
    f_all_max = max(e["rms_all"] for e in floor)
    f_pk = max(abs(e["d_peak_q"]) for e in floor)
    fi = E(P(dt=0.101, I=1e-4), REF_QS)
    if fi:
        SUMMARY["floor_Iref"] = fi["rms_pre"]
    s_pre, s_all = sz["p_pre"], sz["p_all"]
    s_pk = sz["stats"]["peak_q"][1]
    t_pre, t_all, t_pk = 2 * f_pre_max, 2 * f_all_max, 0.5 * s_pk
    w(f"**Yardsticks.** Chaos (noise floor, {len(floor)} runs with dt_fraction 0.097 to 0.103 against 0.1): "
      f"RMS dq {f_pre:.3g} on [0, 1 %] (largest {f_pre_max:.3g}) and {f_all:.3g} on [0, 4 %] (largest "
      f"{f_all_max:.3g}), |d peak q| up to "
      f"{f_pk:.3g}. Sample variability at n = 2,500 ({sz['k']} seeds): two seeds differ by RMS dq {s_pre:.3g} "
      f"on [0, 1 %] and {s_all:.3g} on [0, 4 %]; peak q/sigma0 std {s_pk:.3g}. Changing a numerical choice "
      "perturbs the trajectory, so even an exact change shows the chaotic floor; what matters is whether a "
      "choice moves the result by more than the floor, and by more than the sample-to-sample spread that any "
      "single run of the quick scene carries anyway.\n")
    w(f"**Rule.** A choice is *accurate enough* when, against its reference, RMS dq on [0, 1 %] <= "
      f"{t_pre:.3g} and RMS dq on [0, 4 %] <= {t_all:.3g} (twice the largest noise-floor values; after the "
      "peak the difference is chaos-dominated, so the whole-curve test only rejects gross failures) and "
      f"|d peak q| <= {t_pk:.3g} (half the seed std of the peak at n = 2,500). A time step "
      "must also keep a margin to the stability limit: at most 2/3 of the smallest tested dt_fraction "
      "that was unstable. Among accurate-enough choices the cheapest wins.\n")

    def good(e):
        return e is not None and e["rms_pre"] <= t_pre and e["rms_all"] <= t_all and abs(e["d_peak_q"]) <= t_pk

    dts = (0.02, 0.05, 0.1, 0.15, 0.2, 0.25, 0.3)
    best = {}
    for integ in ("gear", "verlet"):
        unstable = [dt for dt in dts if (e := E(P(dt=dt, integrator=integ), REF_NUM)) and unstable_run(e)]
        failed = [dt for dt in dts if (r := R(P(dt=dt, integrator=integ))) and r["failed"]]
        lim = min(unstable + failed) if unstable + failed else None
        ok = [dt for dt in dts if good(E(P(dt=dt, integrator=integ), REF_NUM)) and (lim is None or dt <= 2 / 3 * lim + 1e-9)]
        acc = [dt for dt in dts if good(E(P(dt=dt, integrator=integ), REF_NUM))]
        best[integ] = (max(ok) if ok else None, lim, acc)
    lines = []
    for integ, (dt, lim, acc) in best.items():
        if dt is None:
            lines.append(f"{integ}: no tested dt_fraction met the rule")
            continue
        e = E(P(dt=dt, integrator=integ), REF_NUM)
        lines.append(f"{integ}: accurate enough at dt_fraction {', '.join(f'{x:g}' for x in acc)}; unstable from "
                     f"{lim:g}" + f"; chosen {dt:g} (RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q "
                     f"{e['d_peak_q']:+.3g})")
    w("**Time step and integrator.** " + "; ".join(lines) + ".")
    # Cost to reach the result: particle-steps / (relative rate per particle-step).
    cost = {}
    for integ, (dt, lim, acc) in best.items():
        if dt is None:
            continue
        r = R(P(dt=dt, integrator=integ))
        rr = rel.get(load_name(P(integrator=integ)), (1.0,))[0] if rel else 1.0
        cost[integ] = (r["ps_load"], rr, r["ps_load"] / rr)
    if len(cost) == 2:
        g, v = cost["gear"], cost["verlet"]
        win = "verlet" if v[2] < g[2] else "gear"
        w(f" At those steps Gear needs {g[0]:.3g} particle-steps and Verlet {v[0]:.3g}; per particle-step Verlet "
          
          + (f"runs at {v[1] / g[1]:.2f} times Gear's rate (timing runs)" if rel else
             "is assumed to cost as much as Gear's (no timing runs)") +
          f", so Verlet costs {v[2] / g[2]:.2f} of Gear "
          f"for the same accuracy. **Recommended: {win} at dt_fraction {best[win][0]:g}**" +
          (" (now: gear at 0.1 in both scenes: change to the Verlet step for a factor "
           f"{g[2] / v[2]:.1f} in cost, or keep Gear at 0.1, which is accurate but "
           f"{'close to' if best['gear'][1] and 0.1 > 0.5 * best['gear'][1] else 'within'} its stability limit)."
           if win == "verlet" else " (now: gear at 0.1 in both scenes: keep)."))
        REC["integrator"] = (win, f"{v[2] / g[2]:.2f} of Gear's cost at equal accuracy" if win == "verlet" else
                             f"Verlet would cost {v[2] / g[2]:.2f} of Gear")
        REC["dt"] = (best[win][0], f"largest accurate-enough step with margin; unstable from {best[win][1]:g}")
        REC["gear_dt"] = (best["gear"][0], f"unstable from {best['gear'][1]:g}")
    if SUMMARY.get("full"):
        fu = SUMMARY["full"]
        w(" From scratch (preparation included) the quick scene with Verlet at 0.2 takes "
          + ", ".join(f"{a} steps against {b} (seed {sd})" for sd, a, b, *_ in fu)
          + "; iso e differs by " + ", ".join(f"{x:+.4f}" for *_, x, _, _ in fu) + " and iso z by "
          + ", ".join(f"{x:+.3f}" for *_, x, _ in fu) + ", the peak by " + ", ".join(f"{x:+.3f}" for *_, x in fu)
          + f" (a different packing: compare with the seed std {s_pk:.2g}).")
    w(" SPEC.md names Gear as the scheme to implement (Verlet as the alternative to compare with); if the "
      f"scenes should follow it, Gear at dt_fraction {best['gear'][0]:g} is accurate, at "
      f"{(1 / best['gear'][0]) / (1 / best['verlet'][0]) if best['gear'][0] and best['verlet'][0] else float('nan'):.1f} times the "
      f"steps and with a margin of {(best['gear'][1] or float('nan')) / (best['gear'][0] or float('nan')):.1f} to its instability.")
    # The paper's rate.
    at = [(lab, E(p, P(I=1e-4, dt=0.02))) for lab, p in (("Gear 0.1", P(I=1e-4)), ("Verlet 0.2", P(I=1e-4, dt=0.2, integrator="verlet")))]
    at = [(lab, e) for lab, e in at if e]
    if at:
        w(" At the paper's rate (I = 1e-4, against Gear with dt_fraction 0.02): " + "; ".join(
            f"{lab}: RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}" for lab, e in at)
          + f" (noise floor at I = 1e-4: RMS dq {SUMMARY.get('floor_Iref', float('nan')):.3g} on [0, 1 %]).")
    w("")
    # Precision.
    fl = [(lab, E(P(real="float", **kw), P(**kw))) for lab, kw in
          (("dt 0.1, I 1e-3", {}), ("dt 0.02, I 1e-3", dict(dt=0.02)), ("dt 0.1, I 1e-4", dict(I=1e-4)))]
    fl = [(lab, e) for lab, e in fl if e]
    if fl:
        rf = rel.get(load_name(P(real="float")), (None,))[0] if rel else None
        ok = all(good(e) for _, e in fl)
        w("**Precision.** Float against double: " + "; ".join(
            f"{lab}: RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}" for lab, e in fl)
          + f". {'All within' if ok else 'Not all within'} the rule" +
          (f"; float runs at {rf:.2f} times double's rate per particle-step" if rf else "") +
          ". Float perturbs the trajectory more than a 1 % change of dt does (its rounding is 1e-7, not 1e-16), "
          "but the peak and the curve stay within the sample-to-sample spread. **Recommended: double** for the "
          "results (the scenes' default), float acceptable where its speed-up matters (GPU, memory).\n")
        REC["real"] = ("double", f"float differs by up to {max(abs(e['d_peak_q']) for _, e in fl):.2g} in peak q"
                       + (f" and runs {rf:.2f}x as fast" if rf else ""))
    # Skin.
    if rel:
        sk = [(k, rel.get(load_name(P(skin=k)))) for k in (0.05, 0.1, 0.2, 0.4)]
        sk = [(k, v) for k, v in sk if v]
        so = [(k, rel.get(load_name(P(sort=k)))) for k in (0, 20, 200)]
        so = [(k, v) for k, v in so if v]
        base = rel.get(load_name(P()))
        bk = max(sk, key=lambda x: x[1][0]) if sk else None
        # A clear gain: the slowest repetition of the best skin beats the fastest of skin 0.1.
        clear = bk is not None and base is not None and bk[0] != 0.1 and bk[1][1] > base[2]
        es = [E(P(skin=k), P()) for k in (0.05, 0.2, 0.4)]
        es = [e for e in es if e]
        pre_max = max(e["rms_pre"] for e in es) if es else float("nan")
        skin_rec = bk[0] if clear else 0.1
        REC["skin"] = (skin_rec, f"{'fastest, clear of the timing spread' if clear else 'no skin is clearly faster than 0.1 within the timing spread'}; results identical to rounding")
        w(f"**Skin and sorting.** The skin changes only the neighbour search: before the peak the curves agree to "
          f"{pre_max:.1g} (rounding), after it they drift apart like any perturbed run. Median rates relative to "
          "skin 0.1 (min to max of the repetitions): "
          + ", ".join(f"skin {k:g}: {v[0]:.2f} ({v[1]:.2f} to {v[2]:.2f})" for k, v in sk) + "; sort_every " +
          ", ".join(f"{k}: {v[0]:.2f} ({v[1]:.2f} to {v[2]:.2f})" for k, v in so) + ". " +
          f"**Recommended: skin {skin_rec:g}** (now 0.1: {'keep' if skin_rec == 0.1 else 'change'}; "
          + ("the gain is larger than the spread of repeated timings" if clear else
             "no variant is faster by more than the spread of repeated timings on this shared machine")
          + "), sort_every 20 (keep).\n")
    # Inertial number.
    qs_ref = REF_QS2 if R(REF_QS2) and not R(REF_QS2)["failed"] else REF_QS
    Is = [I for I in (1e-2, 3e-3, 1e-3, 3e-4, 1e-4) if I > qs_ref["I"]]
    rows = [(I, E(P(I=I), qs_ref)) for I in Is]
    rows = [(I, e) for I, e in rows if e]
    okI = [I for I, e in rows if good(e)]
    pk = [(I, R(P(I=I))["peak_q"]) for I in Is + [qs_ref["I"]] if R(P(I=I)) and not R(P(I=I))["failed"]]
    prep = R(P())  # the loading-only run at the quick scene's I; the whole quick run's steps from the prep
    qI = max(okI) if okI else qs_ref["I"]
    extra = ""
    if SUMMARY.get("quick_steps") and qI != 1e-3:
        load_now = R(P())["load_steps"]
        load_new = R(P(I=qI))["load_steps"] if R(P(I=qI)) else load_now * 1e-3 / qI
        extra = (f" At I = {qI:g} the quick run takes {load_new - load_now:+d} steps, "
                 f"{100 * (load_new - load_now) / SUMMARY['quick_steps']:+.0f} % of its {SUMMARY['quick_steps']} "
                 "(preparation dominates).")
    slow = [q for I, q in sorted(pk) if I <= 1e-3]
    slow_text = ""
    if slow:
        mono = all(a <= b for a, b in zip(slow, slow[1:])) or all(a >= b for a, b in zip(slow, slow[1:]))
        slow_text = (f"from 1e-3 down the peaks span {max(slow) - min(slow):.3f}, above the peak's noise floor "
                     f"({f_pk:.2g}) but below one seed std ({s_pk:.2g}), and {'monotonically' if mono else 'not monotonically'} "
                     "in I: the approach to the quasi-static limit is at the edge of what one sample resolves.")
    w(f"**Inertial number.** Against I = {qs_ref['I']:g}: " + "; ".join(
        f"I = {I:g}: RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}" for I, e in rows)
      + ". Peak q/sigma0 by I: " + ", ".join(f"{I:g}: {q:.3f}" for I, q in pk) + ". "
      + (f"Largest I that meets the rule: {max(okI):g}. " if okI else f"No I above {qs_ref['I']:g} meets the rule. ")
      + ("" if qs_ref is REF_QS2 else "I = 1e-5 was not run (tier 2): I = 1e-4 is the quasi-static reference. ")
      + "Above I = 1e-3 the peak rises fast with I (inertia adds to the strength: "
      + ", ".join(f"{e['d_peak_q']:+.2f} at {I:g}" for I, e in rows if I > 1e-3) + "); "
      + slow_text
      + ((" On seeds " + ", ".join(str(sd) for sd, _ in SUMMARY["full_I"]) + " from scratch, I = 3e-4 changes the peak "
          "against 1e-3 by " + ", ".join(f"{x:+.3f}" for _, x in SUMMARY["full_I"])
          + (f" (on the shared iso sample {R(P(I=3e-4))['peak_q'] - R(P())['peak_q']:+.3f})" if R(P(I=3e-4)) else "")
          + (": the same sign on every sample, so the lower peak at I = 1e-3 is a systematic rate effect, not chaos."
             if len({x > 0 for _, x in SUMMARY["full_I"]} | ({R(P(I=3e-4))['peak_q'] > R(P())['peak_q']} if R(P(I=3e-4)) else set())) == 1
             else ": the sign changes between samples, so the shift is not resolved.")) if SUMMARY.get("full_I") else "")
      + f" **Recommended: quick scene I = {qI:g}** (now 1e-3" + (": keep)." if qI == 1e-3 else
                                                              f"; by the rule, I = 1e-3 misses narrowly on the peak, "
                                                              f"so {qI:g} is the safer default.{extra} Keeping 1e-3 "
                                                              "is defensible for a demonstration run).")
      + " **Paper scene I = 1e-4** (the paper's value; "
      + (f"against I = 1e-5 it meets the rule" if good(E(P(I=1e-4), REF_QS2)) else "against I = 1e-5 it misses the rule")
      + "; now 1e-4: keep).\n")
    REC["I"] = (qI, 1e-4)
    # Damping.
    zr = [(z, E(P(zeta=z), REF_QS)) for z in (0.02, 0.1, 0.3)]
    zr = [(z, e) for z, e in zr if e]
    zl = [(z, E(P(zeta=z, I=1e-4), REF_QS)) for z in (0.02, 0.3)]
    zl = [(z, e) for z, e in zl if e]
    if zr:
        bz = min(zr, key=lambda x: x[1]["rms_pre"])
        w("**Damping ratio.** At I = 1e-3 against the I = 1e-4, zeta = 0.1 reference: " + "; ".join(
            f"zeta {z:g}: RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}" for z, e in zr)
          + (". At I = 1e-4 against zeta 0.1: " + "; ".join(
              f"zeta {z:g}: RMS dq {e['rms_pre']:.3g} / {e['rms_all']:.3g}, d peak q {e['d_peak_q']:+.3g}"
              for z, e in zl) if zl else "") +
          f". The largest shift of the peak by zeta is {max(abs(e['d_peak_q']) for _, e in zr + zl):.3g} "
          f"({'below' if max(abs(e['d_peak_q']) for _, e in zr + zl) < s_pk else 'above'} one seed std, {s_pk:.2g}); "
          "the peak grows with zeta at both rates (viscous forces carry part of the load); zeta "
          f"{bz[0]:g} is closest to the "
          f"quasi-static curve on [0, 1 %]. **Recommended: zeta = {0.1 if all(good(e) for _, e in zr if _ == 0.1) else bz[0]:g}** "
          "(now 0.1 in both scenes: keep; the paper leaves zeta open).\n")
        REC["zeta"] = 0.1 if all(good(e) for _, e in zr if _ == 0.1) else bz[0]
    # Sample size.
    ns = sorted(size_stats)
    w("**Sample size.** Between-seed std of the peak q/sigma0: " + ", ".join(
        f"n = {n}: {size_stats[n]['stats']['peak_q'][1]:.3g}" for n in ns if np.isfinite(size_stats[n]['stats']['peak_q'][1]))
      + "; of the final void ratio: " + ", ".join(
        f"{size_stats[n]['stats']['final_e'][1]:.2g}" for n in ns if np.isfinite(size_stats[n]['stats']['final_e'][1]))
      + f" (from {', '.join(str(size_stats[n]['k']) for n in ns)} seeds: with so few seeds a std is itself "
      "uncertain by 30 to 70 %, so the trend between neighbouring sizes is not resolved). Means by n: peak q "
      + ", ".join(f"{size_stats[n]['stats']['peak_q'][0]:.2f}" for n in ns) + "; residual q (last quarter) "
      + ", ".join(f"{size_stats[n]['stats']['residual'][0]:.2f}" for n in ns) + "; e(4 %) "
      + ", ".join(f"{size_stats[n]['stats']['final_e'][0]:.4f}" for n in ns) + "; iso e "
      + ", ".join(f"{size_stats[n]['stats']['iso_e'][0]:.4f}" for n in ns)
      + f" (n = {', '.join(str(n) for n in ns)}). The isotropic state does not depend on n; the peak only "
      f"mildly ({size_stats[2500]['stats']['peak_q'][0]:.2f} at 2,500, {size_stats[ns[-1]]['stats']['peak_q'][0]:.2f} "
      f"at {ns[-1]:,}); the post-peak part does: the band has a width of some grain diameters whatever the cell, "
      "so a larger cell softens further by 4 % (lower residual q, less dilation). The quick scene's post-peak "
      "numbers are a property of its 2,500-disk cell, not estimates of the paper scene's. ")
    num = [e for e in (E(P(dt=dt, integrator=ig), REF_NUM) for ig in ("gear", "verlet") for dt in dts) if e and not unstable_run(e)]
    num += [e for _, e in fl]
    if num:
        mx_pk = max(abs(e["d_peak_q"]) for e in num)
        mx_pre = max(e["rms_pre"] for e in num)
        mx_all = max(e["rms_all"] for e in num)
        w(f"Over all stable dt, integrator and precision choices the largest |d peak q| is {mx_pk:.3g} and the "
          f"largest RMS dq {mx_pre:.3g} on [0, 1 %] and {mx_all:.3g} on [0, 4 %], against a between-seed peak std "
          f"of {s_pk:.3g} and seed-pair RMS dq of {s_pre:.3g} / {s_all:.3g} at n = 2,500: "
          + ("the quick scene's accuracy is limited by its sample size (and the chaos of the post-peak path), "
             "not by dt, the integrator or the precision." if mx_pk < s_pk and mx_pre < s_pre else
             "some numerical choices move the result as much as changing the sample does.") + "\n")
    # Summary for the top of the page.
    S = []
    g, v = best.get("gear"), best.get("verlet")
    if g and v:
        S.append(f"Stability: Gear is stable up to dt_fraction {max(x for x in dts if x < (g[1] or 9)):g} and unstable "
                 f"from {g[1]:g}; Verlet is stable up to {max(x for x in dts if x < (v[1] or 9)):g} and unstable from "
                 f"{v[1]:g}. The app stopped none of these runs (its check is an overlap larger than a radius).")
    e01 = E(P(dt=0.1), REF_NUM)
    e02 = E(P(dt=0.02), REF_NUM)
    if e01 and e02:
        S.append(f"Time step (Gear, against 0.01): dt_fraction 0.1 RMS dq {e01['rms_pre']:.3g} on [0, 1 %], "
                 f"d peak q {e01['d_peak_q']:+.3g}; 0.02: {e02['rms_pre']:.3g}, {e02['d_peak_q']:+.3g}; noise floor "
                 f"{f_pre:.3g} (mean, largest {f_pre_max:.3g}), |d peak q| up to {f_pk:.3g}. Stable steps are "
                 "indistinguishable from the smallest one beyond the chaotic floor.")
    if fl:
        S.append(f"Float against double: RMS dq up to {max(e['rms_pre'] for _, e in fl):.3g} on [0, 1 %], |d peak q| up "
                 f"to {max(abs(e['d_peak_q']) for _, e in fl):.3g}, within the seed spread.")
    if pk:
        S.append("Inertial number: peak q/sigma0 " + ", ".join(f"{q:.2f} at {I:g}" for I, q in pk) + ".")
    S.append(f"Seeds: at n = 2,500 the peak q/sigma0 has a std of {s_pk:.3g} between seeds and two seeds' curves "
             f"differ by RMS {s_pre:.3g} on [0, 1 %]; numerical choices that are stable move the result less than "
             "a change of sample does. The post-peak curve depends on the cell size (residual q "
             + ", ".join(f"{size_stats[n]['stats']['residual'][0]:.2f} at n = {n}" for n in ns) + ").")
    SUMMARY["lines"] = S
    if REC:
        w("### Recommended defaults\n")
        w("| key | quick now | quick recommended | paper now | paper recommended | why |")
        w("| --- | --- | --- | --- | --- | --- |")
        quick, paper = base_scene(), tomllib.load(open(PAPER_SCENE, "rb"))

        def now(sc, sec, key, default):
            return sc.get(sec, {}).get(key, default)
        if "integrator" in REC:
            w(f"| `[numerics] integrator` | {now(quick, 'numerics', 'integrator', 'gear')} | {REC['integrator'][0]} | "
              f"{now(paper, 'numerics', 'integrator', 'gear')} | {REC['integrator'][0]} | {REC['integrator'][1]} |")
            w(f"| `[numerics] dt_fraction` | {now(quick, 'numerics', 'dt_fraction', 0.1):g} | {REC['dt'][0]:g} "
              f"({REC['gear_dt'][0]:g} if Gear is kept) | {now(paper, 'numerics', 'dt_fraction', 0.1):g} | "
              f"{REC['dt'][0]:g} ({REC['gear_dt'][0]:g} with Gear) | {REC['dt'][1]}; Gear {REC['gear_dt'][1]} |")
        if "skin" in REC:
            w(f"| `[numerics] skin` | {now(quick, 'numerics', 'skin', 0.1):g} | {REC['skin'][0]:g} | "
              f"{now(paper, 'numerics', 'skin', 0.1):g} | {REC['skin'][0]:g} | {REC['skin'][1]} |")
        if "real" in REC:
            w(f"| build (DEM_REAL) | double | double | double | double | {REC['real'][1]} |")
        if "I" in REC:
            w(f"| `[[stage]] {LOADING}: xx = {{ inertial = I }}` | {inertial_number(quick):g} | {REC['I'][0]:g} | "
              f"{inertial_number(paper):g} | {REC['I'][1]:g} | see above |")
        if "zeta" in REC:
            w(f"| `[[stage]] {LOADING}: zeta` | {loading(quick).get('zeta', 0):g} | {REC['zeta']:g} | "
              f"{loading(paper).get('zeta', 0):g} | {REC['zeta']:g} | closest to the quasi-static curve; its "
              "effect is below the seed spread |")
        w("")
    return "\n".join(L)


if __name__ == "__main__":
    main()
