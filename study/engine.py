"""Runs a plan of runs through Snakemake (study/Snakefile), locally or on Slurm.

A plan is the study folder and its runs: name -> scene file, app binary, analyzer. The
folder holds plan.json (Snakemake's config), runs/NAME/ (each run's folder, as a run of
dem-biaxial writes it), logs/NAME.log and Snakemake's own .snakemake/. A run is finished
when runs/NAME/summary.json exists; Snakemake skips those, starts missing ones, and
run_one.sh continues an interrupted one from its checkpoint.
"""
import json
import os
import shlex
import subprocess
import sys
from dataclasses import dataclass, field

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SNAKEFILE = os.path.join(ROOT, "study", "Snakefile")


@dataclass
class Engine:
    slurm: bool = False
    cores: int = os.cpu_count() or 1   # local: cores Snakemake may fill
    jobs: int = 100                    # Slurm: jobs in the queue at once
    partition: str = ""
    time: str = ""                     # Slurm --time (default: the partition's)
    mem_mb: int = 2000
    extra: list = field(default_factory=list)  # more sbatch arguments
    unlock: bool = False               # --resume: clear the lock of an interrupted study first
    quiet: bool = False
    nice: int = 0                      # niceness of Snakemake and the runs


def write_plan(folder, runs, threads, mem_mb=2000):
    """runs: {name: {"scene", "app", "analyzer" ("-" for none), "figures", "after" (optional:
    the runs whose summary.json it waits for)}}"""
    os.makedirs(os.path.join(folder, "logs"), exist_ok=True)
    plan = {"root": ROOT, "threads": threads, "mem_mb": mem_mb, "runs": runs}
    path = os.path.join(folder, "plan.json")
    tmp = path + ".tmp"
    with open(tmp, "w") as f:
        json.dump(plan, f, indent=1, sort_keys=True)
    os.replace(tmp, path)
    return path


def snakemake_command(folder, engine):
    cmd = (["nice", "-n", str(engine.nice)] if engine.nice else []) + ["snakemake", "--snakefile", SNAKEFILE, "--directory", folder,
           "--configfile", os.path.join(folder, "plan.json"),
           "--keep-going", "--rerun-incomplete", "--rerun-triggers", "mtime",
           "--printshellcmds" if not engine.quiet else "--quiet"]
    if engine.slurm:
        sbatch = ["sbatch", "--parsable", "--job-name=dem-{wildcards.run}", "--cpus-per-task={threads}",
                  "--mem={resources.mem_mb}", "--output=logs/slurm-{wildcards.run}-%j.out"]
        if engine.partition:
            sbatch.append(f"--partition={engine.partition}")
        if engine.time:
            sbatch.append(f"--time={engine.time}")
        sbatch += engine.extra
        cmd += ["--cluster", " ".join(sbatch),
                "--cluster-status", " ".join(shlex.quote(c) for c in ["/usr/bin/python3", os.path.join(ROOT, "study", "slurm_status.py"),
                                                                          "--folder", os.path.abspath(folder)]),
                "--cluster-cancel", "scancel", "--jobs", str(engine.jobs),
                "--latency-wait", "60", "--max-status-checks-per-second", "2"]
    else:
        cmd += ["--cores", str(engine.cores)]
    return cmd


def run(folder, engine):
    """Runs the plan in `folder`; returns Snakemake's exit status (non-zero when a run failed
    or the study could not start)."""
    if engine.unlock:
        subprocess.run(snakemake_command(folder, engine) + ["--unlock"], capture_output=True)
    cmd = snakemake_command(folder, engine)
    print("[study] " + " ".join(shlex.quote(c) for c in cmd), file=sys.stderr)
    locked = False
    with subprocess.Popen(cmd, stderr=subprocess.PIPE, text=True) as p:
        for line in p.stderr:  # Snakemake's progress, passed on as it comes
            locked = locked or "cannot be locked" in line or "LockException" in line
            if not engine.quiet or line.startswith("[slurm]"):  # slurm_status.py: why a job failed
                sys.stderr.write(line)
    if locked:
        print(f"[study] {folder} is locked: another study runs there, or one was interrupted "
              "(then run it again with --resume)", file=sys.stderr)
    return p.returncode


def finished(folder, name):
    return os.path.isfile(os.path.join(folder, "runs", name, "summary.json"))
