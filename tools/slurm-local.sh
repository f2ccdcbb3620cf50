#!/usr/bin/env bash
# A one-node Slurm cluster on this machine, from Debian's packages (slurmctld, slurmd, slurm-client,
# munge), for CI and for trying the scripts `thinning sweep slurm` writes before using a real cluster.
#
#   tools/slurm-local.sh start               install what is missing (root, apt-get), start munged,
#                                            slurmctld and slurmd, wait until the node is idle
#   tools/slurm-local.sh stop                cancel all jobs, stop the daemons, remove the state directory
#   tools/slurm-local.sh wait JOBID [SECS]   wait for a job (every task of an array); nonzero if any task
#                                            did not complete with exit code 0, or after SECS (default 600)
#   tools/slurm-local.sh env                 print `export SLURM_CONF=...`: eval it before sbatch/squeue
#
# Everything lives in one state directory, $SLURM_LOCAL_DIR (default $TMPDIR/thinning-slurm or
# /tmp/thinning-slurm): slurm.conf, a private munge key and socket, the daemons' spool, state, pid and
# log files. The system's /etc/slurm and /etc/munge are neither read nor written, so a munged of the
# system's, if one runs, is left alone. One node named `hostname -s` (or localhost) on 127.0.0.1 with
# CPUs = nproc, each CPU a core, consumable cores (select/cons_tres, CR_Core: two 1-CPU tasks run at
# once on 2 CPUs), tasks pinned to their CPUs (task/affinity), no cgroups, no accounting.
# Ports: $SLURM_LOCAL_PORT and the next (default 6817, 6818).
# start and stop are idempotent; stop leaves no daemon of this cluster behind.
set -euo pipefail

STATE=${SLURM_LOCAL_DIR:-${TMPDIR:-/tmp}/thinning-slurm}
CONF=$STATE/slurm.conf
MARKER=$STATE/.thinning-slurm-local
PORT=${SLURM_LOCAL_PORT:-6817}
NODE=$(hostname -s 2>/dev/null || true)
NODE=${NODE:-localhost}
export SLURM_CONF=$CONF
# the daemons are in /usr/sbin, which a non-login shell's PATH may lack
export PATH=$PATH:/usr/sbin:/sbin

log() { echo "slurm-local: $*" >&2; }
die() { log "error: $*"; exit 1; }

# --- install ---------------------------------------------------------------------------------------

missing_packages() {
  local p
  for p in slurmctld slurmd slurm-client munge; do
    [ "$(dpkg-query -W -f='${db:Status-Status}' "$p" 2>/dev/null)" = installed ] || echo "$p"
  done
}

install_packages() {
  local missing
  missing=$(missing_packages | tr '\n' ' ')
  [ -z "${missing// }" ] && return 0
  [ "$(id -u)" = 0 ] || die "not installed: $missing(run as root, or install them with apt-get)"
  command -v apt-get >/dev/null || die "not installed: $missing(and no apt-get to install them)"
  log "installing $missing"
  # Keep the packages' maintainer scripts from starting Debian's own services: this script runs its
  # daemons with its own configuration. A policy-rc.d already present is left as it is.
  local policy=/usr/sbin/policy-rc.d ours=''
  if [ ! -e "$policy" ]; then
    printf '#!/bin/sh\nexit 101\n' >"$policy" && chmod 755 "$policy" && ours=1
    trap 'rm -f /usr/sbin/policy-rc.d' EXIT
  fi
  local rc=0
  export DEBIAN_FRONTEND=noninteractive
  # shellcheck disable=SC2086
  apt-get install -y -qq --no-install-recommends $missing >/dev/null 2>&1 \
    || { apt-get update -qq >/dev/null 2>&1 && apt-get install -y -qq --no-install-recommends $missing >/dev/null; } \
    || rc=$?
  if [ -n "$ours" ]; then
    rm -f "$policy"
    trap - EXIT
  fi
  [ "$rc" = 0 ] || die "apt-get install $missing failed (exit $rc)"
}

