#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Time and memory of the whole `patch_match_stereo` on a Tanks-and-Temples-sized scene, and the estimate for a
# full one: a rendered object seen from a 120-degree arc (VIEWS views at WIDTHxHEIGHT, default 12 at 1920x1080,
# so that neighbouring views share SIFT points as a real capture's do) goes through COLMAP SfM on
# the known poses (scripts/sparse_from_known_poses.sh), then the whole `patch_match_stereo` with the defaults and
# with the fast preset (`colmap_pointmvsnet_research benchmark_stereo`, REPEATS runs each, interleaved). Prints the
# seconds per view (network, I/O and filters included), each process's peak resident memory, and the time a
# SCENE_VIEWS-view scene (default 300) would take at that rate on this machine.
# Usage: [VIEWS=12] [WIDTH=1920] [HEIGHT=1080] [SCENE_VIEWS=300] [REPEATS=1] scripts/benchmark_large_scene.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-large_scene_benchmark}
VIEWS=${VIEWS:-12}
WIDTH=${WIDTH:-1920}
HEIGHT=${HEIGHT:-1080}
SCENE_VIEWS=${SCENE_VIEWS:-300}
REPEATS=${REPEATS:-1}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN && -x $RESEARCH_BIN ]] || { echo "ERROR: $BIN or $RESEARCH_BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ $VIEWS -ge 10 ]] || { echo "ERROR: VIEWS must be >= 10 (a measurement over at least 10 views)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"

echo "== Render $VIEWS views of an object at ${WIDTH}x${HEIGHT}"
$RESEARCH_BIN render_scene --output_path "$OUT/scene" --Scene.kind object_ring --Scene.trajectory ring \
  --Scene.ring_arc_deg 120 --Scene.seed 5 --Scene.num_views "$VIEWS" --Scene.width "$WIDTH" --Scene.height "$HEIGHT" \
  --Scene.supersampling 1 | tail -1
echo "== COLMAP SfM on the known poses"
SIFT_MAX_NUM_FEATURES=4096 bash scripts/sparse_from_known_poses.sh "$OUT/scene" "$OUT/dense" > "$OUT/sfm.log" 2>&1 ||
  { tail -20 "$OUT/sfm.log"; exit 1; }
echo "== patch_match_stereo per preset (benchmark_stereo: whole processes under GNU time)"
"$RESEARCH_BIN" benchmark_stereo --workspace_path "$OUT/dense" --output_path "$OUT/runs" --binary_path "$BIN" \
  --Benchmark.configs "default|;fast|--PatchMatchStereo.preset fast" --Benchmark.repeats "$REPEATS" \
  --Benchmark.scene_views "$SCENE_VIEWS" | tee "$OUT/benchmark.log"
