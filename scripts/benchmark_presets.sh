#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Time and peak memory of the whole `patch_match_stereo` per preset on one real workspace, the runs interleaved
# (default, fast, one plane sweep, default, fast, ...) so that a neighbour's load falls on all of them alike. The
# workspace is a real TUM scene of the validation set (export_real_scene, COLMAP SfM on the known poses), or
# WORKSPACE, a dense workspace given. Each run starts from empty maps under /usr/bin/time -v. Prints a markdown table
# (also OUT/presets_table.md): the median wall time, seconds a view, the peak RSS and the ratios against the
# defaults of the same run; with PEER_SECONDS_PER_VIEW and PEER_RSS_MB (another method's figures, measured
# elsewhere), the ratios against those too.
# Usage: [SCENE=11] [MAX_IMAGE_SIZE=540] [REPEATS=3] [WORKSPACE=dense] [PEER_SECONDS_PER_VIEW=1.9 PEER_RSS_MB=730]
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
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
command -v /usr/bin/time > /dev/null || { echo "ERROR: /usr/bin/time not found (apt install time)" >&2; exit 1; }
[[ $REPEATS -ge 1 ]] || { echo "ERROR: REPEATS must be >= 1" >&2; exit 1; }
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
NAMES=("default" "fast" "one plane sweep")
OPTIONS=("" "--PatchMatchStereo.preset fast" "--PatchMatchStereo.method plane_sweep")
RESULTS=$OUT/runs.tsv  # name, repeat, seconds, peak MB
: > "$RESULTS"
for repeat in $(seq 1 "$REPEATS"); do
  for k in "${!NAMES[@]}"; do
    ws=$OUT/run_${k}_$repeat
    mkdir -p "$ws/stereo/depth_maps" "$ws/stereo/normal_maps" "$ws/stereo/confidence_maps"
    ln -s "$(realpath "$WORKSPACE/images")" "$ws/images"
    ln -s "$(realpath "$WORKSPACE/sparse")" "$ws/sparse"
    cp "$WORKSPACE/stereo/patch-match.cfg" "$WORKSPACE/stereo/fusion.cfg" "$ws/stereo/"
    read -r -a options <<< "${OPTIONS[$k]}"
    /usr/bin/time -v -o "$ws/time.txt" $BIN patch_match_stereo --workspace_path "$ws" \
      --PatchMatchStereo.max_image_size "$MAX_IMAGE_SIZE" "${options[@]}" > "$ws/stereo.log" 2>&1 ||
      { tail -20 "$ws/stereo.log"; exit 1; }
    seconds=$(awk -F': ' '/Elapsed \(wall clock\)/ { n = split($2, t, ":"); s = 0; for (i = 1; i <= n; ++i) s = s * 60 + t[i]; print s }' "$ws/time.txt")
    peak=$(awk -F': ' '/Maximum resident set size/ { printf "%.0f", $2 / 1024 }' "$ws/time.txt")
    printf '%s\t%s\t%s\t%s\n' "${NAMES[$k]}" "$repeat" "$seconds" "$peak" >> "$RESULTS"
    echo "${NAMES[$k]}, run $repeat: $seconds s, peak RSS $peak MB"
    [[ $repeat -eq 1 ]] && cp "$ws/stereo.log" "$OUT/stereo_${k}.log"
    rm -rf "$ws"
  done
done
MAP_SIZE=$(grep -m1 -oE "Wrote [0-9]+x[0-9]+ maps" "$OUT/stereo_0.log" | awk '{ print $2 }')
VIEWS=$(grep -m1 -oE "Processing view 1 / [0-9]+" "$OUT/stereo_0.log" | awk '{ print $5 }')
{
  echo "Whole \`patch_match_stereo\`, $VIEWS views (maps $MAP_SIZE), median of $REPEATS interleaved runs:"
  echo
  header="| preset | wall times | median s / view | peak RSS (max) | time / defaults | RSS / defaults |"
  rule="|---|---|---:|---:|---:|---:|"
  if [[ -n ${PEER_SECONDS_PER_VIEW:-} && -n ${PEER_RSS_MB:-} ]]; then
    header+=" time / peer ($PEER_SECONDS_PER_VIEW s) | RSS / peer ($PEER_RSS_MB MB) |"
    rule+="---:|---:|"
  fi
  echo "$header"
  echo "$rule"
  awk -F'\t' -v views="$VIEWS" -v peer_s="${PEER_SECONDS_PER_VIEW:-}" \
    -v peer_mb="${PEER_RSS_MB:-}" '
    { n[$1]++; t[$1, n[$1]] = $3; if ($4 > m[$1]) m[$1] = $4; if (!($1 in order)) { order[$1] = ++count; name[count] = $1 } }
    function median(key,    i, j, k, v, a) {
      k = n[key]; for (i = 1; i <= k; ++i) a[i] = t[key, i]
      for (i = 1; i <= k; ++i) for (j = i + 1; j <= k; ++j) if (a[j] < a[i]) { v = a[i]; a[i] = a[j]; a[j] = v }
      return k % 2 ? a[(k + 1) / 2] : (a[k / 2] + a[k / 2 + 1]) / 2
    }
    END {
      base = median("default"); base_mb = m["default"]
      for (c = 1; c <= count; ++c) {
        key = name[c]; times = ""
        for (i = 1; i <= n[key]; ++i) times = times (i > 1 ? ", " : "") sprintf("%.1f s", t[key, i])
        s = median(key)
        printf "| %s | %s | %.2f | %d MB | %.2f | %.2f |", key, times, s / views, m[key], s / base, m[key] / base_mb
        if (peer_s != "") printf " %.2f | %.2f |", s / views / peer_s, m[key] / peer_mb
        printf "\n"
      }
    }' "$RESULTS"
} | tee "$OUT/presets_table.md"
