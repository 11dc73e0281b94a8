#!/usr/bin/env bash
# A one-node Slurm on this machine for the tests (tests/batch.rs submits a real job
# array to it): `slurm-local.sh start DIR` starts a munged of its own (its socket, key
# copy, pid, log and seed files in DIR/munge), slurmctld and slurmd on two TCP ports that
# are free, with a configuration in DIR, and prints the environment to use them
# (SLURM_CONF, MAPF_SAT_SLURM=1); `slurm-local.sh stop DIR` stops what start started, by
# the pids it wrote. Two runs with their own DIRs do not touch each other's daemons, nor
# the system's munged. Any failure exits 1 with the daemon's own words on stderr. Needs
# root and Debian's slurmctld, slurmd, slurm-client and munge
# (scripts/install-solvers.sh).
set -euo pipefail
cmd=${1:?usage: slurm-local.sh start|stop DIR} dir=${2:?usage: slurm-local.sh start|stop DIR}

stop() {
  for pid_file in "$dir/slurmd.pid" "$dir/slurmctld.pid" "$dir/munge/munged.pid"; do
    if [ -f "$pid_file" ]; then
      pid=$(cat "$pid_file")
      kill "$pid" 2>/dev/null || true
      # slurmctld writes its state as it exits: DIR may be removed only once it is gone
      # (a test run once failed on `rm -rf DIR`: "state: Directory not empty").
      for _ in $(seq 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
      rm -f "$pid_file"
    fi
  done
}

fail() {
  echo "slurm-local.sh: $1" >&2
  shift
  for log in "$@"; do
    [ -f "$log" ] && tail -20 "$log" >&2
  done
  stop
  exit 1
}

# Prints a TCP port nobody listens on (the kernel's pick); the daemons bind it moments
# later, and a port taken meanwhile makes them fail with their own message.
free_port() {
  python3 -c 'import socket; s = socket.socket(); s.bind(("", 0)); print(s.getsockname()[1])'
}

if [ "$cmd" = stop ]; then stop; exit 0; fi
[ "$cmd" = start ] || { echo "slurm-local.sh: unknown command $cmd" >&2; exit 2; }

mkdir -p "$dir/state" "$dir/spool" "$dir/log"
# munged runs as the munge user and wants a folder of its own that everyone may pass
# through (to reach the socket) and only it may write; DIR (mktemp's 0700) must let it
# through too.
chmod 0711 "$dir"
install -d -o munge -g munge -m 0711 "$dir/munge"
[ -s /etc/munge/munge.key ] || { mungekey --create >/dev/null 2>&1 || /usr/sbin/create-munge-key; } \
  || fail "no munge key and none could be created"
install -o munge -g munge -m 0400 /etc/munge/munge.key "$dir/munge/munge.key"
socket=$dir/munge/munge.socket
runuser -u munge -- /usr/sbin/munged --socket="$socket" --key-file="$dir/munge/munge.key" \
  --pid-file="$dir/munge/munged.pid" --log-file="$dir/munge/munged.log" \
  --seed-file="$dir/munge/munged.seed" 2>"$dir/log/munged.err" \
  || fail "munged did not start:" "$dir/log/munged.err" "$dir/munge/munged.log"
munge -n -S "$socket" | unmunge -S "$socket" >/dev/null 2>&1 \
  || fail "the munged at $socket does not answer:" "$dir/munge/munged.log"

ctld_port=$(free_port) slurmd_port=$(free_port)
[ "$ctld_port" != "$slurmd_port" ] || slurmd_port=$(free_port)
host=$(hostname -s)
cat >"$dir/slurm.conf" <<CONF
ClusterName=mapf-sat-test
SlurmctldHost=$host
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
MpiDefault=none
ReturnToService=2
NodeName=$host CPUs=$(nproc) State=UNKNOWN
PartitionName=batch Nodes=ALL Default=YES MaxTime=INFINITE State=UP
CONF
export SLURM_CONF=$dir/slurm.conf
slurmctld -f "$SLURM_CONF" 2>"$dir/log/slurmctld.err" \
  || fail "slurmctld did not start (port $ctld_port):" "$dir/log/slurmctld.err" "$dir/log/slurmctld.log"
slurmd -f "$SLURM_CONF" 2>"$dir/log/slurmd.err" \
  || fail "slurmd did not start (port $slurmd_port):" "$dir/log/slurmd.err" "$dir/log/slurmd.log"
for _ in $(seq 1 60); do
  if sinfo -h -o %T 2>/dev/null | grep -qx idle; then
    echo "export SLURM_CONF=$SLURM_CONF MAPF_SAT_SLURM=1"
    exit 0
  fi
  sleep 0.5
done
sinfo >&2 || true
fail "the node did not become idle in 30 s:" "$dir/log/slurmctld.log" "$dir/log/slurmd.log"
