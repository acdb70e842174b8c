#!/usr/bin/env bash
# A single-node Slurm cluster on this machine, everything in one state folder, for tests and for
# trying `carbench sweep --slurm` without a real cluster (docs/sweeps.md).
#
# Usage:
#   scripts/slurm-local.sh start DIR    # munged + slurmctld + slurmd; returns when sinfo shows the node idle
#   scripts/slurm-local.sh stop DIR     # cancels the jobs, stops the daemons, checks nothing is left running
#   scripts/slurm-local.sh status DIR   # the cluster's processes and sinfo; exit 0 when it is up
# then, in the shell that submits:  export SLURM_CONF=DIR/slurm.conf   (start prints it)
#
# Needs Debian's slurm-wlm and munge (scripts/install-deps.sh --slurm installs them). The daemons
# run as the calling user (root in CI); the node has this machine's real CPU count; one partition
# "carbench" (default, MaxTime 02:00:00 enforced at submission); no accounting, no cgroups.
# Every process of the cluster carries CARBENCH_SLURM_LOCAL=DIR in its environment, and stop uses
# it to find them, so two clusters (or a real one on the same machine) never mix.
# Exit codes: 0 done, 1 the cluster could not start or something was left running, 2 bad usage.
set -euo pipefail

usage() {
  sed -n '2,/^set -euo/p' "$0" | sed '$d; s/^# \{0,1\}//' >&2
  exit 2
}

[[ $# -eq 2 ]] || usage
action=$1
dir=$2
case "$action" in start | stop | status) ;; *) usage ;; esac
# Our own children (tr, grep, sleep) must not carry the marker: stop would take them for the cluster's.
unset CARBENCH_SLURM_LOCAL
[[ -n "$dir" ]] || usage
mkdir -p "$dir"
dir=$(cd "$dir" && pwd)
conf="$dir/slurm.conf"
sock="$dir/munge/munge.socket"

say() { echo "slurm-local: $*" >&2; }

# Pids of every process whose environment names this cluster's folder (daemons, job steps, jobs),
# but not this script, its own subshells (a fork shows the environment bash was started with) or
# the program that called it (a test that submits with the marker set).
cluster_pids() {
  local pid
  { grep -l -s -z -x -F "CARBENCH_SLURM_LOCAL=$dir" /proc/[0-9]*/environ || true; } | sed 's|^/proc/\([0-9]*\)/environ$|\1|' |
    while read -r pid; do
      [[ -e "/proc/$pid/stat" ]] || continue  # ended since grep saw it
      descends_from_self "$pid" || [[ "$pid" == "$PPID" ]] || echo "$pid"
    done
}

