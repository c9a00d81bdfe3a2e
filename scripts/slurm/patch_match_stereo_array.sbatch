#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# One dense workspace over the tasks of a Slurm array: task i of N runs
#   colmap_pointmvsnet patch_match_stereo --workspace_path WORKSPACE --shard i/N
# into the same folder (on a file system every node sees). Each view is written by one task; the last task to
# finish runs the geometric filter over every view and writes stereo/fusion.cfg. A finished view is skipped,
# so resubmitting a failed task (or the whole array) resumes.
#
# Submit (or use submit_workspace.sh, which queues the fusion job after it):
#   sbatch --array=0-7 scripts/slurm/patch_match_stereo_array.sbatch WORKSPACE [patch_match_stereo options...]
# Resubmit only task 5 of those 8 (N cannot be read from a one-task array):
#   NUM_SHARDS=8 sbatch --array=5 scripts/slurm/patch_match_stereo_array.sbatch WORKSPACE
#
# Environment (sbatch passes the submitting shell's environment on):
#   COLMAP_POINTMVSNET  the executable (default: colmap_pointmvsnet on PATH)
#   NUM_SHARDS          N (default: the array's task count; required when the array is not 0..N-1)
# Threads: --PointMVSNet.num_threads and --GeometricFilter.num_threads follow --cpus-per-task unless given.
# Maps are byte-identical to a one-process run with the same --PointMVSNet.num_threads (other thread counts
# differ in the last bits of the floats).
#
#SBATCH --job-name=pmvsnet-stereo
#SBATCH --cpus-per-task=4
#SBATCH --mem=6G
#SBATCH --time=04:00:00
#SBATCH --output=%x-%A_%a.out
# (about 3.4 GB peak at 1280x960 images, docs/benchmark.md; a view takes ~16 s on 2 cores at that size)
set -euo pipefail

die() { echo "patch_match_stereo_array: ERROR: $*" >&2; exit 1; }

[[ $# -ge 1 ]] || die "usage: sbatch --array=0-<N-1> $0 WORKSPACE [patch_match_stereo options...]"
WORKSPACE=$1
shift
[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] ||
  die "not an array task (SLURM_ARRAY_TASK_ID unset): submit with sbatch --array=0-<N-1>"
[[ -d $WORKSPACE/sparse && -f $WORKSPACE/stereo/patch-match.cfg ]] ||
  die "$WORKSPACE: not a dense workspace (needs sparse/ and stereo/patch-match.cfg: colmap image_undistorter)"

if [[ -n ${NUM_SHARDS:-} ]]; then
  SHARDS=$NUM_SHARDS
else
  # Without NUM_SHARDS the array must be 0..N-1: a partial resubmission (--array=5) would shard wrongly.
  SHARDS=${SLURM_ARRAY_TASK_COUNT:?}
  [[ ${SLURM_ARRAY_TASK_MIN:-0} == 0 && ${SLURM_ARRAY_TASK_MAX:-} == $((SHARDS - 1)) ]] ||
    die "array ${SLURM_ARRAY_TASK_MIN:-?}-${SLURM_ARRAY_TASK_MAX:-?} is not 0-$((SHARDS - 1)): set NUM_SHARDS" \
      "(e.g. NUM_SHARDS=8 sbatch --array=5 ... to redo task 5 of 8)"
fi
[[ $SHARDS =~ ^[1-9][0-9]*$ && $SLURM_ARRAY_TASK_ID -lt $SHARDS ]] ||
  die "task $SLURM_ARRAY_TASK_ID is not a shard of $SHARDS"

BIN=${COLMAP_POINTMVSNET:-colmap_pointmvsnet}
command -v "$BIN" > /dev/null ||
  die "$BIN not found: put colmap_pointmvsnet on PATH or set COLMAP_POINTMVSNET=/path/to/colmap_pointmvsnet"

THREADS=${SLURM_CPUS_PER_TASK:--1}
options=()
[[ " $* " == *" --PointMVSNet.num_threads"* ]] || options+=(--PointMVSNet.num_threads "$THREADS")
[[ " $* " == *" --GeometricFilter.num_threads"* ]] || options+=(--GeometricFilter.num_threads "$THREADS")

echo "patch_match_stereo shard $SLURM_ARRAY_TASK_ID/$SHARDS of $WORKSPACE on $(hostname), $THREADS threads" \
  "(job ${SLURM_ARRAY_JOB_ID:-?}_$SLURM_ARRAY_TASK_ID)"
exec "$BIN" patch_match_stereo --workspace_path "$WORKSPACE" --shard "$SLURM_ARRAY_TASK_ID/$SHARDS" \
  "${options[@]}" "$@"
