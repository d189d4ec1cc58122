#!/usr/bin/python3
"""dem-study: runs a study (a base scene and sweeps over its keys, docs/study.md) through
Snakemake, locally or on Slurm, and aggregates the finished runs.

    study/study.py STUDY.toml [--cores N | --slurm] [--resume] [--report-only]

Running it again skips finished runs; --resume also clears the lock an interrupted study
left and continues its interrupted runs from their checkpoints.
"""
import argparse
import os
import shutil
import subprocess
import sys
import tempfile

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import aggregate  # noqa: E402
import engine  # noqa: E402
import scene_toml  # noqa: E402
import study_file  # noqa: E402


def find_binary(root, name, given):
    if given:
        return os.path.abspath(given)
    sub = "app" if name == "dem-biaxial" else "analysis"
    return os.path.join(root, "build", "openmp", sub, name)


def scene_texts(study, runs, app):
    """Each run's scene text, checked by the app (`dem-biaxial --check`) before anything is
    written: a sweep value the scene refuses stops the study with the app's reason."""
    text = open(study.path, encoding="utf-8").read()
    out = {}
    with tempfile.TemporaryDirectory() as tmp:
        for name, values in runs:
            sc = scene_toml.load(study.scene)
            for i, sw in enumerate(study.sweeps):
                for k, _ in sw:
                    if k == "label":
                        continue
                    try:
                        scene_toml.set_key(sc, k, values[k])
                    except KeyError as e:
                        raise study_file.StudyError(f"{study.path}:{study_file.line_of(text, 'sweep', k, i)}: {k}: {e.args[0]}")
            scene_toml.absolute_paths(sc, os.path.dirname(study.scene))
            swept = ", ".join(f"{k} = {scene_toml.value(v)}" for k, v in values.items() if k != "label")
            body = scene_toml.dump(sc, f"Run {name} of study {study.name} ({os.path.relpath(study.path, engine.ROOT)}): "
                                       f"{os.path.relpath(study.scene, engine.ROOT)} with {swept or 'no change'}")
            probe = os.path.join(tmp, name + ".toml")
            with open(probe, "w") as f:
                f.write(body)
            r = subprocess.run([app, "--check", probe], capture_output=True, text=True, cwd=tmp)
            if r.returncode != 0:
                raise study_file.StudyError(f"{study.path}:{study_file.line_of(text, 'sweep')}: sweep: run {name} "
                                            f"makes a scene the app refuses: {r.stderr.strip().replace(probe, name + '.toml')}")
            out[name] = body
    return out


def write_scenes(study, texts):
    """STUDY/scenes/NAME.toml for each run. A scene whose text changed invalidates its run:
    the run folder goes, so that the run starts afresh."""
    sdir = os.path.join(study.out, "scenes")
    os.makedirs(sdir, exist_ok=True)
    paths = {}
    for name, body in texts.items():
        path = os.path.join(sdir, name + ".toml")
        old = open(path).read() if os.path.isfile(path) else None
        if old != body:
            with open(path + ".tmp", "w") as f:
                f.write(body)
            os.replace(path + ".tmp", path)
            if old is not None:
                shutil.rmtree(os.path.join(study.out, "runs", name), ignore_errors=True)
        paths[name] = path
    return paths


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("study", help="study file (TOML), docs/study.md")
    ap.add_argument("--cores", type=int, default=os.cpu_count(), help="local: cores for the runs (default: all)")
    ap.add_argument("--slurm", action="store_true", help="submit the runs to Slurm (sbatch) instead of running them here")
    ap.add_argument("--resume", action="store_true", help="continue an interrupted study (clears its lock)")
    ap.add_argument("--report-only", action="store_true", help="aggregate the finished runs, start none")
    ap.add_argument("--out", help="study folder (default: [study] out, else results/studies/NAME)")
    ap.add_argument("--app", help="dem-biaxial binary (default: build/openmp/app/dem-biaxial)")
    ap.add_argument("--analyzer", help="dem-analyze binary (default: build/openmp/analysis/dem-analyze)")
    ap.add_argument("-q", "--quiet", action="store_true")
    a = ap.parse_args(argv)
    try:
        s = study_file.load(a.study)
        if a.out:
            s.out = os.path.abspath(a.out)
        runs = study_file.runs(s)
        app = find_binary(engine.ROOT, "dem-biaxial", a.app)
        analyzer = find_binary(engine.ROOT, "dem-analyze", a.analyzer)
        for exe, needed in ((app, True), (analyzer, s.analyze or s.figures)):
            if needed and not os.access(exe, os.X_OK):
                raise study_file.StudyError(f"{exe}: not found (bash scripts/build openmp, or give --app / --analyzer)")
        if not a.report_only:
            scenes = write_scenes(s, scene_texts(s, runs, app))
    except (study_file.StudyError, OSError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2

    rc = 0
    if not a.report_only:
        plan = {n: {"scene": scenes[n], "app": app, "analyzer": analyzer if (s.analyze or s.figures) else "-",
                    "figures": s.figures} for n, _ in runs}
        engine.write_plan(s.out, plan, s.threads, s.slurm.get("mem_mb", 2000))
        eng = engine.Engine(slurm=a.slurm, cores=a.cores, jobs=s.slurm.get("jobs", 100),
                            partition=s.slurm.get("partition", ""), time=s.slurm.get("time", ""),
                            extra=s.slurm.get("extra", []), unlock=a.resume, quiet=a.quiet)
        rc = engine.run(s.out, eng)
    failed = aggregate.aggregate(s.out, runs, s.group_by, s.quantities, s.frequencies, s.curves, s.name)
    done = len(runs) - len(failed)
    print(f"[study] {s.name}: {done} of {len(runs)} runs finished; {os.path.relpath(s.out)}/summary.md, study.csv, summary.csv",
          file=sys.stderr)
    for n in failed:
        log = os.path.join(s.out, "logs", n + ".log")
        print(f"[study] run {n} did not finish; {os.path.relpath(log)}:", file=sys.stderr)
        if os.path.isfile(log):
            tail = open(log, errors="replace").read().splitlines()[-8:]
            print("\n".join("    " + t for t in tail), file=sys.stderr)
    return 1 if failed or rc else 0


if __name__ == "__main__":
    sys.exit(main())
