#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Queues a folder of scenes (Tanks and Temples layout: ROOT/<scene>/ is one dense workspace) on a Slurm
# cluster: an array with one `colmap_pointmvsnet dense` task per scene (batch_scenes_array.sbatch), then a
# summary job (--dependency=afterany: it runs whatever failed) that writes the table of fused points into the
# log folder. Prints both job ids.
#
# Usage: scripts/slurm/submit_scenes.sh [--wait] ROOT [dense options...]
#   --wait: return when the summary has been written, with status 0 only when every scene task succeeded.
# Environment:
#   SCENES_SBATCH_OPTIONS  more sbatch options for the scene tasks (e.g. "--partition=cpu --cpus-per-task=16")
#   MAX_PARALLEL           at most this many scenes at once (sbatch --array=0-K%MAX_PARALLEL)
#   LOG_DIR                job logs and summary.txt (default: ROOT/slurm_logs)
#   COLMAP_POINTMVSNET, COLMAP   the executables, when not on PATH (passed on to the jobs)
# Resume: run the same command again; finished views are skipped (each scene is fused again).
set -euo pipefail

die() { echo "submit_scenes: ERROR: $*" >&2; exit 1; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

wait_flag=()
if [[ ${1:-} == --wait ]]; then
  wait_flag=(--wait)
  shift
fi
[[ $# -ge 1 ]] || die "usage: $0 [--wait] ROOT [dense options...]"
ROOT=$1
shift
[[ -d $ROOT ]] || die "$ROOT: no such folder"
ROOT=$(cd "$ROOT" && pwd)
command -v sbatch > /dev/null || die "sbatch not found (not on a Slurm login node?)"
command -v "${COLMAP_POINTMVSNET:-colmap_pointmvsnet}" > /dev/null ||
  die "${COLMAP_POINTMVSNET:-colmap_pointmvsnet} not found: put it on PATH or set COLMAP_POINTMVSNET"
count=$(find -L "$ROOT" -mindepth 1 -maxdepth 1 -type d -exec test -d '{}/sparse' ';' -print | wc -l)
(( count > 0 )) || die "$ROOT: no scene workspaces (sub-folders with sparse/) found"
LOG_DIR=${LOG_DIR:-$ROOT/slurm_logs}
mkdir -p "$LOG_DIR"

array="0-$((count - 1))${MAX_PARALLEL:+%$MAX_PARALLEL}"
# shellcheck disable=SC2206
scenes_submit=(sbatch --parsable --array="$array" --output="$LOG_DIR/%x-%A_%a.out" ${SCENES_SBATCH_OPTIONS:-})
scenes_script=("$here/batch_scenes_array.sbatch" "$ROOT" "$@")
if (( ${#wait_flag[@]} )); then
  # sbatch --wait on the array (in the background) returns the highest exit status of its tasks; it prints
  # the job id at submission.
  id_file="$LOG_DIR/.scenes_job_id"
  rm -f "$id_file"
  "${scenes_submit[@]}" --wait "${scenes_script[@]}" > "$id_file" &
  scenes_pid=$!
  while [[ ! -s $id_file ]] && kill -0 "$scenes_pid" 2> /dev/null; do sleep 0.2; done
  scenes_job=$(head -1 "$id_file")
  rm -f "$id_file"
  [[ -n $scenes_job ]] || die "sbatch did not take the scenes array"
else
  scenes_job=$("${scenes_submit[@]}" "${scenes_script[@]}")
fi
scenes_job=${scenes_job%%;*}
echo "scenes array job $scenes_job: $count scenes of $ROOT, one dense task each (logs: $LOG_DIR)"

sbatch --parsable --dependency="afterany:$scenes_job" --job-name=pmvsnet-summary --cpus-per-task=1 --mem=1G \
  --time=00:10:00 --output="$LOG_DIR/summary.txt" "${wait_flag[@]}" \
  "$here/batch_scenes_array.sbatch" --summary "$ROOT" | while read -r summary_job; do
  echo "summary job ${summary_job%%;*}: table of fused points into $LOG_DIR/summary.txt after job $scenes_job"
done || die "the summary job failed"
(( ${#wait_flag[@]} )) || exit 0
cat "$LOG_DIR/summary.txt"
status=0
wait "$scenes_pid" || status=$?
(( status == 0 )) || echo "submit_scenes: a scene task failed (highest exit status $status; logs: $LOG_DIR)" >&2
exit "$status"
