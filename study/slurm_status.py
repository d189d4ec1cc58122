#!/usr/bin/python3
"""Snakemake's --cluster-status for Slurm: prints running, success or failed for a job id.

Asks the controller (scontrol), then the accounting database (sacct) for jobs the
controller has forgotten. A job neither knows is reported failed, so that a lost job
stops the study with a message instead of a wait that never ends.
"""
import subprocess
import sys

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING",
           "STAGE_OUT", "SIGNALING", "REQUEUE_HOLD", "REQUEUE_FED"}


def state(job):
    r = subprocess.run(["scontrol", "-o", "show", "job", job], capture_output=True, text=True)
    if r.returncode == 0:
        for tok in r.stdout.split():
            if tok.startswith("JobState="):
                return tok.split("=", 1)[1]
    r = subprocess.run(["sacct", "-n", "-X", "-P", "-o", "State", "-j", job], capture_output=True, text=True)
    if r.returncode == 0 and r.stdout.strip():
        return r.stdout.split()[0]
    return None


job = sys.argv[1].split(";")[0]  # sbatch --parsable prints ID or ID;CLUSTER
s = state(job)
if s is None:
    print(f"slurm_status: job {job} is unknown to scontrol and sacct", file=sys.stderr)
print("running" if s in RUNNING else "success" if s == "COMPLETED" else "failed")
