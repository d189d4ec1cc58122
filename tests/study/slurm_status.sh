#!/usr/bin/env bash
# study/slurm_status.py on the states Slurm shows (no Slurm needed: scontrol, sacct and
# scancel are stand-ins that print recorded answers). A job requeued held after a launch
# failure (the line is Slurm 22.05's, from slurmd failing to create its step's socket) or
# held by a user or an admin is failed with Slurm's reason, cancelled, and its run's log
# says why; pending, running and completed jobs are not; a job gone from scontrol is
# looked up in sacct, and one unknown to both is failed.
# Usage: slurm_status.sh WORKDIR
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
work=$(realpath -m "$1")
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work/bin" "$work/study/logs"
# The stand-ins answer from $work/scontrol.out and $work/sacct.out (missing: job unknown).
cat > "$work/bin/scontrol" <<SH
#!/bin/sh
[ -f "$work/scontrol.out" ] || { echo "slurm_load_jobs error: Invalid job id specified" >&2; exit 1; }
cat "$work/scontrol.out"
SH
cat > "$work/bin/sacct" <<SH
#!/bin/sh
[ -f "$work/sacct.out" ] || { echo "Slurm accounting storage is disabled" >&2; exit 1; }
cat "$work/sacct.out"
SH
cat > "$work/bin/scancel" <<SH
#!/bin/sh
echo "\$@" >> "$work/scancel.calls"
SH
chmod +x "$work/bin/"*
export PATH="$work/bin:$PATH"

# check NAME SCONTROL_LINE SACCT_LINE EXPECTED [REASON]: the printed status, the reason on
# stderr and in the run's log, scancel for a job that cannot start.
check() {
  rm -f "$work/scontrol.out" "$work/sacct.out" "$work/scancel.calls" "$work/study/logs/run.log"
  [ -z "$2" ] || echo "$2" > "$work/scontrol.out"
  [ -z "$3" ] || echo "$3" > "$work/sacct.out"
  got=$(/usr/bin/python3 "$root/study/slurm_status.py" --folder "$work/study" '42;cluster' 2> "$work/err")
  [ "$got" = "$4" ] || fail "$1: $got, expected $4 ($(cat "$work/err"))"
  if [ -n "${5:-}" ]; then
    grep -qF "$5" "$work/err" || fail "$1: stderr lacks '$5': $(cat "$work/err")"
    if grep -q 'dem-run' <<< "$2$3"; then grep -qF "$5" "$work/study/logs/run.log" || fail "$1: the run's log lacks '$5'"; fi
  fi
  case "${5:-}" in
    *"cannot start"*) grep -qx 42 "$work/scancel.calls" || fail "$1: not cancelled" ;;
    *) [ ! -f "$work/scancel.calls" ] || fail "$1: cancelled" ;;
  esac
  echo "ok: $1: $got"
}
job() { echo "JobId=42 JobName=dem-run UserId=u(1) GroupId=u(1) MCS_label=N/A $1 Dependency=(null) Requeue=1 Restarts=$2 BatchFlag=1 WorkDir=/a b/c StdOut=/a b/c/logs/slurm-run-42.out"; }

check "launch failed, requeued held" "$(job 'Priority=0 Nice=0 Account=(null) QOS=(null) JobState=PENDING Reason=launch_failed_requeued_held' 1)" "" \
  failed "job 42 (run run) cannot start: PENDING, launch failed requeued held"
check "held by the user" "$(job 'Priority=0 Nice=0 JobState=PENDING Reason=JobHeldUser' 0)" "" failed "cannot start: PENDING, JobHeldUser"
check "held by an admin" "$(job 'Priority=0 Nice=0 JobState=PENDING Reason=JobHeldAdmin' 0)" "" failed "cannot start: PENDING, JobHeldAdmin"
check "requeue hold" "$(job 'Priority=0 Nice=0 JobState=REQUEUE_HOLD Reason=job_requeued_in_held_state' 1)" "" failed "cannot start: REQUEUE_HOLD"
check "special exit" "$(job 'Priority=0 Nice=0 JobState=SPECIAL_EXIT Reason=None' 1)" "" failed "cannot start: SPECIAL_EXIT"
check "pending for resources" "$(job 'Priority=4294901758 Nice=0 JobState=PENDING Reason=Resources' 0)" "" running
check "requeued, pending until its begin time" "$(job 'Priority=4294901758 Nice=0 JobState=PENDING Reason=BeginTime' 1)" "" running
check "running" "$(job 'Priority=4294901758 Nice=0 JobState=RUNNING Reason=None' 0)" "" running
check "completed" "$(job 'Priority=4294901758 Nice=0 JobState=COMPLETED Reason=None' 0)" "" success
check "failed" "$(job 'Priority=4294901758 Nice=0 JobState=FAILED Reason=NonZeroExitCode' 0)" "" failed "job 42 (run run) FAILED, NonZeroExitCode"
check "gone from scontrol, in sacct" "" "TIMEOUT|dem-run|None" failed "job 42 (run run) TIMEOUT"
check "gone from scontrol, completed in sacct" "" "COMPLETED|dem-run|None" success
check "unknown to both" "" "" failed "job 42 unknown to scontrol and sacct"
