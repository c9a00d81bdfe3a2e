#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Queues one dense workspace on a Slurm cluster: an array of N patch_match_stereo tasks
# (patch_match_stereo_array.sbatch, task i runs --shard i/N), then COLMAP's stereo_fusion
# (fusion.sbatch) with --dependency=afterok on the whole array. Prints both job ids.
#
# Usage: scripts/slurm/submit_workspace.sh [--wait] WORKSPACE N [patch_match_stereo options...]
#   --wait: return only when the fusion job has ended, with its exit status (non-zero when a task failed).
# Environment:
#   STEREO_SBATCH_OPTIONS, FUSION_SBATCH_OPTIONS  more sbatch options for each job (e.g. "--partition=cpu
#                                                 --cpus-per-task=8"); they override the #SBATCH defaults
#   FUSION_OPTIONS      more `colmap stereo_fusion` options (e.g. "--StereoFusion.max_reproj_error 1")
#   LOG_DIR             job logs (default: WORKSPACE/slurm_logs)
#   COLMAP_POINTMVSNET, COLMAP   the executables, when not on PATH (passed on to the jobs)
# The usual SBATCH_* variables (SBATCH_PARTITION, SBATCH_ACCOUNT, ...) apply to both jobs.
#
# Resume: run the same command again. Finished views are skipped, the last task filters, fusion runs again.
set -euo pipefail

die() { echo "submit_workspace: ERROR: $*" >&2; exit 1; }
here=$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)

wait_flag=()
if [[ ${1:-} == --wait ]]; then
  wait_flag=(--wait)
  shift
fi
[[ $# -ge 2 ]] || die "usage: $0 [--wait] WORKSPACE N [patch_match_stereo options...]"
WORKSPACE=$1
N=$2
shift 2
[[ $N =~ ^[1-9][0-9]*$ ]] || die "N must be a positive number of array tasks, got '$N'"
[[ -d $WORKSPACE/sparse && -f $WORKSPACE/stereo/patch-match.cfg ]] ||
  die "$WORKSPACE: not a dense workspace (needs sparse/ and stereo/patch-match.cfg: colmap image_undistorter)"
WORKSPACE=$(cd "$WORKSPACE" && pwd)  # the jobs may start in another folder
command -v sbatch > /dev/null || die "sbatch not found (not on a Slurm login node?)"
command -v "${COLMAP_POINTMVSNET:-colmap_pointmvsnet}" > /dev/null ||
  die "${COLMAP_POINTMVSNET:-colmap_pointmvsnet} not found: put it on PATH or set COLMAP_POINTMVSNET"
command -v "${COLMAP:-colmap}" > /dev/null || die "${COLMAP:-colmap} not found: put it on PATH or set COLMAP"
LOG_DIR=${LOG_DIR:-$WORKSPACE/slurm_logs}
mkdir -p "$LOG_DIR"

# shellcheck disable=SC2086
stereo_job=$(sbatch --parsable --array="0-$((N - 1))" --export="ALL,NUM_SHARDS=$N" \
  --output="$LOG_DIR/%x-%A_%a.out" ${STEREO_SBATCH_OPTIONS:-} \
  "$here/patch_match_stereo_array.sbatch" "$WORKSPACE" "$@")
stereo_job=${stereo_job%%;*}
echo "stereo array job $stereo_job: $N tasks of patch_match_stereo on $WORKSPACE (logs: $LOG_DIR)"

fusion_submit=(sbatch --parsable --dependency="afterok:$stereo_job" --kill-on-invalid-dep=yes
  --output="$LOG_DIR/%x-%j.out")
# shellcheck disable=SC2206
fusion_submit+=(${FUSION_SBATCH_OPTIONS:-} "${wait_flag[@]}" "$here/fusion.sbatch" "$WORKSPACE" ${FUSION_OPTIONS:-})
status=0
id_file="$LOG_DIR/.fusion_job_id"
rm -f "$id_file"
"${fusion_submit[@]}" > "$id_file" &
fusion_pid=$!
while [[ ! -s $id_file ]] && kill -0 "$fusion_pid" 2> /dev/null; do sleep 0.2; done
fusion_job=$(head -1 "$id_file")
fusion_job=${fusion_job%%;*}
[[ -n $fusion_job ]] || { wait "$fusion_pid"; die "sbatch did not take the fusion job"; }
echo "fusion job $fusion_job: colmap stereo_fusion into $WORKSPACE/fused.ply after job $stereo_job succeeds"
wait "$fusion_pid" || status=$?
rm -f "$id_file"
(( ${#wait_flag[@]} )) || exit "$status"
# sbatch --wait gives 0 for a job that never ran (cancelled when a task failed: --kill-on-invalid-dep).
state=$(scontrol show job "$fusion_job" 2> /dev/null | grep -o 'JobState=[A-Z_]*' | head -1)
state=${state#JobState=}
if [[ $status == 0 && -n $state && $state != COMPLETED ]]; then status=1; fi
echo "fusion job $fusion_job ended: ${state:-record gone}, status $status"
(( status == 0 )) || echo "submit_workspace: failed (logs: $LOG_DIR; resubmit the same command to resume)" >&2
exit "$status"