# Whether `pid` is this script or one of its descendants (up to 5 generations).
descends_from_self() {
  local p=$1 stat i
  for ((i = 0; i < 6; i++)); do
    [[ "$p" == "$$" ]] && return 0
    [[ -n "$p" && "$p" != 0 && "$p" != 1 ]] || return 1
    { stat=$(<"/proc/$p/stat"); } 2>/dev/null || return 1
    stat=${stat##*) }
    read -r _ p _ <<<"$stat"
  done
  return 1
}

# A TCP port on 127.0.0.1 that nothing listens on, from a range that depends on the folder.
free_port() {
  local start=$1 p
  for ((p = start; p < start + 200; p++)); do
    if ! (exec 3<>"/dev/tcp/127.0.0.1/$p") 2>/dev/null; then
      echo "$p"
      return
    fi
  done
  say "no free TCP port in $start-$((start + 199))"
  exit 1
}

check_tools() {
  local t missing=()
  for t in munged munge slurmctld slurmd sbatch sinfo squeue scancel; do
    command -v "$t" >/dev/null || missing+=("$t")
  done
  if [[ ${#missing[@]} -gt 0 ]]; then
    say "not installed: ${missing[*]} (scripts/install-deps.sh --slurm installs slurm-wlm and munge)"
    exit 1
  fi
}

write_munge_key() {
  mkdir -p "$dir/munge"
  chmod 700 "$dir/munge"
  if [[ ! -s "$dir/munge/munge.key" ]]; then
    head -c 1024 /dev/urandom >"$dir/munge/munge.key"
    chmod 400 "$dir/munge/munge.key"
  fi
}

write_conf() {
  local host user cpus base ctld_port slurmd_port
  host=$(hostname -s)
  user=$(id -un)
  cpus=$(nproc --all)
  base=$((20000 + $(printf '%s' "$dir" | cksum | cut -d' ' -f1) % 20000))
  ctld_port=$(free_port "$base")
  slurmd_port=$(free_port $((ctld_port + 1)))
  mkdir -p "$dir/state" "$dir/spool" "$dir/log"
  cat >"$conf" <<EOF
# Written by scripts/slurm-local.sh: a single-node cluster in $dir
ClusterName=carbench
SlurmctldHost=$host(127.0.0.1)
SlurmctldPort=$ctld_port
SlurmdPort=$slurmd_port
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
AuthInfo=socket=$sock
CredType=cred/munge
StateSaveLocation=$dir/state
SlurmdSpoolDir=$dir/spool
SlurmctldPidFile=$dir/slurmctld.pid
SlurmdPidFile=$dir/slurmd.pid
SlurmctldLogFile=$dir/log/slurmctld.log
SlurmdLogFile=$dir/log/slurmd.log
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
SchedulerType=sched/backfill
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
MpiDefault=none
ReturnToService=2
EnforcePartLimits=ALL
MinJobAge=600
KillWait=5
SlurmctldTimeout=30
SlurmdTimeout=60
NodeName=$host NodeAddr=127.0.0.1 CPUs=$cpus State=UNKNOWN
PartitionName=carbench Nodes=$host Default=YES MaxTime=02:00:00 State=UP
EOF
}

node_state() { SLURM_CONF=$conf sinfo -h -N -o '%t' 2>/dev/null | head -1; }

start() {
  check_tools
  if [[ -n "$(cluster_pids)" ]]; then
    say "a cluster already runs in $dir (scripts/slurm-local.sh stop $dir)"
    exit 1
  fi
  write_munge_key
  write_conf
  export CARBENCH_SLURM_LOCAL=$dir SLURM_CONF=$conf
  munged --key-file "$dir/munge/munge.key" --socket "$sock" --pid-file "$dir/munge/munged.pid" \
    --log-file "$dir/log/munged.log" --seed-file "$dir/munge/munged.seed" -f ||
    { say "munged did not start: $(tail -3 "$dir/log/munged.log" 2>/dev/null)"; exit 1; }
  if ! munge -n --socket "$sock" | unmunge --socket "$sock" >/dev/null; then
    say "munge does not answer on $sock"
    stop_cluster
    exit 1
  fi
  slurmctld -f "$conf" || { say "slurmctld did not start"; fail_start; }
  slurmd -f "$conf" || { say "slurmd did not start"; fail_start; }
  local i state
  for ((i = 0; i < 300; i++)); do
    state=$(node_state)
    [[ "$state" == idle ]] && break
    sleep 0.1
  done
  if [[ "$state" != idle ]]; then
    say "the node is not idle after 30 s (state '${state:-none}')"
    fail_start
  fi
  say "up in $dir: node $(hostname -s), $(nproc --all) CPUs, partition carbench (sinfo: $state)"
  echo "export SLURM_CONF=$conf"
}

fail_start() {
  local f
  for f in "$dir"/log/slurmctld.log "$dir"/log/slurmd.log; do
    [[ -s "$f" ]] && { say "last lines of $f:"; tail -5 "$f" >&2; }
  done
  stop_cluster
  exit 1
}

# Cancels every job, stops the daemons (TERM, then KILL after 10 s) and anything else of the
# cluster, and checks that no process of it is left.
stop_cluster() {
  if [[ -f "$conf" ]] && [[ -n "$(cluster_pids)" ]]; then
    SLURM_CONF=$conf scancel --quiet --user="$(id -un)" 2>/dev/null || true
  fi
  local f pid i pids
  for f in slurmd.pid slurmctld.pid munge/munged.pid; do
    pid=$(cat "$dir/$f" 2>/dev/null || true)
    [[ -n "$pid" ]] && kill -TERM "$pid" 2>/dev/null || true
  done
  for ((i = 0; i < 100; i++)); do
    pids=$(cluster_pids)
    [[ -z "$pids" ]] && break
    ((i == 50)) && kill -TERM $pids 2>/dev/null || true
    sleep 0.1
  done
  pids=$(cluster_pids)
  if [[ -n "$pids" ]]; then
    kill -KILL $pids 2>/dev/null || true
    sleep 0.5
  fi
  pids=$(cluster_pids)
  if [[ -n "$pids" ]]; then
    say "still running after stop: $(ps -o pid=,comm= -p "${pids//$'\n'/,}" | tr '\n' ' ')"
    return 1
  fi
  return 0
}

case "$action" in
  start) start ;;
  stop)
    if stop_cluster; then say "stopped: no process of $dir is left"; else exit 1; fi
    ;;
  status)
    pids=$(cluster_pids)
    if [[ -z "$pids" ]]; then
      say "not running in $dir"
      exit 1
    fi
    ps -o pid=,comm=,args= -p "${pids//$'\n'/,}" >&2
    SLURM_CONF=$conf sinfo >&2
    ;;
esac
