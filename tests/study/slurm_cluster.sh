#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, on loopback, for the study tests:
#   slurm_cluster.sh start DIR   installs slurm-wlm and munge if missing (root), writes
#                                DIR/slurm.conf, starts munged, slurmctld and slurmd with
#                                their state, logs and sockets in DIR, waits for the node
#   slurm_cluster.sh stop DIR    stops the three daemons
# Clients find the cluster through SLURM_CONF=DIR/slurm.conf (printed by start).
# Nothing outside DIR is changed but the packages: no /etc/slurm, no system munge.
set -euo pipefail
cmd=${1:?usage: slurm_cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: slurm_cluster.sh start|stop DIR}")
log() { echo "[slurm] $*" >&2; }

stop() {
  for d in slurmd slurmctld munged; do
    f=$dir/$d.pid
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
    rm -f "$f"
  done
}

case "$cmd" in
stop) stop; exit 0 ;;
start) ;;
*) echo "usage: slurm_cluster.sh start|stop DIR" >&2; exit 2 ;;
esac

[ "$(id -u)" -eq 0 ] || { echo "slurm_cluster.sh: the daemons need root (slurmd runs jobs as their user)" >&2; exit 1; }
if ! command -v slurmctld >/dev/null || ! command -v munged >/dev/null || ! command -v ss >/dev/null; then
  log "installing slurm-wlm and munge"
  export DEBIAN_FRONTEND=noninteractive
  { apt-get update -qq && apt-get install -y -qq --no-install-recommends slurm-wlm munge iproute2; } \
    >"${TMPDIR:-/tmp}/slurm-apt.log" 2>&1 || { tail -n 30 "${TMPDIR:-/tmp}/slurm-apt.log" >&2; exit 1; }
fi

mkdir -p "$dir"/{state,spool,munge}
chmod 711 "$dir/munge"
# A key of our own, so that a system munge (if any) is neither needed nor touched.
[ -f "$dir/munge/munge.key" ] || { dd if=/dev/urandom of="$dir/munge/munge.key" bs=1024 count=1 status=none; chmod 400 "$dir/munge/munge.key"; }
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
# Two free ports off Slurm's defaults (6817/6818), so that a real cluster's daemons, or
# another test's, are not in the way.
busy=$(ss -Htan 2>/dev/null | awk '{ sub(/.*:/, "", $4); print $4 }' | sort -u)
port=${SLURM_TEST_PORT:-16817}
while grep -qx -e "$port" -e "$((port + 1))" <<< "$busy"; do port=$((port + 2)); done
cat > "$dir/slurm.conf" <<CONF
ClusterName=dem2d-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/slurmctld.log
SlurmdLogFile=$dir/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
ReturnToService=2
SlurmdTimeout=30
InactiveLimit=0
KillWait=5
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus RealMemory=$mem State=UNKNOWN
PartitionName=test Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf

stop  # daemons of an earlier start in this folder
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/munged.pid" --log-file="$dir/munged.log" --seed-file="$dir/munge/munge.seed"
slurmctld -f "$dir/slurm.conf"
slurmd -f "$dir/slurm.conf"
for _ in $(seq 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null | head -n1 || true)
  case "$state" in idle|mixed|allocated) log "node $host $state ($cpus CPUs, port $port); SLURM_CONF=$dir/slurm.conf"; echo "$dir/slurm.conf"; exit 0 ;; esac
  sleep 1
done
log "the node did not come up (state: ${state:-none}); logs:"
tail -n 20 "$dir"/slurmctld.log "$dir"/slurmd.log "$dir"/munged.log >&2 || true
stop
exit 1
