#!/usr/bin/env bash
# The study engine on a real Slurm: starts a one-node cluster on this machine
# (slurm_cluster.sh: slurm-wlm and munge from Debian, slurmctld and slurmd on loopback),
# submits the four-seed study with --slurm, waits, checks the aggregate against the runs
# and every run against the same study run locally; then a study with a run that blows up
# under Slurm ends with that run reported, not with a wait, and so does a study whose job
# cannot start (held). Everything happens in a folder over 150 characters deep with a
# space in its path, as a deep build folder is: the daemons' sockets must not be there.
# Stops the daemons at the end.
# Needs root (it installs packages and starts slurmd). Usage: slurm.sh DEM_BIAXIAL DEM_ANALYZE WORKDIR
set -euo pipefail
app=$(realpath "$1") analyzer=$(realpath "$2") base=$(realpath -m "$3")
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
work="$base/a deep folder"
while [ ${#work} -le 150 ]; do work="$work/deeper"; done
rm -rf "$base" && mkdir -p "$work"
trap 'bash "$here/slurm_cluster.sh" stop "$work/cluster"' EXIT
trap 'exit 1' INT TERM  # so that the daemons are stopped then too
export SLURM_CONF
SLURM_CONF=$(bash "$here/slurm_cluster.sh" start "$work/cluster")
study() { timeout 600 /usr/bin/python3 "$root/study/study.py" "$@" --app "$app" --analyzer "$analyzer" -q; }
echo "ok: the cluster runs from ${work@Q} (${#work} characters)"

study "$here/seeds.toml" --out "$work/slurm" --slurm 2> "$work/slurm.err" || { cat "$work/slurm.err"; fail "study through Slurm"; }
/usr/bin/python3 "$here/check_aggregate.py" "$work/slurm" 4
for s in 1 2 3 4; do
  grep -q "slurm job [0-9]" "$work/slurm/logs/seed$s.log" || fail "seed $s did not run as a Slurm job"
done
n=$(ls "$work"/slurm/logs/slurm-seed*-*.out | wc -l)
[ "$n" = 4 ] || fail "$n Slurm job outputs, expected 4"
study "$here/seeds.toml" --out "$work/local" --cores 2 2> /dev/null || fail "the same study locally"
for s in 1 2 3 4; do
  cmp "$work/slurm/runs/seed$s/timeseries.csv" "$work/local/runs/seed$s/timeseries.csv" || fail "seed $s: Slurm and local runs differ"
done
echo "ok: 4 runs as Slurm jobs, aggregate checked, identical to the local runs"

rc=0; study "$here/unstable.toml" --out "$work/unstable" --slurm 2> "$work/unstable.err" || rc=$?
[ "$rc" = 1 ] || { cat "$work/unstable.err"; fail "a failed Slurm job: exit $rc, expected 1"; }
grep -q "run unstable did not finish" "$work/unstable.err" || fail "the failed job is not reported"
[ -f "$work/unstable/runs/stable/summary.json" ] || fail "the stable run is gone"
echo "ok: a failed Slurm job reported, the other kept"

# A job that cannot start is held (a launch failure requeues it held): the study names the
# run and Slurm's reason within two minutes, cancels the job, exits 1.
t0=$(date +%s) rc=0
study "$here/held.toml" --out "$work/held" --slurm 2> "$work/held.err" || rc=$?
dt=$(( $(date +%s) - t0 ))
[ "$rc" = 1 ] || { cat "$work/held.err"; fail "a held Slurm job: exit $rc, expected 1"; }
[ "$dt" -le 120 ] || { cat "$work/held.err"; fail "a held Slurm job reported after $dt s"; }
grep -q "run held did not finish" "$work/held.err" || { cat "$work/held.err"; fail "the held run is not named"; }
grep -q "cannot start: PENDING, JobHeldUser" "$work/held.err" || { cat "$work/held.err"; fail "Slurm's reason is not given"; }
[ -z "$(squeue -h -n dem-held)" ] || fail "the held job is still queued"
echo "ok: a held Slurm job reported in $dt s with Slurm's reason, and cancelled"

run=$(cat "$work/cluster/runtime")
bash "$here/slurm_cluster.sh" stop "$work/cluster"
[ ! -e "$run" ] || fail "$run is left"
[ -s "$work/cluster/slurmd.log" ] || fail "slurmd's log is not in $work/cluster"
echo "ok: daemons stopped, $run removed, logs in the working folder"
