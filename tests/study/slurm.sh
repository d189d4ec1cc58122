#!/usr/bin/env bash
# The study engine on a real Slurm: starts a one-node cluster on this machine
# (slurm_cluster.sh: slurm-wlm and munge from Debian, slurmctld and slurmd on loopback),
# submits the four-seed study with --slurm, waits, checks the aggregate against the runs
# and every run against the same study run locally; then a study with a run that blows up
# under Slurm ends with that run reported, not with a wait. Stops the daemons at the end.
# Needs root (it installs packages and starts slurmd). Usage: slurm.sh DEM_BIAXIAL DEM_ANALYZE WORKDIR
set -euo pipefail
app=$(realpath "$1") analyzer=$(realpath "$2") work=$(realpath -m "$3")
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work" && mkdir -p "$work"
trap 'bash "$here/slurm_cluster.sh" stop "$work/cluster"' EXIT
export SLURM_CONF
SLURM_CONF=$(bash "$here/slurm_cluster.sh" start "$work/cluster")
study() { timeout 600 /usr/bin/python3 "$root/study/study.py" "$@" --app "$app" --analyzer "$analyzer" -q; }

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
