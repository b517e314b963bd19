#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, for tests and trials, with nothing outside one folder:
#   tools/slurm_local.sh up DIR     starts munged, slurmctld and slurmd (in the foreground of their
#                                   own processes, PIDs in DIR/pids), waits until the node is idle,
#                                   and writes DIR/env (source it: SLURM_CONF for sbatch, squeue...)
#   tools/slurm_local.sh down DIR   stops them by those PIDs (TERM, then KILL after 5 s)
# Exit status of `up`: 0 ready, 1 failed (the daemons' logs are in DIR), 77 Slurm is not
# installed (tools/setup.sh installs slurm-wlm and munge).
# Why each setting (found on Debian 12 without an init system): see the comments below.
set -euo pipefail

usage() { echo "usage: $0 up|down DIR" >&2; exit 2; }
[[ $# -eq 2 ]] || usage
action=$1
dir=$(mkdir -p "$2" && cd "$2" && pwd)

stop_all() {
  [[ -f $dir/pids ]] || return 0
  local pids
  pids=$(tac "$dir/pids")  # slurmd, slurmctld, then munged
  for pid in $pids; do kill -TERM "$pid" 2>/dev/null || true; done
  for _ in $(seq 50); do
    local alive=0
    for pid in $pids; do kill -0 "$pid" 2>/dev/null && alive=1; done
    (( alive )) || break
    sleep 0.1
  done
  for pid in $pids; do kill -KILL "$pid" 2>/dev/null || true; done
  rm -f "$dir/pids"
}

if [[ $action == down ]]; then
  stop_all
  exit 0
fi
[[ $action == up ]] || usage

for program in munged slurmctld slurmd sbatch squeue sinfo; do
  if ! command -v "$program" > /dev/null; then
    echo "slurm_local: $program is not installed (tools/setup.sh installs slurm-wlm and munge)" >&2
    exit 77
  fi
done
[[ ! -f $dir/pids ]] || { echo "slurm_local: $dir already runs a cluster (down first)" >&2; exit 1; }

# A port nobody listens on: a connection to it is refused.
port_in_use() { (exec 3<> "/dev/tcp/127.0.0.1/$1") 2> /dev/null; }
free_port() {
  local port
  for _ in $(seq 100); do
    port=$(( 20000 + RANDOM % 30000 ))
    port_in_use "$port" || port_in_use "$((port + 1))" || { echo "$port"; return 0; }
  done
  echo "slurm_local: no free port found" >&2
  return 1
}

mkdir -p "$dir/munge" "$dir/state" "$dir/spool" "$dir/log"
# munged talks through a socket that every client (sbatch, slurmd's jobs) must reach: its folder
# world-executable; the key readable by munged's user only (it refuses anything looser).
chmod 0755 "$dir" "$dir/munge"
head -c 1024 /dev/urandom > "$dir/munge/munge.key"
chmod 0600 "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
: > "$dir/pids"

munged --foreground --force --socket="$socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munge.seed" > "$dir/log/munged.out" 2>&1 &
echo $! >> "$dir/pids"
for _ in $(seq 50); do [[ -S $socket ]] && break; sleep 0.1; done
[[ -S $socket ]] || { echo "slurm_local: munged did not start (see $dir/log/munged.log)" >&2; stop_all; exit 1; }

host=$(hostname -s)
ctld_port=$(free_port)
slurmd_port=$(free_port)
while [[ $slurmd_port == "$ctld_port" ]]; do slurmd_port=$(free_port); done
# The node as slurmd sees it, without RealMemory: a test machine's free memory moves, and a node
# reporting less than its line says is drained.
node_line=$(slurmd -C | head -n 1 | sed -E 's/ RealMemory=[0-9]+//')
conf=$dir/slurm.conf
cat > "$conf" <<CONF
ClusterName=darkroomtest
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$(id -un)
SlurmdUser=$(id -un)
# The folder's own munged: its socket named for the daemons and for every client.
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No cgroups in a container: plain process groups, no task confinement, no accounting.
ProctrackType=proctrack/pgid
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SelectType=select/cons_tres
SelectTypeParameters=CR_CPU
# Start jobs the moment they are submitted (the defaults batch them up for seconds).
SchedulerType=sched/builtin
SchedulerParameters=batch_sched_delay=0,sched_min_interval=0
SchedulerTimeSlice=5
ReturnToService=2
KillWait=5
MinJobAge=600
$node_line State=UNKNOWN
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

slurmctld -D -i -f "$conf" > "$dir/log/slurmctld.out" 2>&1 &
echo $! >> "$dir/pids"
slurmd -D -f "$conf" -N "$host" > "$dir/log/slurmd.out" 2>&1 &
echo $! >> "$dir/pids"

{
  echo "export SLURM_CONF=$conf"
} > "$dir/env"
export SLURM_CONF=$conf
for _ in $(seq 150); do
  state=$(sinfo --noheader --format=%T 2> /dev/null | head -n 1 || true)
  [[ $state == idle ]] && { echo "slurm_local: cluster up in $dir (node $host, port $ctld_port)"; exit 0; }
  sleep 0.2
done
echo "slurm_local: the node did not become idle in 30 s (state '${state:-none}'; logs in $dir/log)" >&2
stop_all
exit 1
