#!/usr/bin/env bash
# The main job on a scene rendered in the repository: render -> COLMAP CPU SfM -> image_undistorter ->
# our stereo -> COLMAP's stereo_fusion -> accuracy of fused.ply against the scene's ground truth.
# Usage: scripts/demo.sh [OUTPUT_DIR]   (default: ./demo_output)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-demo_output}
BIN=build/colmap_plugin/commands/colmap_pointmvsnet
WEIGHTS=weights/point_mvsnet.weights
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"

echo "== 1. Render a 20-view object scene with exact ground truth"
$BIN render_scene --output_path "$OUT/scene" --Scene.kind object_ring --Scene.seed 11 --Scene.num_views 20 \
  --Scene.width 320 --Scene.height 240 | tail -3

echo "== 2. COLMAP: SIFT (CPU), exhaustive matching, point_triangulator on the known poses, image_undistorter"
bash scripts/sparse_from_known_poses.sh "$OUT/scene" "$OUT/dense"

echo "== 3. Dense stereo"
if [[ -f $WEIGHTS ]]; then
  $BIN patch_match_stereo --workspace_path "$OUT/dense" --PointMVSNet.num_depth_planes 96
else
  echo "NOTE: $WEIGHTS does not exist yet (no trained network): the demo uses the scene's GROUND-TRUTH depth"
  echo "      in place of the network's, to show the rest of the pipeline."
  $BIN import_depth_maps --workspace_path "$OUT/dense" --input_path "$OUT/dense/gt/depth_maps" | tail -1
  $BIN geometric_filter --workspace_path "$OUT/dense" | tail -2
fi

echo "== 4. COLMAP stereo_fusion (unchanged COLMAP command)"
colmap stereo_fusion --workspace_path "$OUT/dense" --input_type geometric --output_path "$OUT/dense/fused.ply" \
  --StereoFusion.min_num_pixels 3 > "$OUT/stereo_fusion.log" 2>&1 || { tail -20 "$OUT/stereo_fusion.log"; exit 1; }
grep -E "Number of fused points" "$OUT/stereo_fusion.log" || true

echo "== 5. Accuracy of fused.ply against the ground-truth mesh (threshold 0.5 % of the scene extent)"
EXTENT=$(awk '$1 == "extent" { print $2 }' "$OUT/dense/gt/scene_info.txt")
THRESHOLD=$(awk -v e="$EXTENT" 'BEGIN { printf "%.6g", 0.005 * e }')
echo "scene extent $EXTENT"
$BIN evaluate_cloud --input_path "$OUT/dense/fused.ply" --gt_mesh_path "$OUT/dense/gt/mesh.ply" --threshold "$THRESHOLD"
echo "(recall counts the whole ground-truth mesh, including surfaces no camera sees; tests/e2e scores against the seen surface)"
echo "Fused point cloud: $OUT/dense/fused.ply"
