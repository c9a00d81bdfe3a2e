#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The documents' pictures, from the demo's output (scripts/demo.sh; run first when DEMO_DIR is missing):
#   docs/images/demo_fused.png  the fused clouds: network | plane sweep | ground-truth depth (same fusion)
#   docs/images/demo_depth.png  one view: image | ground truth | network | plane sweep (one colour scale)
# Run again whenever the weights change. Usage: scripts/make_pictures.sh [DEMO_DIR] [VIEW]
set -euo pipefail
cd "$(dirname "$0")/.."
DEMO=${1:-demo_output}
VIEW=${2:-000005.png}
BIN=build/colmap_plugin/commands/colmap_pointmvsnet
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
[[ -f $DEMO/dense/fused.ply ]] || bash scripts/demo.sh "$DEMO"
mkdir -p docs/images
$RESEARCH_BIN render_figure --workspace_path "$DEMO/dense" --image_name "$VIEW" --orbit_deg 25 --scale 1.5 \
  --output_path docs/images/demo_fused.png \
  --panels "Point-MVSNet (this product)=$DEMO/dense/fused.ply;plane sweep (classical)=$DEMO/plane_sweep/fused.ply;ground-truth depth, same fusion=$DEMO/seen_surface/fused.ply"
$RESEARCH_BIN render_figure --output_path docs/images/demo_depth.png \
  --panels "image $VIEW=$DEMO/dense/images/$VIEW;ground truth=$DEMO/dense/gt/depth_maps/$VIEW.bin;Point-MVSNet=$DEMO/dense/stereo/depth_maps/$VIEW.photometric.bin;plane sweep=$DEMO/plane_sweep/stereo/depth_maps/$VIEW.photometric.bin"
