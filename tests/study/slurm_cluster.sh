#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, on loopback, for the study tests:
#   slurm_cluster.sh start DIR   installs slurm-wlm and munge if missing (root), writes
#                                slurm.conf, starts munged, slurmctld and slurmd, waits for
#                                the node; prints the SLURM_CONF that clients need
#   slurm_cluster.sh stop DIR    stops the three daemons, copies their logs and slurm.conf
#                                into DIR and removes their runtime folder
# DIR may be deep and hold spaces. A Unix socket's path has at most 107 bytes (munge's
# socket, slurmd's spool/HOST_JOB.STEP of each job step), so the daemons' sockets, state,
# spool, pid files and logs live in a short folder, /tmp/dem-slurm.XXXXXX, named in
# DIR/runtime; stop (and a failed start) removes it. Nothing else is changed but the
# packages: no /etc/slurm, no system munge.
set -euo pipefail
cmd=${1:?usage: slurm_cluster.sh start|stop DIR}
dir=$(realpath -m "${2:?usage: slurm_cluster.sh start|stop DIR}")
log() { echo "[slurm] $*" >&2; }

stop() {
  [ -f "$dir/runtime" ] || return 0
  local run
  run=$(cat "$dir/runtime")
  case "$run" in /tmp/dem-slurm.*) ;; *) log "$dir/runtime: not a runtime folder: $run"; return 1 ;; esac
  for d in slurmd slurmctld munged; do
    f=$run/$d.pid
    [ -f "$f" ] || continue
    pid=$(cat "$f")
    kill "$pid" 2>/dev/null || true
    for _ in $(seq 50); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    kill -9 "$pid" 2>/dev/null || true
  done
  cp "$run"/*.log "$run/slurm.conf" "$dir/" 2>/dev/null || true
  rm -rf "$run" "$dir/runtime"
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
    >"/tmp/slurm-apt.log" 2>&1 || { tail -n 30 /tmp/slurm-apt.log >&2; exit 1; }
fi

mkdir -p "$dir"
stop  # daemons of an earlier start in this folder
run=$(mktemp -d /tmp/dem-slurm.XXXXXX)  # /tmp, not TMPDIR: that may be deep too
echo "$run" > "$dir/runtime"
trap 'stop' EXIT  # a failed start leaves no daemon and no folder
mkdir -p "$run"/{state,spool,munge}
chmod 711 "$run" "$run/munge"  # clients of other users reach munge's socket
# A key of our own, so that a system munge (if any) is neither needed nor touched.
dd if=/dev/urandom of="$run/munge/munge.key" bs=1024 count=1 status=none
chmod 400 "$run/munge/munge.key"
host=$(hostname -s)
cpus=$(nproc)
mem=$(( $(awk '/MemTotal/ {print $2}' /proc/meminfo) / 1024 - 1024 ))
# Two free ports off Slurm's defaults (6817/6818), so that a real cluster's daemons, or
# another test's, are not in the way.
busy=$(ss -Htan 2>/dev/null | awk '{ sub(/.*:/, "", $4); print $4 }' | sort -u)
port=${SLURM_TEST_PORT:-16817}
while grep -qx -e "$port" -e "$((port + 1))" <<< "$busy"; do port=$((port + 2)); done
cat > "$run/slurm.conf" <<CONF
ClusterName=dem2d-test
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=root
AuthType=auth/munge
AuthInfo=socket=$run/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$run/state
SlurmdSpoolDir=$run/spool
SlurmctldPidFile=$run/slurmctld.pid
SlurmdPidFile=$run/slurmd.pid
SlurmctldLogFile=$run/slurmctld.log
SlurmdLogFile=$run/slurmd.log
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
export SLURM_CONF=$run/slurm.conf

munged --force --key-file="$run/munge/munge.key" --socket="$run/munge/munge.socket" \
  --pid-file="$run/munged.pid" --log-file="$run/munged.log" --seed-file="$run/munge/munge.seed"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"
for _ in $(seq 60); do
  state=$(sinfo -h -N -o %T 2>/dev/null | head -n1 || true)
  case "$state" in idle|mixed|allocated)
    log "node $host $state ($cpus CPUs, port $port); SLURM_CONF=$SLURM_CONF; logs into $dir at stop"
    trap - EXIT; echo "$SLURM_CONF"; exit 0 ;;
  esac
  sleep 1
done
log "the node did not come up (state: ${state:-none}); logs:"
tail -n 20 "$run"/slurmctld.log "$run"/slurmd.log "$run"/munged.log >&2 || true
exit 1
