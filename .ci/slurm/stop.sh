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
alive() {  # any of these processes still there?
  local pid
  for pid in "$@"; do kill -0 "$pid" 2>/dev/null && return 0; done
  return 1
}
stop() {  # TERM the daemons of these pid files together; KILL what is left after 10 s
  local pids=() pidfile pid
  for pidfile in "$@"; do
    [ -s "$pidfile" ] && pids+=("$(cat "$pidfile")") && rm -f "$pidfile"
  done
  [ ${#pids[@]} -gt 0 ] || return 0
  kill "${pids[@]}" 2>/dev/null || true
  for _ in $(seq 100); do  # slurmctld saves its state on the way out
    alive "${pids[@]}" || break
    sleep 0.1
  done
  for pid in "${pids[@]}"; do
    if alive "$pid"; then kill -9 "$pid"; fi
  done
}
stop "$dir/slurmd.pid" "$dir/slurmctld.pid"
stop "$dir/munge/munged.pid"  # last: the slurm daemons authenticate through it until they end
