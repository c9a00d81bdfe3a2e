#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The main job on a scene rendered here: render -> COLMAP CPU SfM -> image_undistorter -> our stereo ->
# COLMAP's stereo_fusion -> the F-score of fused.ply on the surface the cameras see, beside its references:
# the classical plane sweep on the same views, and 100 % = the ground-truth depth maps through the same fusion.
# Usage: scripts/demo.sh [OUTPUT_DIR]   (default: ./demo_output)
# Runs from the source tree (after scripts/build.sh) or from an installed prefix
# (<prefix>/share/colmap_pointmvsnet/scripts/demo.sh, binary <prefix>/bin/colmap_pointmvsnet).
set -euo pipefail
HERE=$(cd "$(dirname "$0")" && pwd)
if [[ -x $HERE/../../../bin/colmap_pointmvsnet && ! -d $HERE/../colmap_plugin ]]; then
  BIN=$(realpath "$HERE/../../../bin/colmap_pointmvsnet")  # installed
  RESEARCH_BIN=$(realpath "$HERE/../../../bin/colmap_pointmvsnet_research")
  OUT=${1:-demo_output}
else
  cd "$HERE/.."
  BIN=build/colmap_plugin/commands/colmap_pointmvsnet
  RESEARCH_BIN=build/pointmvsnet/research/commands/colmap_pointmvsnet_research  # renders the scene
  OUT=${1:-demo_output}
fi
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN && -x $RESEARCH_BIN ]] || { echo "ERROR: $BIN or $RESEARCH_BIN not built (run scripts/build.sh)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"
START=$(date +%s)

echo "== 1. Render a 20-view object scene with exact ground truth"
$RESEARCH_BIN render_scene --output_path "$OUT/scene" --Scene.kind object_ring --Scene.seed 11 --Scene.num_views 20 \
  --Scene.width 320 --Scene.height 240 | tail -3

echo "== 2. COLMAP: SIFT (CPU), exhaustive matching, point_triangulator on the known poses, image_undistorter"
bash "$HERE/sparse_from_known_poses.sh" "$OUT/scene" "$OUT/dense"

fuse() {  # workspace input_type
  colmap stereo_fusion --workspace_path "$1" --input_type "$2" --output_path "$1/fused.ply" \
    --StereoFusion.min_num_pixels 3 > "$1/stereo_fusion.log" 2>&1 || { tail -20 "$1/stereo_fusion.log"; exit 1; }
  grep -E "Number of fused points" "$1/stereo_fusion.log" || true
}
copy_workspace() {  # a workspace sharing the images and the sparse model, with no maps yet
  mkdir -p "$1/stereo"
  ln -s "$(realpath "$OUT/dense/images")" "$1/images"
  ln -s "$(realpath "$OUT/dense/sparse")" "$1/sparse"
  cp "$OUT/dense/stereo/patch-match.cfg" "$OUT/dense/stereo/fusion.cfg" "$1/stereo/"
}

echo "== 3. Dense stereo: colmap_pointmvsnet patch_match_stereo (the shipped network, defaults)"
$BIN patch_match_stereo --workspace_path "$OUT/dense"

echo "== 4. COLMAP stereo_fusion (unchanged COLMAP command)"
fuse "$OUT/dense" geometric

echo "== 5. References on the same views: the classical plane sweep, and the ground-truth depth maps"
copy_workspace "$OUT/plane_sweep"
$BIN patch_match_stereo --workspace_path "$OUT/plane_sweep" --PatchMatchStereo.method plane_sweep \
  > "$OUT/plane_sweep/stereo.log" 2>&1 || { tail -20 "$OUT/plane_sweep/stereo.log"; exit 1; }
fuse "$OUT/plane_sweep" geometric
# The seen surface: what a perfect depth map of every view gives through the same fusion.
copy_workspace "$OUT/seen_surface"
$BIN import_depth_maps --workspace_path "$OUT/seen_surface" --input_path "$OUT/dense/gt/depth_maps" --NormalMap.window_radius 3 --NormalMap.window_step 1 | tail -1
fuse "$OUT/seen_surface" photometric

echo "== 6. F-score on the seen surface (threshold 0.5 % of the scene extent)"
score() {  # fused.ply -> "points N precision P recall R F-score F"
  $BIN evaluate_cloud --input_path "$1" --gt_cloud_path "$OUT/seen_surface/fused.ply" \
    --scene_info_path "$OUT/dense/gt/scene_info.txt" --threshold_share_of_extent 0.005 --Evaluation.one_line 1
}
read -r _ NET_POINTS _ NET_PRECISION _ NET_RECALL _ NET_F <<< "$(score "$OUT/dense/fused.ply")"
read -r _ SWEEP_POINTS _ SWEEP_PRECISION _ SWEEP_RECALL _ SWEEP_F <<< "$(score "$OUT/plane_sweep/fused.ply")"
printf "%-44s %8s %10s %8s %8s\n" "" points precision recall F-score
printf "%-44s %8d %9.1f%% %7.1f%% %7.1f%%\n" "Point-MVSNet (this product, defaults)" "$NET_POINTS" "$NET_PRECISION" \
  "$NET_RECALL" "$NET_F"
printf "%-44s %8d %9.1f%% %7.1f%% %7.1f%%\n" "plane sweep (classical, same views)" "$SWEEP_POINTS" "$SWEEP_PRECISION" \
  "$SWEEP_RECALL" "$SWEEP_F"
printf "%-44s %8s %9.1f%% %7.1f%% %7.1f%%\n" "ground-truth depth, same fusion" "" 100 100 100
echo "Fused point cloud: $OUT/dense/fused.ply ($(( $(date +%s) - START )) s)"
echo "Seen-surface F-score: ${NET_F} % (plane sweep ${SWEEP_F} %, ground-truth depth 100 %)"
