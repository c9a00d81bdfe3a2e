#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Time and memory of the whole `patch_match_stereo` on a Tanks-and-Temples-sized scene, and the estimate for a
# full one: a rendered object seen from a 120-degree arc (VIEWS views at WIDTHxHEIGHT, default 12 at 1920x1080,
# so that neighbouring views share SIFT points as a real capture's do) goes through COLMAP SfM on
# the known poses (scripts/sparse_from_known_poses.sh), then `patch_match_stereo` with its defaults under
# /usr/bin/time. Prints the seconds per view (network, I/O and filters included), the process's peak resident
# memory, and the time a SCENE_VIEWS-view scene (default 300) would take at that rate on this machine.
# Usage: [VIEWS=12] [WIDTH=1920] [HEIGHT=1080] [SCENE_VIEWS=300] scripts/benchmark_large_scene.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-large_scene_benchmark}
VIEWS=${VIEWS:-12}
WIDTH=${WIDTH:-1920}
HEIGHT=${HEIGHT:-1080}
SCENE_VIEWS=${SCENE_VIEWS:-300}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ $VIEWS -ge 10 ]] || { echo "ERROR: VIEWS must be >= 10 (a measurement over at least 10 views)" >&2; exit 1; }
command -v /usr/bin/time > /dev/null || { echo "ERROR: /usr/bin/time not found (apt install time)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"

echo "== Render $VIEWS views of an object at ${WIDTH}x${HEIGHT}"
$RESEARCH_BIN render_scene --output_path "$OUT/scene" --Scene.kind object_ring --Scene.trajectory ring \
  --Scene.ring_arc_deg 120 --Scene.seed 5 --Scene.num_views "$VIEWS" --Scene.width "$WIDTH" --Scene.height "$HEIGHT" \
  --Scene.supersampling 1 | tail -1
echo "== COLMAP SfM on the known poses"
SIFT_MAX_NUM_FEATURES=4096 bash scripts/sparse_from_known_poses.sh "$OUT/scene" "$OUT/dense" > "$OUT/sfm.log" 2>&1 ||
  { tail -20 "$OUT/sfm.log"; exit 1; }
echo "== patch_match_stereo (defaults)"
/usr/bin/time -v -o "$OUT/time.txt" $BIN patch_match_stereo --workspace_path "$OUT/dense" > "$OUT/stereo.log" 2>&1 ||
  { tail -20 "$OUT/stereo.log"; exit 1; }
SECONDS_ALL=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s }' "$OUT/time.txt")
PEAK_MB=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$OUT/time.txt")
MAP_SIZE=$(grep -m1 -oE "Wrote [0-9]+x[0-9]+ maps" "$OUT/stereo.log" | awk '{ print $2 }')
awk -v s="$SECONDS_ALL" -v n="$VIEWS" -v m="$PEAK_MB" -v total="$SCENE_VIEWS" -v w="$WIDTH" -v h="$HEIGHT" -v maps="$MAP_SIZE" 'BEGIN {
  printf "%d views at %dx%d (maps %s): %.1f s in all, %.2f s a view, peak RSS %d MB\n", n, w, h, maps, s, s / n, m
  printf "Estimate for %d views: %.1f min on this machine (the per-view rate; memory does not grow with the views)\n",
         total, total * s / n / 60
}'
