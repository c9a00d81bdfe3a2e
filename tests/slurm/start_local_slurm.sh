#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Starts a private one-node Slurm cluster on localhost: munged, slurmctld and slurmd, all started directly
# (no systemd), with their own slurm.conf, munge key, state, spool and logs in CLUSTER_DIR. Waits until the
# node is idle, then writes CLUSTER_DIR/env.sh (`export SLURM_CONF=...`) for the clients (sbatch, squeue, ...).
#
# Usage: tests/slurm/start_local_slurm.sh [CLUSTER_DIR]     stop it: tests/slurm/stop_local_slurm.sh CLUSTER_DIR
#   CLUSTER_DIR defaults to $MVS_SLURM_DIR, else ${TMPDIR:-/tmp}/colmap_pointmvsnet_slurm.
# Environment: MVS_SLURM_CPUS (default: nproc), MVS_SLURM_PORT (first port tried, default 26817; the
# controller and the node take the first free pair from there).
#
# Idempotent: a cluster already running from CLUSTER_DIR (or one left behind by a killed run) is stopped first
# and the folder made afresh, so every start gives the same clean cluster (no old jobs, job ids from 1).
# Runs as root in a fresh Debian 12 container (or as any other user): SlurmUser and SlurmdUser are the user
# who runs this script, and so are the jobs; proctrack/linuxproc and task/none need no cgroups;
# select/cons_tres with CR_Core runs one 1-CPU task per CPU side by side.
# Needs: apt-get install slurm-wlm munge (scripts/install_dependencies.sh).
set -euo pipefail

