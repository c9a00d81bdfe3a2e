#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# A folder of scenes (Tanks and Temples layout: ROOT/<scene>/ is one COLMAP dense workspace with sparse/,
# images/, stereo/) as a Slurm array, one scene per task: task i runs
#   colmap_pointmvsnet dense --workspace_path ROOT/<i-th scene>      (stereo, then colmap stereo_fusion)
# on the scenes `colmap_pointmvsnet batch --root_path ROOT` would take, in its order (sub-folders holding
# sparse/, sorted by name). fused.ply goes into each scene; finished views are skipped, so resubmitting a
# failed task resumes that scene.
#
# Submit (submit_scenes.sh counts the scenes and queues a summary table after the array):
#   sbatch --array=0-<scenes-1> scripts/slurm/batch_scenes_array.sbatch ROOT [dense options...]
# Summary of the fused clouds, not as an array:   sbatch scripts/slurm/batch_scenes_array.sbatch --summary ROOT
#
# Environment: COLMAP_POINTMVSNET (default: colmap_pointmvsnet on PATH), COLMAP (default: colmap; passed on
# as --colmap_path). Threads of stereo, filter and fusion follow --cpus-per-task unless given.
#
#SBATCH --job-name=pmvsnet-scenes
#SBATCH --cpus-per-task=8
#SBATCH --mem=16G
#SBATCH --time=12:00:00
#SBATCH --output=%x-%A_%a.out
set -euo pipefail

die() { echo "batch_scenes_array: ERROR: $*" >&2; exit 1; }

summary=0
if [[ ${1:-} == --summary ]]; then
  summary=1
  shift
fi
[[ $# -ge 1 ]] || die "usage: sbatch --array=0-<scenes-1> $0 ROOT [dense options...]"
ROOT=$1
shift
[[ -d $ROOT ]] || die "$ROOT: no such folder"

# The scenes, as the batch command finds them: sub-folders with sparse/, in byte order of their paths.
mapfile -t scenes < <(find -L "$ROOT" -mindepth 1 -maxdepth 1 -type d -exec test -d '{}/sparse' ';' -print |
  LC_ALL=C sort)
(( ${#scenes[@]} )) || die "$ROOT: no scene workspaces (sub-folders with sparse/) found"

if (( summary )); then
  printf '%-32s %12s  %-19s  %s\n' scene points written fused.ply
  for scene in "${scenes[@]}"; do
    points=$(awk '/^element vertex/ { print $3; exit } /^end_header/ { exit }' "$scene/fused.ply" 2> /dev/null ||
      true)
    written=$(date -r "$scene/fused.ply" '+%F %T' 2> /dev/null || echo -)
    printf '%-32s %12s  %-19s  %s\n' "$(basename "$scene")" "${points:-missing}" "$written" "$scene/fused.ply"
  done
  exit 0
fi

[[ -n ${SLURM_ARRAY_TASK_ID:-} ]] ||
  die "not an array task (SLURM_ARRAY_TASK_ID unset): submit with sbatch --array=0-$((${#scenes[@]} - 1))"
(( SLURM_ARRAY_TASK_ID < ${#scenes[@]} )) ||
  die "task $SLURM_ARRAY_TASK_ID: $ROOT has only ${#scenes[@]} scenes (array 0-$((${#scenes[@]} - 1)))"
SCENE=${scenes[$SLURM_ARRAY_TASK_ID]}

BIN=${COLMAP_POINTMVSNET:-colmap_pointmvsnet}
command -v "$BIN" > /dev/null ||
  die "$BIN not found: put colmap_pointmvsnet on PATH or set COLMAP_POINTMVSNET=/path/to/colmap_pointmvsnet"
THREADS=${SLURM_CPUS_PER_TASK:--1}
options=()
for option in PointMVSNet.num_threads GeometricFilter.num_threads StereoFusion.num_threads; do
  [[ " $* " == *" --$option"* ]] || options+=("--$option" "$THREADS")
done
if [[ -n ${COLMAP:-} && " $* " != *" --colmap_path"* ]]; then options+=(--colmap_path "$COLMAP"); fi

echo "dense on scene $((SLURM_ARRAY_TASK_ID + 1)) / ${#scenes[@]}: $SCENE on $(hostname), $THREADS threads" \
  "(job ${SLURM_ARRAY_JOB_ID:-?}_$SLURM_ARRAY_TASK_ID)"
exec "$BIN" dense --workspace_path "$SCENE" "${options[@]}" "$@"