# --- daemons ---------------------------------------------------------------------------------------

# The pid in FILE if it names a live process called NAME (a stale file or a reused pid is ignored).
live_pid() {
  local file=$1 name=$2 pid
  [ -r "$file" ] || return 1
  pid=$(tr -dc 0-9 <"$file")
  [ -n "$pid" ] && [ "$(cat "/proc/$pid/comm" 2>/dev/null)" = "$name" ] && echo "$pid"
}

# Stop the daemons named by NAME=PIDFILE arguments, all at once (each takes ~2 s to shut down):
# SIGTERM, then SIGKILL to any still alive after 10 s.
stop_daemons() {
  local arg pid pids=()
  for arg in "$@"; do
    pid=$(live_pid "${arg#*=}" "${arg%%=*}") || continue
    kill -TERM "$pid" 2>/dev/null && pids+=("$pid")
  done
  for _ in $(seq 100); do
    alive "${pids[@]}" || return 0
    sleep 0.1
  done
  for pid in "${pids[@]}"; do
    [ -d "/proc/$pid" ] || continue
    log "$(cat "/proc/$pid/comm" 2>/dev/null) ($pid) ignored SIGTERM for 10 s: SIGKILL"
    kill -KILL "$pid" 2>/dev/null || true
  done
}

# Whether any of the pids is alive.
alive() {
  local pid
  for pid in "$@"; do
    [ -d "/proc/$pid" ] && return 0
  done
  return 1
}

running() {
  live_pid "$STATE/munged.pid" munged >/dev/null \
    && live_pid "$STATE/slurmctld.pid" slurmctld >/dev/null \
    && live_pid "$STATE/slurmd.pid" slurmd >/dev/null
}

# The node's state as sinfo reports it, empty while slurmctld does not answer.
node_state() { sinfo -h -N -n "$NODE" -o %T 2>/dev/null | head -n1 || true; }

print_logs() {
  local f
  for f in "$STATE"/munged.log "$STATE"/slurmctld.log "$STATE"/slurmd.log; do
    [ -s "$f" ] || continue
    echo "----- $f (last 40 lines)" >&2
    tail -n 40 "$f" >&2
  done
}

write_conf() {
  local cpus allowed task=task/none
  cpus=$(nproc)
  # task/affinity (sched_setaffinity, no cgroups) pins each task to the CPUs it was given, as a real
  # cluster does, so that a 1-CPU task sees 1 CPU (nproc, rayon's default pool) and two such tasks
  # do not share both; it maps CPUs 0..nproc-1, so only where those are the ones this process may use
  allowed=$(sed -n 's/^Cpus_allowed_list:[[:space:]]*//p' /proc/self/status)
  if [ "$allowed" = "0-$((cpus - 1))" ] || [ "$cpus-$allowed" = 1-0 ]; then
    task=task/affinity
  fi
  cat >"$CONF" <<EOF
# Written by tools/slurm-local.sh: a one-node cluster on 127.0.0.1, state under $STATE.
ClusterName=thinning-local
SlurmctldHost=$NODE(127.0.0.1)
SlurmctldPort=$PORT
SlurmdPort=$((PORT + 1))
SlurmUser=root
SlurmdUser=root
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$STATE/munge.socket
StateSaveLocation=$STATE/ctld
SlurmdSpoolDir=$STATE/slurmd
SlurmctldPidFile=$STATE/slurmctld.pid
SlurmdPidFile=$STATE/slurmd.pid
SlurmctldLogFile=$STATE/slurmctld.log
SlurmdLogFile=$STATE/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=$task
MpiDefault=none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# the node as configured here (nproc cores, 1 thread each), whatever hwloc finds: on a VM whose
# vCPUs are hyperthreads CR_Core would otherwise give a 1-CPU task a whole core of 2 CPUs
SlurmdParameters=config_overrides
ReturnToService=2
# finished jobs stay known to scontrol for 10 min (there is no accounting database)
MinJobAge=600
# a job whose afterok dependency failed is cancelled rather than left pending
DependencyParameters=kill_invalid_depend
SchedulerParameters=sched_interval=1
NodeName=$NODE NodeAddr=127.0.0.1 CPUs=$cpus Sockets=1 CoresPerSocket=$cpus ThreadsPerCore=1 RealMemory=1000 State=UNKNOWN
PartitionName=debug Nodes=$NODE Default=YES MaxTime=INFINITE State=UP
EOF
}

