#!/usr/bin/python3
"""Snakemake's --cluster-status for Slurm: prints running, success or failed for a job id.

    slurm_status.py [--folder STUDY] JOBID

Asks the controller (scontrol), then the accounting database (sacct) for jobs the
controller has forgotten. A job neither knows is reported failed, so that a lost job
stops the study with a message instead of a wait that never ends. So is a job that cannot
start on its own: held (a launch failure, which Slurm requeues held, or a user's or an
admin's hold: priority 0) or requeued held; the study cancels it, since its next call
submits the run again. A failed job's state and Slurm's reason go to stderr and, with
--folder, to the end of its run's log (STUDY/logs/NAME.log of job dem-NAME), which the
study prints.
"""
import os
import subprocess
import sys

RUNNING = {"PENDING", "CONFIGURING", "RUNNING", "COMPLETING", "SUSPENDED", "REQUEUED", "RESIZING",
           "STAGE_OUT", "SIGNALING", "REQUEUE_FED"}
HELD_STATES = {"REQUEUE_HOLD", "SPECIAL_EXIT"}  # requeued and held until someone releases it
# Pending reasons that no scheduling pass clears (besides priority 0, which is a hold).
HELD_REASONS = {"JobHeldUser", "JobHeldAdmin", "launch_failed_requeued_held", "job_requeued_in_held_state",
                "DependencyNeverSatisfied", "BadConstraints"}


def scontrol(job):
    """{key: value} of `scontrol -o show job`, or None when the controller does not know it."""
    r = subprocess.run(["scontrol", "-o", "show", "job", job], capture_output=True, text=True)
    if r.returncode != 0 or "JobState=" not in r.stdout:
        return None
    info = {}
    for tok in r.stdout.split():  # values hold no spaces up to WorkDir= (Reason's are "_")
        k, eq, v = tok.partition("=")
        if eq and k not in info:
            info[k] = v
    return info


def sacct(job):
    r = subprocess.run(["sacct", "-n", "-X", "-P", "-o", "State,JobName,Reason", "-j", job], capture_output=True, text=True)
    if r.returncode != 0 or not r.stdout.strip():
        return None
    state, name, reason = (r.stdout.splitlines()[0].split("|") + ["", ""])[:3]
    return {"JobState": state.split()[0], "JobName": name, "Reason": reason}


def verdict(info):
    """(running | success | failed, why) for the job's info (None: unknown)."""
    if info is None:
        return "failed", "unknown to scontrol and sacct"
    s, reason = info.get("JobState", ""), info.get("Reason", "None")
    why = s + ("" if reason in ("", "None") else f", {reason.replace('_', ' ')}")
    if s in HELD_STATES or (s == "PENDING" and (info.get("Priority") == "0" or reason in HELD_REASONS)):
        return "failed", f"cannot start: {why}"
    if s in RUNNING:
        return "running", why
    if s == "COMPLETED":
        return "success", why
    return "failed", why


def main(argv):
    folder = None
    if len(argv) > 2 and argv[0] == "--folder":
        folder, argv = argv[1], argv[2:]
    job = argv[0].split(";")[0]  # sbatch --parsable prints ID or ID;CLUSTER
    info = scontrol(job)
    if info is None:
        info = sacct(job)
    status, why = verdict(info)
    if status == "failed":
        if why.startswith("cannot start"):
            subprocess.run(["scancel", job], capture_output=True)  # a held job would linger in the queue
            why += "; cancelled, the next call of the study submits it again"
        name = (info or {}).get("JobName", "")
        run = name[len("dem-"):] if name.startswith("dem-") else ""
        msg = f"[slurm] job {job}{f' (run {run})' if run else ''} {why}"
        print(msg, file=sys.stderr)
        if folder and run:
            try:
                with open(os.path.join(folder, "logs", run + ".log"), "a") as f:
                    f.write(msg + "\n")
            except OSError:
                pass
    print(status)


if __name__ == "__main__":
    main(sys.argv[1:])
