#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Time and peak memory of the whole `patch_match_stereo` per preset on one real workspace, the runs interleaved
# (default, fast, one plane sweep, default, fast, ...) so that a neighbour's load falls on all of them alike. The
# workspace is a real TUM scene of the validation set (export_real_scene, COLMAP SfM on the known poses), or
# WORKSPACE, a dense workspace given. The runs and the table are `colmap_pointmvsnet_research benchmark_stereo`'s:
# each run from empty maps under GNU time; the median wall time, seconds a view, the peak RSS and the ratios against
# the defaults of the same run (OUT/presets_table.md); with PEER_SECONDS_PER_VIEW and PEER_RSS_MB (PatchmatchNet's
# figures, measured elsewhere), the ratios against those too. CONFIGS: benchmark_stereo's "name|options;..." (default:
# its own, the presets and one plane sweep).
# Usage: [SCENE=11] [MAX_IMAGE_SIZE=540] [REPEATS=3] [WORKSPACE=dense] [PEER_SECONDS_PER_VIEW=1.9 PEER_RSS_MB=730]
#        [CONFIGS="default|;fast|--PatchMatchStereo.preset fast"]
#        scripts/benchmark_presets.sh [OUT]
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-presets_benchmark}
SCENE=${SCENE:-11}
MAX_IMAGE_SIZE=${MAX_IMAGE_SIZE:-540}
REPEATS=${REPEATS:-3}
DATA=${DATA:-../shared/data/tum-rgbd-pairs}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN && -x $RESEARCH_BIN ]] || { echo "ERROR: $BIN or $RESEARCH_BIN not built (run scripts/build.sh)" >&2; exit 1; }
rm -rf "$OUT"
mkdir -p "$OUT"
if [[ -z ${WORKSPACE:-} ]]; then
  [[ -d $DATA ]] || { echo "ERROR: $DATA: no such folder (set DATA or WORKSPACE)" >&2; exit 1; }
  $RESEARCH_BIN export_real_scene --input_path "$DATA" --RealScene.index "$SCENE" --output_path "$OUT/scene" > "$OUT/export.log"
  bash scripts/sparse_from_known_poses.sh "$OUT/scene" "$OUT/dense" > "$OUT/sfm.log" 2>&1 ||
    { tail -20 "$OUT/sfm.log"; exit 1; }
  WORKSPACE=$OUT/dense
fi
[[ -f $WORKSPACE/stereo/patch-match.cfg ]] || { echo "ERROR: $WORKSPACE: not a dense workspace" >&2; exit 1; }
extra=()
[[ -n ${CONFIGS:-} ]] && extra+=(--Benchmark.configs "$CONFIGS")
if [[ -n ${PEER_SECONDS_PER_VIEW:-} && -n ${PEER_RSS_MB:-} ]]; then
  extra+=(--Benchmark.peer_name PatchmatchNet --Benchmark.peer_seconds_per_view "$PEER_SECONDS_PER_VIEW"
        --Benchmark.peer_rss_mb "$PEER_RSS_MB")
fi
"$RESEARCH_BIN" benchmark_stereo --workspace_path "$WORKSPACE" --output_path "$OUT/runs" --binary_path "$BIN" \
  --Benchmark.repeats "$REPEATS" --Benchmark.options "--PatchMatchStereo.max_image_size $MAX_IMAGE_SIZE" "${extra[@]}" |
  tee "$OUT/benchmark.log"
cp "$OUT/runs/stereo_benchmark.md" "$OUT/presets_table.md"