start() {
  install_packages
  if running && [ "$(node_state)" != "" ]; then
    log "already running (node $NODE: $(node_state)); SLURM_CONF=$CONF"
    return 0
  fi
  stop_cluster quiet
  # munged wants the directory of its socket open to all (every job's user talks to it)
  mkdir -p "$STATE"
  chmod 0755 "$STATE"
  : >"$MARKER"
  mkdir -m 0700 "$STATE/ctld" "$STATE/slurmd" "$STATE/munge"

  # munge: a fresh private key (the state directory is new), a socket of our own
  local key=$STATE/munge/munge.key
  if command -v mungekey >/dev/null; then
    mungekey --create --keyfile="$key"
  else
    dd if=/dev/urandom of="$key" bs=1024 count=1 status=none
  fi
  chmod 0400 "$key"
  munged --key-file="$key" --socket="$STATE/munge.socket" --pid-file="$STATE/munged.pid" \
    --log-file="$STATE/munged.log" --seed-file="$STATE/munge/munged.seed" \
    || { print_logs; stop_cluster quiet; die "munged did not start"; }
  munge -n -S "$STATE/munge.socket" | unmunge -S "$STATE/munge.socket" >/dev/null \
    || { print_logs; stop_cluster quiet; die "munge credentials do not round-trip"; }

  write_conf
  slurmctld -f "$CONF" || { print_logs; stop_cluster quiet; die "slurmctld did not start"; }
  slurmd -f "$CONF" -N "$NODE" || { print_logs; stop_cluster quiet; die "slurmd did not start"; }

  local state='' waited=0 why=''
  while :; do
    state=$(node_state)
    [ "$state" = idle ] && break
    # a daemon that cannot bind its port (another cluster's?) or read its configuration exits
    # (checked from 2 s on: a daemon writes its pid file only after it has forked)
    if [ "$waited" -ge 4 ] && ! running; then
      why="a daemon exited"
      break
    fi
    if [ "$waited" -ge 120 ]; then
      why="node $NODE is '${state:-not listed}' after 60 s, not idle"
      break
    fi
    sleep 0.5
    waited=$((waited + 1))
  done
  if [ -n "$why" ]; then
    log "$why"
    sinfo -N -l >&2 || true
    print_logs
    stop_cluster quiet
    die "the cluster did not come up"
  fi
  log "node $NODE idle ($(nproc) CPUs, partition debug); SLURM_CONF=$CONF"
}

# Cancel every job, wait (15 s at most) until they are gone, stop the three daemons, remove STATE.
stop_cluster() {
  local quiet=${1:-}
  if live_pid "$STATE/slurmctld.pid" slurmctld >/dev/null; then
    local jobs
    jobs=$(squeue -h -o %A 2>/dev/null | sort -u | tr '\n' ' ')
    if [ -n "${jobs// }" ]; then
      # shellcheck disable=SC2086
      scancel $jobs 2>/dev/null || true
      for _ in $(seq 30); do
        [ -z "$(squeue -h -o %A 2>/dev/null)" ] && break
        sleep 0.5
      done
    fi
  fi
  stop_daemons slurmd="$STATE/slurmd.pid" slurmctld="$STATE/slurmctld.pid" munged="$STATE/munged.pid"
  if [ -d "$STATE" ]; then
    # only a directory this script made (or an empty one) is removed
    if [ -e "$MARKER" ] || [ -z "$(ls -A "$STATE")" ]; then
      rm -rf "$STATE"
    else
      die "$STATE was not made by this script: not removed"
    fi
  fi
  [ -n "$quiet" ] || log "stopped"
}

