#!/usr/bin/env bash
# Start a single-node SLURM cluster on this host (munged, slurmctld, slurmd as background
# processes, no systemd), for the SLURM tests and for trying the cluster path by hand.
#
#   .ci/slurm/start.sh            # prints the line to eval, e.g. export SLURM_CONF=...
#   eval "$(.ci/slurm/start.sh)"  # then sinfo / sbatch / cpgquad-coopt hydra/launcher=slurm
#   .ci/slurm/stop.sh
#
# Everything (config, munge key and socket, state, spool, logs) lives in one folder,
# $CPGQUAD_SLURM_DIR (default /tmp/cpgquad-slurm-<uid>); nothing under /etc is touched, so the
# clients find this cluster through SLURM_CONF. The node is this host as slurmd -C sees it
# (hostname, cores, memory); the ports are free ones picked at start, so two clusters (two
# test sessions) can run side by side. Needs Debian's slurm-wlm and munge.
set -euo pipefail

dir="${CPGQUAD_SLURM_DIR:-/tmp/cpgquad-slurm-$(id -u)}"
for binary in munged mungekey slurmctld slurmd sinfo; do
  command -v "$binary" >/dev/null || {
    echo "start.sh: $binary not found; install the Debian packages slurm-wlm and munge" >&2
    exit 1
  }
done
if [ -s "$dir/slurmctld.pid" ] && kill -0 "$(cat "$dir/slurmctld.pid")" 2>/dev/null; then
  echo "start.sh: a cluster already runs from $dir (stop it with .ci/slurm/stop.sh)" >&2
  exit 1
fi
rm -rf "$dir"
mkdir -p "$dir"/{munge,state,spool,log}
chmod 700 "$dir" "$dir/munge"

# munge: a key of our own and a socket inside $dir. --force: munged refuses to run as root or
# with the key under /tmp otherwise; both are fine for a throw-away test cluster.
mungekey --create --keyfile="$dir/munge/munge.key"
munged --force --key-file="$dir/munge/munge.key" --socket="$dir/munge/munge.socket" \
  --pid-file="$dir/munge/munged.pid" --log-file="$dir/log/munged.log" \
  --seed-file="$dir/munge/munged.seed"

read -r ctld_port slurmd_port < <(python3 -c '
import socket
socks = [socket.socket() for _ in range(2)]
for s in socks:
    s.bind(("", 0))
print(*(s.getsockname()[1] for s in socks))')

node="$(slurmd -C | head -n 1)"  # NodeName=<host> CPUs=.. Boards=.. ... RealMemory=..
host="$(hostname -s)"
cat >"$dir/slurm.conf" <<CONF
# Written by .ci/slurm/start.sh: a single-node test cluster; see the comments for each choice.
ClusterName=cpgquad
SlurmctldHost=$host
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
# CI runs as root; the daemons run as root and so do the jobs of a root submitter.
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
AuthInfo=socket=$dir/munge/munge.socket
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
# No mail on this host.
MailProg=/bin/true
# No cgroups in containers: track and bind processes the plain way.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
MpiDefault=none
# Cores and memory are consumable: a job gets the cpus and memory it asks for, as on a real cluster.
SelectType=select/cons_tres
SelectTypeParameters=CR_Core_Memory
SchedulerType=sched/backfill
# No slurmdbd: sacct has nothing to read (submitit then watches squeue and its result files).
AccountingStorageType=accounting_storage/none
JobAcctGatherType=jobacct_gather/none
JobCompType=jobcomp/none
# A killed job (scontrol requeue, pre-emption) gets SIGTERM, then SIGKILL after KillWait
# seconds; submitit ignores SIGTERM, so a short wait makes a requeue quick.
KillWait=2
JobRequeue=1
# A node that was down comes back by itself when its slurmd registers.
ReturnToService=2
SlurmdTimeout=60
$node
PartitionName=debug Nodes=$host Default=YES MaxTime=INFINITE State=UP
CONF

export SLURM_CONF="$dir/slurm.conf"
slurmctld -f "$SLURM_CONF"
slurmd -f "$SLURM_CONF"

for _ in $(seq 120); do
  if [ "$(sinfo --noheader --nodes="$host" --format=%t 2>/dev/null)" = "idle" ]; then
    echo "export SLURM_CONF=$SLURM_CONF"
    exit 0
  fi
  sleep 0.5
done
echo "start.sh: node $host did not become idle in 60 s; see $dir/log/" >&2
sinfo >&2 || true
exit 1
