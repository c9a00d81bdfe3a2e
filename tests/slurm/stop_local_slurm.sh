#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Stops the private Slurm cluster of tests/slurm/start_local_slurm.sh and removes its folder.
#
# Usage: tests/slurm/stop_local_slurm.sh [--keep-dir] [CLUSTER_DIR]   (CLUSTER_DIR: as for start_local_slurm.sh)
#   --keep-dir: leave the folder (logs, state) in place.
#
# Idempotent: nothing running and no folder is fine. Cancels the cluster's jobs, shuts slurmctld and slurmd
# down, then ends whatever of this cluster still runs (daemons of a killed run, job steps and their
# processes): the daemons are found by their pid files and by CLUSTER_DIR on their command line or in their
# environment, so a cluster whose pid files are gone is stopped too. Other Slurm or munge daemons on the
# machine (a system cluster, another CLUSTER_DIR) are left alone.
set -uo pipefail

main() {
  local keep_dir=0
  if [[ ${1:-} == --keep-dir ]]; then
    keep_dir=1
    shift
  fi
  DIR=${1:-${MVS_SLURM_DIR:-${TMPDIR:-/tmp}/colmap_pointmvsnet_slurm}}
  if [[ -d $DIR ]]; then DIR=$(cd "$DIR" && pwd -P); fi
  local conf="$DIR/slurm.conf"

  # A live controller: cancel the jobs (their processes end with them), then an orderly shutdown.
  if [[ -f $conf ]] && daemon "$(cat "$DIR/slurmctld.pid" 2> /dev/null)"; then
    local jobs
    jobs=$(SLURM_CONF=$conf timeout 10 squeue --noheader --format=%A 2> /dev/null | sort -u)
    if [[ -n $jobs ]]; then
      # shellcheck disable=SC2086
      SLURM_CONF=$conf timeout 10 scancel $jobs 2> /dev/null
      # shellcheck disable=SC2046
      wait_gone 15 $(cluster_pids slurmstepd)
    fi
    SLURM_CONF=$conf timeout 10 scontrol shutdown > /dev/null 2>&1
    wait_gone 15 "$(cat "$DIR/slurmctld.pid" 2> /dev/null)" "$(cat "$DIR/slurmd.pid" 2> /dev/null)"
  fi

  # Whatever is left: job steps with their processes first, then the daemons.
  local pids
  pids=$(cluster_pids slurmstepd)
  if [[ -n $pids ]]; then
    local children
    # shellcheck disable=SC2086
    children=$(descendants $pids)
    # shellcheck disable=SC2086
    kill -KILL $pids 2> /dev/null  # slurmstepd ignores SIGTERM
    # shellcheck disable=SC2086
    end_pids $children
  fi
  local munge_run="$DIR/munge_run"
  [[ -f $DIR/munge_run_dir ]] && munge_run=$(cat "$DIR/munge_run_dir")
  local pid from_files=()
  local pid_file
  for pid_file in "$DIR/slurmctld.pid" "$DIR/slurmd.pid" "$munge_run/munged.pid"; do
    pid=""
    read -r pid 2> /dev/null < "$pid_file" || [[ -n $pid ]] || continue
    daemon "$pid" && from_files+=("$pid")  # a pid file of a dead daemon may name another process by now
  done
  # shellcheck disable=SC2046
  end_pids "${from_files[@]}" $(cluster_pids slurmctld slurmscriptd slurmd munged)

  if [[ -f $DIR/munge_run_dir && $munge_run == /tmp/mvs_munge.* ]]; then
    rm -rf "$munge_run"
    rm -f "$DIR/munge_run_dir"
  fi
  if (( ! keep_dir )) && [[ -d $DIR ]]; then
    # Only a cluster folder (or an empty one) is removed, never some other folder passed by mistake.
    if [[ -f $DIR/.mvs_local_slurm || -z $(ls -A "$DIR") ]]; then
      rm -rf "$DIR"
    else
      echo "stop_local_slurm: $DIR is not a cluster folder of start_local_slurm.sh: not removed" >&2
    fi
  fi
  echo "Slurm cluster of $DIR stopped"
  return 0
}

# A running process (a zombie is not: in a container nothing may reap the daemons' exited processes).
alive() {
  [[ -n ${1:-} ]] || return 1
  local stat state
  read -r stat 2> /dev/null < "/proc/$1/stat" || return 1
  stat=${stat##*) }
  state=${stat%% *}
  [[ $state != Z && $state != X ]]
}

# A running slurmctld, slurmd or munged.
daemon() {
  local comm
  alive "${1:-}" && read -r comm 2> /dev/null < "/proc/$1/comm" &&
    [[ $comm == slurmctld || $comm == slurmd || $comm == munged ]]
}

# Processes named $@ (slurmctld, slurmd, slurmstepd, munged) that belong to this cluster: CLUSTER_DIR on their
# command line, or SLURM_CONF=CLUSTER_DIR/slurm.conf in their environment (job steps inherit slurmd's).
cluster_pids() {
  local proc pid comm name
  for proc in /proc/[0-9]*; do
    pid=${proc#/proc/}
    [[ $pid == "$$" ]] && continue
    read -r comm 2> /dev/null < "$proc/comm" || continue
    for name in "$@"; do
      if [[ $comm != "$name" ]] || ! alive "$pid"; then continue; fi
      if tr '\0' '\n' 2> /dev/null < "$proc/cmdline" | grep -qF -- "$DIR/" ||
        tr '\0' '\n' 2> /dev/null < "$proc/environ" | grep -qxF -- "SLURM_CONF=$DIR/slurm.conf"; then
        echo "$pid"
      fi
    done
  done
}

# Every descendant of the given processes (from the parent ids in /proc/*/stat).
descendants() {
  local -A parent_of=()
  local stat pid rest ppid
  for stat in /proc/[0-9]*/stat; do
    read -r rest 2> /dev/null < "$stat" || continue
    pid=${rest%% *}
    rest=${rest##*) }  # the name may hold spaces and parentheses: the fields after the last ')'
    read -r _ ppid _ <<< "$rest"
    parent_of[$pid]=$ppid
  done
  local -A wanted=()
  local p
  for p in "$@"; do wanted[$p]=1; done
  local changed=1
  while (( changed )); do
    changed=0
    for pid in "${!parent_of[@]}"; do
      if [[ -z ${wanted[$pid]:-} && -n ${wanted[${parent_of[$pid]}]:-} ]]; then
        wanted[$pid]=1
        changed=1
        echo "$pid"
      fi
    done
  done
}

# Waits up to $1 seconds for the processes $2... to exit.
wait_gone() {
  local seconds=$1 pid i
  shift
  for ((i = 0; i < seconds * 10; i++)); do
    local any=0
    for pid in "$@"; do alive "$pid" && any=1; done
    (( any )) || return 0
    sleep 0.1
  done
  return 1
}

# SIGTERM, 5 s, then SIGKILL.
end_pids() {
  local pids=() pid
  for pid in "$@"; do alive "$pid" && pids+=("$pid"); done
  (( ${#pids[@]} )) || return 0
  kill -TERM "${pids[@]}" 2> /dev/null
  wait_gone 5 "${pids[@]}" && return 0
  kill -KILL "${pids[@]}" 2> /dev/null
  wait_gone 5 "${pids[@]}"
}

main "$@"
