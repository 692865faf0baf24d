#!/usr/bin/env bash
# Stop the cluster .ci/slurm/start.sh started: cancel what is still queued, then stop slurmd,
# slurmctld and munged (by their pid files in $CPGQUAD_SLURM_DIR). The folder stays, logs and
# all, until the next start.sh replaces it.
set -euo pipefail

dir="${CPGQUAD_SLURM_DIR:-/tmp/cpgquad-slurm-$(id -u)}"
export SLURM_CONF="$dir/slurm.conf"
if [ -f "$SLURM_CONF" ] && command -v squeue >/dev/null; then
  squeue --noheader --format=%i 2>/dev/null | xargs --no-run-if-empty scancel || true
fi
for daemon in slurmd slurmctld munge/munged; do
  pidfile="$dir/$daemon.pid"
  [ -s "$pidfile" ] || continue
  pid="$(cat "$pidfile")"
  kill "$pid" 2>/dev/null || continue
  for _ in $(seq 100); do  # up to 10 s for a clean shutdown (slurmctld saves its state)
    kill -0 "$pid" 2>/dev/null || break
    sleep 0.1
  done
  kill -0 "$pid" 2>/dev/null && kill -9 "$pid"
  rm -f "$pidfile"
done
