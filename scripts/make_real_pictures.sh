#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The README's picture of real photographs, from the shipped defaults on the Middlebury temple ring (16 real
# photographs with calibrated cameras, no ground truth):
#   docs/images/temple_real.png  one view: photograph | defaults (geometric map) | the network alone | one plane
#                                sweep, in one depth scale with its colour bar, and the defaults' fused cloud
# COLMAP SfM on the known poses, then `patch_match_stereo` with its defaults and `colmap stereo_fusion` on all
# 16 views; the network alone and the sweep run on the pictured view only, in workspaces sharing the images.
# About 10 minutes on 2 cores. Usage: scripts/make_real_pictures.sh [WORK_DIR] [VIEW]
set -euo pipefail
cd "$(dirname "$0")/.."
WORK=${1:-temple_pictures}
VIEW=${2:-templeSR0004.png}
DATA=${DATA:-../shared/data/middlebury-temple-sparse-ring}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
OUTPUT=${OUTPUT:-docs/images/temple_real.png}
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ -d $DATA ]] || { echo "ERROR: $DATA: no such folder (the Middlebury temple ring)" >&2; exit 1; }
export QT_QPA_PLATFORM=offscreen

if [[ ! -f $WORK/dense/fused.ply ]]; then
  rm -rf "$WORK"
  echo "== COLMAP SfM on the known poses"
  "$RESEARCH_BIN" import_middlebury --input_path "$DATA" --output_path "$WORK/scene"
  bash scripts/sparse_from_known_poses.sh "$WORK/scene" "$WORK/dense" > "$WORK/sfm.log" 2>&1 ||
    { tail -20 "$WORK/sfm.log"; exit 1; }
  echo "== patch_match_stereo, defaults (16 views)"
  $BIN patch_match_stereo --workspace_path "$WORK/dense" > "$WORK/stereo.log" 2>&1 ||
    { tail -20 "$WORK/stereo.log"; exit 1; }
  colmap stereo_fusion --workspace_path "$WORK/dense" --input_type geometric --output_path "$WORK/dense/fused.ply.tmp" \
    --StereoFusion.min_num_pixels 3 > "$WORK/fusion.log" 2>&1 || { tail -20 "$WORK/fusion.log"; exit 1; }
  grep "Number of fused points" "$WORK/fusion.log" || true
  mv "$WORK/dense/fused.ply.tmp" "$WORK/dense/fused.ply"
fi

one_view() {  # NAME OPTIONS...: the pictured view alone, in a workspace sharing the images and sparse model
  local dir=$WORK/$1
  shift
  rm -rf "$dir"
  mkdir -p "$dir/stereo"
  ln -s "$(realpath "$WORK/dense/images")" "$dir/images"
  ln -s "$(realpath "$WORK/dense/sparse")" "$dir/sparse"
  cp "$WORK/dense/stereo/patch-match.cfg" "$dir/stereo/"
  $BIN patch_match_stereo --workspace_path "$dir" --image_names "$VIEW" "$@" > "$dir.log" 2>&1 ||
    { tail -20 "$dir.log"; exit 1; }
}
echo "== the network alone and one plane sweep on $VIEW"
one_view network_alone --PhotometricRefinement.rounds 0 --PatchMatchStereo.sweep_candidate 0
one_view plane_sweep --PatchMatchStereo.method plane_sweep

MAPS=stereo/depth_maps/$VIEW
$RESEARCH_BIN render_figure --workspace_path "$WORK/dense" --image_name "$VIEW" --orbit_deg 30 --scale 1.0 \
  --depth_unit m --output_path "$OUTPUT" \
  --panels "photograph $VIEW=$WORK/dense/images/$VIEW;defaults=$WORK/dense/$MAPS.geometric.bin;network alone=$WORK/network_alone/$MAPS.photometric.bin;plane sweep=$WORK/plane_sweep/$MAPS.photometric.bin;defaults fused (turned 30 deg)=$WORK/dense/fused.ply"