# --- wait ------------------------------------------------------------------------------------------

# Job states of a job not yet over, and of one that ended without completing.
ACTIVE='PENDING|CONFIGURING|RUNNING|COMPLETING|SUSPENDED|REQUEUED|REQUEUE_HOLD|REQUEUE_FED|RESIZING'
ACTIVE+='|SIGNALING|STAGE_OUT|STOPPED'
FAILED='FAILED|TIMEOUT|CANCELLED|NODE_FAIL|OUT_OF_MEMORY|BOOT_FAIL|DEADLINE|PREEMPTED'

# Wait for job ID (for an array, every task) to leave the queue. A record is done when its JobState
# is final; success means every record COMPLETED with ExitCode=0:0.
wait_job() {
  local id=${1:?usage: slurm-local.sh wait JOBID [TIMEOUT_SECONDS]} timeout=${2:-600}
  [[ "$id" =~ ^[0-9]+$ ]] || die "JOBID must be a number (got '$id')"
  [[ "$timeout" =~ ^[0-9]+$ ]] || die "TIMEOUT must be whole seconds (got '$timeout')"
  local deadline=$((SECONDS + timeout)) out states
  while :; do
    if ! out=$(scontrol -o show job "$id" 2>&1); then
      # an unknown job fails at once; slurmctld not answering (busy, restarting) until the deadline
      grep -q 'Invalid job id' <<<"$out" && die "job $id: $out"
      [ "$SECONDS" -lt "$deadline" ] || die "job $id: $out (for $timeout s)"
      sleep 1
      continue
    fi
    states=$(grep -o 'JobState=[A-Z_]*' <<<"$out" | cut -d= -f2 | sort -u | tr '\n' ' ')
    if grep -q 'Reason=DependencyNeverSatisfied' <<<"$out"; then
      report_job "$out"
      die "job $id: its dependency can never be satisfied"
    fi
    if ! grep -Eq "JobState=($ACTIVE)" <<<"$out"; then
      if [ "$states" = "COMPLETED " ] && ! grep -Eq 'ExitCode=([1-9]|0:[1-9])' <<<"$out"; then
        log "job $id completed"
        return 0
      fi
      report_job "$out"
      die "job $id ended ${states% }"
    fi
    if [ "$SECONDS" -ge "$deadline" ]; then
      report_job "$out"
      die "job $id still ${states% } after $timeout s"
    fi
    sleep 1
  done
}

# One line per record of `scontrol -o show job`, and the tail of the output of each that failed.
report_job() {
  local line f
  while IFS= read -r line; do
    [ -n "$line" ] || continue
    grep -oE '(JobId|ArrayJobId|ArrayTaskId|JobState|Reason|ExitCode)=[^ ]*' <<<"$line" | tr '\n' ' ' >&2
    echo >&2
    if grep -Eq "JobState=($FAILED)" <<<"$line"; then
      # the value runs to the next " Key=" (a path may hold spaces)
      grep -oP '\bStd(Out|Err)=\K.*?(?= [A-Za-z]+=|$)' <<<"$line" | sort -u | while IFS= read -r f; do
        [ -s "$f" ] || continue
        echo "----- $f (last 20 lines)" >&2
        tail -n 20 "$f" >&2
      done
    fi
  done <<<"$1"
}

case "${1:-}" in
  start) start ;;
  stop) stop_cluster ;;
  wait) shift; wait_job "$@" ;;
  env) echo "export SLURM_CONF=$CONF" ;;
  *) echo "usage: $0 start | stop | wait JOBID [TIMEOUT_SECONDS] | env" >&2; exit 2 ;;
esac
