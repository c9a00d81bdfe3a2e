#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The per-iteration table after COLMAP fusion: on the end-to-end scene (the demo's: 20 views of an
# object ring at 320x240 unless WIDTH / HEIGHT say otherwise, COLMAP CPU SfM), every stage of the network
# (coarse, flow_1..3) and the plane-sweep NCC baseline go through the same filters (photometric + geometric)
# and the unchanged `colmap stereo_fusion`;
# each fused.ply is scored against the surface the cameras see (the ground-truth depth maps fused by COLMAP)
# at 0.5 % of the scene extent. Prints a markdown table (also written to OUT/fused_table.md).
# Usage: [WIDTH=320 HEIGHT=240] scripts/compare_fused_clouds.sh [OUT] [WEIGHTS]
#        (defaults: ./fused_comparison, the shipped weights; WIDTH x HEIGHT: the rendered images' size)
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-fused_comparison}
WEIGHTS=${2:-weights/point_mvsnet.weights}
WIDTH=${WIDTH:-320}
HEIGHT=${HEIGHT:-240}
BIN=build/colmap_plugin/commands/colmap_pointmvsnet
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ -f $WEIGHTS ]] || { echo "ERROR: $WEIGHTS: no such weights file" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"

echo "== Scene and COLMAP SfM"
$RESEARCH_BIN render_scene --output_path "$OUT/scene" --Scene.kind object_ring --Scene.seed 11 --Scene.num_views 20 \
  --Scene.width "$WIDTH" --Scene.height "$HEIGHT" | tail -1
bash scripts/sparse_from_known_poses.sh "$OUT/scene" "$OUT/dense" > "$OUT/sfm.log" 2>&1 || { tail -20 "$OUT/sfm.log"; exit 1; }
EXTENT=$(awk '$1 == "extent" { print $2 }' "$OUT/dense/gt/scene_info.txt")
THRESHOLD=$(awk -v e="$EXTENT" 'BEGIN { printf "%.6g", 0.005 * e }')

fuse() {  # workspace input_type
  colmap stereo_fusion --workspace_path "$1" --input_type "$2" --output_path "$1/fused.ply" \
    --StereoFusion.min_num_pixels 3 > "$1/stereo_fusion.log" 2>&1 || { tail -20 "$1/stereo_fusion.log"; exit 1; }
}
copy_workspace() {  # -> a workspace sharing images and sparse model, with empty stereo maps
  mkdir -p "$1/stereo/depth_maps" "$1/stereo/normal_maps" "$1/stereo/confidence_maps"
  ln -s "$(realpath "$OUT/dense/images")" "$1/images"
  ln -s "$(realpath "$OUT/dense/sparse")" "$1/sparse"
  cp "$OUT/dense/stereo/patch-match.cfg" "$OUT/dense/stereo/fusion.cfg" "$1/stereo/"
}

echo "== Seen surface: the ground-truth depth maps through COLMAP fusion"
copy_workspace "$OUT/gt"
$BIN import_depth_maps --workspace_path "$OUT/gt" --input_path "$OUT/dense/gt/depth_maps" --NormalMap.window_radius 3 --NormalMap.window_step 1 | tail -1
fuse "$OUT/gt" photometric

TABLE="$OUT/fused_table.md"
{
  echo "| stage | fused points | accuracy median / extent | accuracy mean / extent | precision | completeness (recall) | F-score | stereo s / view |"
  echo "|---|---:|---:|---:|---:|---:|---:|---:|"
} > "$TABLE"
run() {  # name, stereo options...
  local name=$1
  shift
  local ws="$OUT/${name//[ ,]/_}"
  echo "== $name"
  copy_workspace "$ws"
  local start end
  start=$(date +%s.%N)
  $BIN patch_match_stereo --workspace_path "$ws" --PointMVSNet.weights_path "$WEIGHTS" \
    --PointMVSNet.num_depth_planes 96 "$@" > "$ws/stereo.log" 2>&1 || { tail -20 "$ws/stereo.log"; exit 1; }
  end=$(date +%s.%N)
  fuse "$ws" geometric
  $BIN evaluate_cloud --input_path "$ws/fused.ply" --gt_cloud_path "$OUT/gt/fused.ply" --threshold "$THRESHOLD" \
    > "$ws/evaluation.txt"
  awk -v name="$name" -v extent="$EXTENT" -v seconds="$(awk -v a="$start" -v b="$end" 'BEGIN { print (b - a) / 20 }')" '
    $1 == "points" { points = $2 }
    $1 == "accuracy" { mean = $5; median = $7 }
    $1 == "precision" { precision = $2 }
    $1 == "recall" { recall = $2 }
    $1 == "F-score" { f = $2 }
    END { printf "| %s | %d | %.3f %% | %.3f %% | %.1f %% | %.1f %% | %.1f %% | %.2f |\n", name, points,
          100 * median / extent, 100 * mean / extent, precision, recall, f, seconds }' "$ws/evaluation.txt" >> "$TABLE"
  tail -1 "$TABLE"
}
run coarse --PointMVSNet.num_iterations 0
run flow_1 --PointMVSNet.num_iterations 1
run flow_2 --PointMVSNet.num_iterations 2
run flow_3 --PointMVSNet.num_iterations 3
run "plane sweep NCC" --PatchMatchStereo.method plane_sweep
# The default takes the 4 best sources; on this 20-view ring the 3rd and 4th are 36 degrees away.
run "flow_3, 2 sources" --PointMVSNet.num_iterations 3 --PointMVSNet.num_source_views 2
run "plane sweep NCC, 2 sources" --PatchMatchStereo.method plane_sweep --PointMVSNet.num_source_views 2

echo
echo "Scene extent $EXTENT, threshold $THRESHOLD (0.5 %); ground truth: $(awk '$1 == "ground-truth" { print $3 }' "$OUT/flow_3/evaluation.txt") seen-surface points"
cat "$TABLE"
