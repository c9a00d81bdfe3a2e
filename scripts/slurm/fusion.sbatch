#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# COLMAP's stereo_fusion on a workspace whose maps the array of patch_match_stereo_array.sbatch wrote:
#   colmap stereo_fusion --workspace_path WORKSPACE --input_type geometric --output_path WORKSPACE/fused.ply
# First checks that every view of stereo/patch-match.cfg has its maps and is listed in stereo/fusion.cfg (a
# missing shard fails here instead of giving a cloud with a hole).
#
# Submit after the array (submit_workspace.sh does both):
#   sbatch --dependency=afterok:<array job id> scripts/slurm/fusion.sbatch WORKSPACE [colmap stereo_fusion options...]
#
# Environment: COLMAP (default: colmap on PATH), OUTPUT_PATH (default: WORKSPACE/fused.ply).
# Defaults added unless given: --StereoFusion.min_num_pixels 3 (few views per point; COLMAP's 5 fuses nothing
# from 3 views), --StereoFusion.num_threads from --cpus-per-task.
#
#SBATCH --job-name=pmvsnet-fusion
#SBATCH --cpus-per-task=4
#SBATCH --mem=16G
#SBATCH --time=02:00:00
#SBATCH --output=%x-%j.out
set -euo pipefail

die() { echo "fusion: ERROR: $*" >&2; exit 1; }

[[ $# -ge 1 ]] || die "usage: sbatch $0 WORKSPACE [colmap stereo_fusion options...]"
WORKSPACE=$1
shift
STEREO=$WORKSPACE/stereo
[[ -f $STEREO/patch-match.cfg ]] || die "$STEREO/patch-match.cfg: no such file (not a dense workspace)"
COLMAP=${COLMAP:-colmap}
command -v "$COLMAP" > /dev/null || die "$COLMAP not found: put colmap on PATH or set COLMAP=/path/to/colmap"
export QT_QPA_PLATFORM=${QT_QPA_PLATFORM:-offscreen}

# The reference views: every other non-empty line of patch-match.cfg (name, then its sources).
mapfile -t views < <(awk 'NF { if (n++ % 2 == 0) print $1 }' "$STEREO/patch-match.cfg")
(( ${#views[@]} )) || die "$STEREO/patch-match.cfg lists no views"
missing_geometric=() missing_photometric=()
for view in "${views[@]}"; do
  [[ -f $STEREO/depth_maps/$view.geometric.bin && -f $STEREO/normal_maps/$view.geometric.bin ]] ||
    missing_geometric+=("$view")
  [[ -f $STEREO/depth_maps/$view.photometric.bin && -f $STEREO/normal_maps/$view.photometric.bin ]] ||
    missing_photometric+=("$view")
done
if (( ${#missing_geometric[@]} == 0 )); then
  input_type=geometric
elif (( ${#missing_geometric[@]} == ${#views[@]} && ${#missing_photometric[@]} == 0 )); then
  input_type=photometric  # the array ran with --PatchMatchStereo.geom_consistency 0
else
  (( ${#missing_photometric[@]} == 0 )) ||
    die "${#missing_photometric[@]} of ${#views[@]} views have no maps (a failed or missing array task?):" \
      "${missing_photometric[*]:0:20}. Resubmit the array: finished views are skipped"
  die "${#missing_geometric[@]} of ${#views[@]} views have no geometric maps: ${missing_geometric[*]:0:20}." \
    "Run: colmap_pointmvsnet geometric_filter --workspace_path $WORKSPACE, then this job again"
fi
[[ -f $STEREO/fusion.cfg ]] || die "$STEREO/fusion.cfg: no such file"
unlisted=$(comm -23 <(printf '%s\n' "${views[@]}" | LC_ALL=C sort -u) <(awk NF "$STEREO/fusion.cfg" | LC_ALL=C sort -u))
[[ -z $unlisted ]] || die "$STEREO/fusion.cfg leaves out views with maps: $(tr '\n' ' ' <<< "$unlisted" | cut -c1-400)." \
  "Run: colmap_pointmvsnet geometric_filter --workspace_path $WORKSPACE, then this job again"

options=()
[[ " $* " == *" --output_path"* ]] || options+=(--output_path "${OUTPUT_PATH:-$WORKSPACE/fused.ply}")
[[ " $* " == *" --StereoFusion.min_num_pixels"* ]] || options+=(--StereoFusion.min_num_pixels 3)
[[ " $* " == *" --StereoFusion.num_threads"* ]] || options+=(--StereoFusion.num_threads "${SLURM_CPUS_PER_TASK:--1}")
echo "stereo_fusion of $WORKSPACE: ${#views[@]} views, $input_type maps, on $(hostname) (job ${SLURM_JOB_ID:-?})"
exec "$COLMAP" stereo_fusion --workspace_path "$WORKSPACE" --workspace_format COLMAP --input_type "$input_type" \
  "${options[@]}" "$@"