main() {
  local here
  here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)
  DIR=${1:-${MVS_SLURM_DIR:-${TMPDIR:-/tmp}/colmap_pointmvsnet_slurm}}
  die() { echo "start_local_slurm: ERROR: $*" >&2; exit 1; }

  local tool
  for tool in munged slurmctld slurmd sinfo scontrol sbatch; do
    command -v "$tool" > /dev/null || die "$tool not found: apt-get install slurm-wlm munge (scripts/install_dependencies.sh)"
  done

  mkdir -p "$DIR"
  DIR=$(cd "$DIR" && pwd -P)
  # Never empty a folder that is not one of ours (a typo'd path).
  [[ -f $DIR/.mvs_local_slurm || -z $(ls -A "$DIR") ]] ||
    die "$DIR exists and is not a cluster folder of this script: give an empty or new one"
  # Whatever ran from this folder before (a live cluster, or daemons of a killed run): stopped, folder emptied.
  bash "$here/stop_local_slurm.sh" --keep-dir "$DIR" > /dev/null
  find "$DIR" -mindepth 1 -delete
  touch "$DIR/.mvs_local_slurm"

  # munged wants its key folder private, the socket folder and every folder above it searchable by all, and
  # the socket path short (108 bytes for a Unix socket): when CLUSTER_DIR is too long or inside a private
  # folder (mktemp -d), the socket goes to a folder of its own in /tmp.
  local munge_key_dir="$DIR/munge" munge_run="$DIR/munge_run"
  chmod 755 "$DIR"
  if (( ${#munge_run} + 20 > 100 )) || ! searchable_by_all "$DIR"; then
    munge_run=$(mktemp -d /tmp/mvs_munge.XXXXXX)
    echo "$munge_run" > "$DIR/munge_run_dir"  # removed by stop_local_slurm.sh
  fi
  mkdir -p "$munge_key_dir" "$munge_run" "$DIR/state" "$DIR/spool" "$DIR/log"
  chmod 755 "$munge_run"
  chmod 700 "$munge_key_dir"
  local socket="$munge_run/munge.socket"
  if command -v mungekey > /dev/null; then
    mungekey --create --keyfile="$munge_key_dir/munge.key"
  else
    dd if=/dev/urandom of="$munge_key_dir/munge.key" bs=1024 count=1 status=none
  fi
  chmod 400 "$munge_key_dir/munge.key"

  # Ports: the first free pair from MVS_SLURM_PORT (a system Slurm on 6817/6818, or another private cluster,
  # is left alone).
  local port=${MVS_SLURM_PORT:-26817}
  while port_in_use "$port" || port_in_use $((port + 1)); do
    port=$((port + 2))
    (( port < 65000 )) || die "no free pair of TCP ports found"
  done

  local node user cpus memory
  node=$(uname -n)
  node=${node%%.*}
  user=$(id -un)
  cpus=${MVS_SLURM_CPUS:-$(nproc)}
  memory=$(awk '/^MemTotal:/ { printf "%d", $2 / 1024 }' /proc/meminfo)
  cat > "$DIR/slurm.conf" << EOF
# Private one-node test cluster written by tests/slurm/start_local_slurm.sh; everything lives in $DIR.
ClusterName=mvslocal
SlurmctldHost=$node(127.0.0.1)
SlurmctldPort=$port
SlurmdPort=$((port + 1))
SlurmUser=$user
SlurmdUser=$user
AuthType=auth/munge
CredType=cred/munge
AuthInfo=socket=$socket
StateSaveLocation=$DIR/state
SlurmdSpoolDir=$DIR/spool
SlurmctldPidFile=$DIR/slurmctld.pid
SlurmdPidFile=$DIR/slurmd.pid
SlurmctldLogFile=$DIR/log/slurmctld.log
SlurmdLogFile=$DIR/log/slurmd.log
SlurmctldDebug=info
SlurmdDebug=info
# No cgroups: plain process tracking, no task binding, no accounting.
ProctrackType=proctrack/linuxproc
TaskPlugin=task/none
JobAcctGatherType=jobacct_gather/none
AccountingStorageType=accounting_storage/none
JobCompType=jobcomp/none
MpiDefault=none
SwitchType=switch/none
MailProg=/bin/true
# One task per core: two 1-CPU tasks run side by side on 2 cores.
SchedulerType=sched/backfill
SelectType=select/cons_tres
SelectTypeParameters=CR_Core
# The node as configured here, whatever slurmd detects (hyperthreads, a container's CPU set): not drained.
SlurmdParameters=config_overrides
ReturnToService=2
SlurmctldTimeout=30
SlurmdTimeout=30
# sbatch --wait polls at 2 s, then 4x longer while under MinJobAge/2 (up to 32 s): 16 keeps it at 8 s, and a
# finished job's record still lives for 16 s.
MinJobAge=16
NodeName=$node NodeAddr=127.0.0.1 CPUs=$cpus Sockets=1 CoresPerSocket=$cpus ThreadsPerCore=1 RealMemory=$memory State=UNKNOWN
PartitionName=local Nodes=$node Default=YES MaxTime=INFINITE State=UP
EOF
  export SLURM_CONF="$DIR/slurm.conf"
  printf 'export SLURM_CONF=%q\n' "$SLURM_CONF" > "$DIR/env.sh"

  munged --socket="$socket" --key-file="$munge_key_dir/munge.key" --pid-file="$munge_run/munged.pid" \
    --log-file="$DIR/log/munged.log" --seed-file="$munge_key_dir/munged.seed" ||
    fail "munged did not start"
  if command -v munge > /dev/null && command -v unmunge > /dev/null; then
    munge --socket="$socket" --no-input | unmunge --socket="$socket" > /dev/null || fail "munge does not work"
  fi
  slurmctld -f "$SLURM_CONF" || fail "slurmctld did not start"
  slurmd -f "$SLURM_CONF" -N "$node" || fail "slurmd did not start"

  local state="" i
  for ((i = 0; i < 120; i++)); do
    state=$(sinfo --noheader --nodes="$node" --format=%t 2> /dev/null || true)
    [[ $state == idle ]] && break
    sleep 0.5
  done
  [[ $state == idle ]] || fail "node $node is not idle after 60 s (state: '${state:-no answer}')"
  echo "Slurm cluster up: node $node, $cpus CPUs, ports $port/$((port + 1)), folder $DIR"
  echo "export SLURM_CONF=$SLURM_CONF   (or: source $DIR/env.sh)"
}

# True when every folder from / down to $1 lets everyone through (o+x).
searchable_by_all() {
  local path=$1
  while [[ -n $path && $path != / ]]; do
    [[ $(stat -c %A "$path") == *x ]] || [[ $(stat -c %A "$path") == *t ]] || return 1
    path=$(dirname "$path")
  done
}

# True when a TCP port of this machine is taken (listening or in use), from /proc/net/tcp{,6}.
port_in_use() {
  local hex
  hex=$(printf '%04X' "$1")
  awk -v p=":$hex" 'NR > 1 && substr($2, length($2) - 4) == p { found = 1 } END { exit !found }' \
    /proc/net/tcp /proc/net/tcp6 2> /dev/null
}

# Prints the logs, stops what did start, and fails.
fail() {
  echo "start_local_slurm: ERROR: $*" >&2
  local log
  for log in "$DIR"/log/*.log; do
    [[ -f $log ]] || continue
    echo "---- $log (last 30 lines)" >&2
    tail -n 30 "$log" >&2
  done
  bash "$(dirname "${BASH_SOURCE[0]}")/stop_local_slurm.sh" --keep-dir "$DIR" > /dev/null 2>&1 || true
  exit 1
}

main "$@"
