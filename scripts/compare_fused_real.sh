#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The fused-cloud comparison of compare_fused_clouds.sh on real photographs with sensor ground truth: each real
# multi-view scene of the TUM RGB-D pairs (export_real_scene: two-view pairs that share a frame, merged; 3-6 views)
# goes through COLMAP SfM with the known poses (scripts/sparse_from_known_poses.sh), then the network (defaults) and
# the plane-sweep NCC baseline, each fused by the unchanged `colmap stereo_fusion --input_type geometric`. Every
# fused.ply is scored against the surface the cameras see (the Kinect depth maps fused by COLMAP) at metric
# thresholds: the poses and depth are in metres. Prints a markdown table (also written to OUT/fused_real_table.md):
# one row per method and scene, then per method a pooled row (precision weighted by fused points, recall by
# ground-truth points) and a mean row (per-scene figures averaged). Scenes whose SfM finds no points (low texture)
# or whose fusion fails are listed as failed and left out of the pooled and mean rows. A second table (also
# OUT/pixel_real_table.md) scores the same runs' maps per pixel against the Kinect depth (evaluate_depth): the
# network's refined, unrefined and per-pixel chosen maps, the sweep's, and each method's geometric (fused) maps.
# Usage: [SCENES="0 3"] [THRESHOLDS="0.02 0.05 0.10"] [DATA=...] scripts/compare_fused_real.sh [OUT] [WEIGHTS]
#        SCENES: export_real_scene indices (default: every scene of 3+ frames); THRESHOLDS: metres;
#        DATA: the set (default ../shared/data/tum-rgbd-pairs beside the source tree); OUT: default ./fused_real_comparison;
#        STEREO_OPTIONS: extra patch_match_stereo options for both methods (e.g. filter settings);
#        VARIANT="name|options": a third row set, the network with these extra options (one change measured
#        against the defaults in the same run, e.g. VARIANT="network, upsampled|--PointMVSNet.upsample_maps 1";
#        VARIANT2 ... VARIANT6: further row sets, the same way (a variant's --PointMVSNet.weights_path replaces
#        WEIGHTS); METHODS_ONLY=network: leave out the plane sweep);
#        WITHOUT_NETWORK=1: a row set of the defaults' own maps with the network's map removed (the first sweep's
#        map in its place, the other sweeps as candidates), re-filtered by geometric_filter: what the sweeps and the
#        per-pixel choice reach without the network, in the same run;
#        REGISTER_POSES=1 (default): the frames' poses are first registered to each other through the ground-truth
#        depth (export_real_scene --RealScene.register_poses; TUM's poses are off by a few pixels, which would be
#        measured instead of the stereo); 0: the poses as given.
set -euo pipefail
cd "$(dirname "$0")/.."
OUT=${1:-fused_real_comparison}
WEIGHTS=${2:-weights/point_mvsnet.weights}
DATA=${DATA:-../shared/data/tum-rgbd-pairs}  # beside the source tree
THRESHOLDS=${THRESHOLDS:-0.02 0.05 0.10}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}  # BIN=copy: a binary a rebuild does not replace mid-run
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ -f $WEIGHTS ]] || { echo "ERROR: $WEIGHTS: no such weights file" >&2; exit 1; }
[[ -d $DATA ]] || { echo "ERROR: $DATA: no such folder (set DATA to the tum-rgbd-pairs folder)" >&2; exit 1; }
read -r -a THRESHOLD_LIST <<< "$THRESHOLDS"
[[ ${#THRESHOLD_LIST[@]} -gt 0 ]] || { echo "ERROR: THRESHOLDS is empty" >&2; exit 1; }
if [[ -z ${SCENES:-} ]]; then
  SCENES=$($RESEARCH_BIN export_real_scene --input_path "$DATA" --RealScene.list 1 | awk '!/^#/ { printf "%s ", $1 }')
fi
rm -rf "$OUT"
mkdir -p "$OUT"
# One line per method and scene: method, index, name, views, status, points, gt points, seconds, then
# precision, recall, F (percent) per threshold. The table is written from it at the end.
RESULTS="$OUT/results.tsv"
: > "$RESULTS"
# Per-pixel scores: method, map, scene index, ground-truth pixels, predicted pixels, pixels within 1 / 2 / 5 %.
PIXELS="$OUT/pixels.tsv"
: > "$PIXELS"
PIXEL_THRESHOLDS="0.01,0.02,0.05"
METHODS=("network")
VARIANT_NAMES=()
VARIANT_OPTION_LINES=()
for variant in "${VARIANT:-}" "${VARIANT2:-}" "${VARIANT3:-}" "${VARIANT4:-}" "${VARIANT5:-}" "${VARIANT6:-}"; do
  [[ -n $variant ]] || continue
  name=${variant%%|*}
  [[ $variant == *"|"* && -n $name ]] || { echo "ERROR: VARIANT and VARIANT2 must be 'name|options'" >&2; exit 1; }
  VARIANT_NAMES+=("$name")
  VARIANT_OPTION_LINES+=("${variant#*|}")
  METHODS+=("$name")
done
WITHOUT_NETWORK_NAME="sweeps and choice, network's map removed"
[[ ${WITHOUT_NETWORK:-0} == 1 ]] && METHODS+=("$WITHOUT_NETWORK_NAME")
[[ ${METHODS_ONLY:-} == network ]] || METHODS+=("plane sweep NCC")

ply_vertices() {  # file -> its vertex count (0 when the file is missing)
  [[ -f $1 ]] || { echo 0; return; }
  LC_ALL=C awk '/^element vertex/ { print $3; found = 1; exit } /^end_header/ { exit } END { if (!found) print 0 }' "$1"
}
copy_workspace() {  # dense ws -> a workspace sharing images and sparse model, with empty stereo maps
  mkdir -p "$2/stereo/depth_maps" "$2/stereo/normal_maps" "$2/stereo/confidence_maps"
  ln -s "$(realpath "$1/images")" "$2/images"
  ln -s "$(realpath "$1/sparse")" "$2/sparse"
  cp "$1/stereo/patch-match.cfg" "$1/stereo/fusion.cfg" "$2/stereo/"
}
fuse() {  # workspace input_type
  colmap stereo_fusion --workspace_path "$1" --input_type "$2" --output_path "$1/fused.ply" \
    --StereoFusion.min_num_pixels 2 > "$1/stereo_fusion.log" 2>&1
}
score_pixels() {  # workspace map_type method label index: its maps against the Kinect depth, into PIXELS
  local log="$1/evaluate_depth.$2.txt"
  if ! $BIN evaluate_depth --workspace_path "$1" --gt_path "$GT_DEPTH" --input_type "$2" \
    --Evaluation.relative_thresholds "$PIXEL_THRESHOLDS" --Evaluation.per_view 0 > "$log" 2>&1; then
    tail -3 "$log"
    return
  fi
  awk -v method="$3" -v label="$4" -v scene="$5" '$1 == "ALL" && $2 == "counts:" {
    printf "%s\t%s\t%s\t%s\t%s\t%s\t%s\t%s\n", method, label, scene, $5, $7, $10, $12, $14 }' \
    "$log" | tr -d ',' >> "$PIXELS"
}
score_network_pixels() {  # workspace method index [options]: the refined, unrefined and per-pixel chosen maps
  local ws=$1 method=$2 index=$3 chosen="$1.chosen"
  shift 3
  # The run's --GeometricFilter.* options (a variant's filter), for the choice below.
  local filter_options=() option
  while [[ $# -gt 0 ]]; do
    option=$1; shift
    if [[ $option == --GeometricFilter.* && $# -gt 0 ]]; then filter_options+=("$option" "$1"); shift; fi
  done
  score_pixels "$ws" photometric "$method" "refined (photometric)" "$index"
  ls "$ws"/stereo/depth_maps/*.unrefined.bin > /dev/null 2>&1 &&
    score_pixels "$ws" unrefined "$method" "before the refinement" "$index"
  # Every candidate map the run wrote (unrefined, sweep, sweep_1, ...), as the filter reads them.
  local candidates=()
  mapfile -t candidates < <(ls "$ws"/stereo/depth_maps/*.bin | grep -v -e '\.photometric\.bin$' -e '\.geometric\.bin$')
  [[ ${#candidates[@]} -gt 0 ]] || return 0  # no candidates: nothing to choose between
  # The geometric filter's per-pixel choice without its removal (min_num_consistent 0), in a scratch copy.
  copy_workspace "$DENSE" "$chosen"
  cp "$ws"/stereo/depth_maps/*.photometric.bin "${candidates[@]}" "$chosen/stereo/depth_maps/"
  if $BIN geometric_filter --workspace_path "$chosen" "${filter_options[@]}" --GeometricFilter.min_num_consistent 0 \
    --GeometricFilter.many_sources_min_num_consistent 0 \
    > "$chosen/filter.log" 2>&1; then
    score_pixels "$chosen" geometric "$method" "chosen per pixel (unfiltered)" "$index"
  else
    tail -3 "$chosen/filter.log"
  fi
  rm -rf "$chosen"
}
record_failure() {  # method index name views why
  printf '%s\t%s\t%s\t%s\t%s\n' "$1" "$2" "$3" "$4" "$5" >> "$RESULTS"
}
record_failed_scene() {  # index name views why
  local method
  for method in "${METHODS[@]}"; do record_failure "$method" "$@"; done
}

run_method() {  # dense index name views method stereo options...
  local dense=$1 index=$2 name=$3 views=$4 method=$5
  shift 5
  local ws="$OUT/scene_$index/${method// /_}"
  copy_workspace "$dense" "$ws"
  local start end
  start=$(date +%s.%N)
  local extra=() weights=(--PointMVSNet.weights_path "$WEIGHTS")
  read -r -a extra <<< "${STEREO_OPTIONS:-}"
  [[ " $* " == *" --PointMVSNet.weights_path "* ]] && weights=()  # the variant's own weights
  if ! $BIN patch_match_stereo --workspace_path "$ws" "${weights[@]}" "$@" "${extra[@]}" \
    > "$ws/stereo.log" 2>&1; then
    tail -5 "$ws/stereo.log"
    record_failure "$method" "$index" "$name" "$views" "failed: stereo"
    return
  fi
  end=$(date +%s.%N)
  local seconds
  seconds=$(awk -v a="$start" -v b="$end" 'BEGIN { printf "%.3f", b - a }')
  if [[ $method == "plane sweep NCC" ]]; then
    score_pixels "$ws" photometric "$method" "photometric" "$index"
  else
    score_network_pixels "$ws" "$method" "$index" "$@" "${extra[@]}"
  fi
  fuse_and_score "$ws" "$index" "$name" "$views" "$method" "$seconds"
}

fuse_and_score() {  # workspace index name views method seconds: fused, scored, one row of RESULTS
  local ws=$1 index=$2 name=$3 views=$4 method=$5 seconds=$6
  score_pixels "$ws" geometric "$method" "geometric (fused)" "$index"
  if ! fuse "$ws" geometric; then
    tail -5 "$ws/stereo_fusion.log"
    record_failure "$method" "$index" "$name" "$views" "failed: fusion"
    return
  fi
  local points gt_points row threshold
  points=$(ply_vertices "$ws/fused.ply")
  gt_points=$(ply_vertices "$GT_CLOUD")
  row=$(printf '%s\t%s\t%s\t%s\tok\t%s\t%s\t%s' "$method" "$index" "$name" "$views" "$points" "$gt_points" "$seconds")
  for threshold in "${THRESHOLD_LIST[@]}"; do
    if [[ $points -eq 0 ]]; then  # nothing fused: no precision, nothing recalled
      row+=$'\t-\t0\t0'
      continue
    fi
    if ! $BIN evaluate_cloud --input_path "$ws/fused.ply" --gt_cloud_path "$GT_CLOUD" --threshold "$threshold" \
      > "$ws/evaluation_$threshold.txt" 2>&1; then
      tail -5 "$ws/evaluation_$threshold.txt"
      record_failure "$method" "$index" "$name" "$views" "failed: evaluate_cloud"
      return
    fi
    row+=$(awk '$1 == "precision" { p = $2 } $1 == "recall" { r = $2 } $1 == "F-score" { f = $2 }
                END { printf "\t%s\t%s\t%s", p, r, f }' "$ws/evaluation_$threshold.txt")
  done
  echo "$row" >> "$RESULTS"
  echo "   $method: $points points, $seconds s for $views views"
}

run_without_network() {  # index name views: the defaults' maps of this scene without the network's, re-filtered
  local index=$1 name=$2 views=$3 source="$OUT/scene_$1/network" ws="$OUT/scene_$1/without_network" map base
  [[ -f $source/stereo.log ]] || { record_failure "$WITHOUT_NETWORK_NAME" "$index" "$name" "$views" "failed: no defaults run"; return; }
  copy_workspace "$DENSE" "$ws"
  for map in "$source"/stereo/depth_maps/*.sweep.bin; do
    base=$(basename "$map" .sweep.bin)
    cp "$map" "$ws/stereo/depth_maps/$base.photometric.bin"
    cp "$source"/stereo/depth_maps/"$base".sweep_[0-9]*.bin "$ws/stereo/depth_maps/" 2> /dev/null || true
  done
  cp "$source"/stereo/confidence_maps/*.bin "$ws/stereo/confidence_maps/"
  if ! $BIN geometric_filter --workspace_path "$ws" > "$ws/filter.log" 2>&1; then
    tail -3 "$ws/filter.log"
    record_failure "$WITHOUT_NETWORK_NAME" "$index" "$name" "$views" "failed: geometric_filter"
    return
  fi
  score_pixels "$ws" photometric "$WITHOUT_NETWORK_NAME" "photometric" "$index"
  fuse_and_score "$ws" "$index" "$name" "$views" "$WITHOUT_NETWORK_NAME" 0
}

for index in $SCENES; do
  S="$OUT/scene_$index"
  mkdir -p "$S"
  $RESEARCH_BIN export_real_scene --input_path "$DATA" --RealScene.index "$index" --output_path "$S/scene" \
    --RealScene.register_poses "${REGISTER_POSES:-1}" \
    > "$S/export.log" 2>&1 || { cat "$S/export.log" >&2; exit 1; }
  NAME=$(awk '$1 == "scene" { print $2 }' "$S/scene/gt/scene_info.txt")
  VIEWS=$(awk '$1 == "num_views" { print $2 }' "$S/scene/gt/scene_info.txt")
  echo "== Scene $index: $NAME ($VIEWS views), COLMAP SfM with the known poses"
  if ! bash scripts/sparse_from_known_poses.sh "$S/scene" "$S/dense" > "$S/sfm.log" 2>&1; then
    echo "   SfM failed: $(grep -m1 ERROR "$S/sfm.log" || tail -1 "$S/sfm.log")"
    record_failed_scene "$index" "$NAME" "$VIEWS" "failed: SfM"
    continue
  fi
  grep "points3D:" "$S/sfm.log" || true
  echo "== Scene $index: seen surface (the ground-truth depth through COLMAP fusion)"
  copy_workspace "$S/dense" "$S/gt"
  GT_CLOUD="$S/gt/fused.ply"
  # The reference keeps the normals it was first measured with (dense 7x7 plane fits): fusion merges by normals, so
  # the seen-surface cloud, and every score against it, would change with the product's normal default.
  if ! $BIN import_depth_maps --workspace_path "$S/gt" --input_path "$S/dense/gt/depth_maps" --NormalMap.window_radius 3 --NormalMap.window_step 1 \
       > "$S/gt/import.log" 2>&1 || ! fuse "$S/gt" photometric || [[ $(ply_vertices "$GT_CLOUD") -eq 0 ]]; then
    echo "   ground-truth fusion failed (logs in $S/gt)"
    record_failed_scene "$index" "$NAME" "$VIEWS" "failed: ground-truth fusion"
    continue
  fi
  echo "   $(ply_vertices "$GT_CLOUD") seen-surface points"
  GT_DEPTH="$S/dense/gt"
  DENSE="$S/dense"
  echo "== Scene $index: stereo"
  run_method "$S/dense" "$index" "$NAME" "$VIEWS" "network"
  [[ ${WITHOUT_NETWORK:-0} == 1 ]] && run_without_network "$index" "$NAME" "$VIEWS"
  for v in "${!VARIANT_NAMES[@]}"; do
    read -r -a variant_options <<< "${VARIANT_OPTION_LINES[$v]}"
    run_method "$S/dense" "$index" "$NAME" "$VIEWS" "${VARIANT_NAMES[$v]}" "${variant_options[@]}"
  done
  [[ ${METHODS_ONLY:-} == network ]] ||
    run_method "$S/dense" "$index" "$NAME" "$VIEWS" "plane sweep NCC" --PatchMatchStereo.method plane_sweep
done

TABLE="$OUT/fused_real_table.md"
METHOD_LIST=$(IFS='|'; echo "${METHODS[*]}")
awk -F'\t' -v thresholds="$THRESHOLDS" -v methods="$METHOD_LIST" '
  BEGIN {
    nt = split(thresholds, t, " ")
    nm = split(methods, m, "|")
    header = "| method | scene | views | fused points"
    rule = "|---|---|---:|---:"
    for (k = 1; k <= nt; ++k) {
      header = header sprintf(" | P @ %s m | R @ %s m | F @ %s m", t[k], t[k], t[k])
      rule = rule "|---:|---:|---:"
    }
    print header " | stereo s / view |"
    print rule "|---:|"
  }
  { line[NR] = $0 }
  function fscore(p, r) { return p + r > 0 ? 2 * p * r / (p + r) : 0 }
  END {
    for (j = 1; j <= nm; ++j) {
      scenes = 0; ok = 0; points = 0; gt = 0; seconds = 0; views = 0; per_view = 0
      for (k = 1; k <= nt; ++k) { wp[k] = 0; wr[k] = 0; sp[k] = 0; np[k] = 0; sr[k] = 0; sf[k] = 0 }
      for (i = 1; i <= NR; ++i) {
        n = split(line[i], c, "\t")
        if (c[1] != m[j]) continue
        ++scenes
        row = sprintf("| %s | %s %s | %s", c[1], c[2], c[3], c[4])
        if (c[5] != "ok") {
          row = row " | " c[5]
          for (k = 1; k <= nt; ++k) row = row " | | |"
          print row " | |"
          continue
        }
        ++ok; points += c[6]; gt += c[7]; seconds += c[8]; views += c[4]; per_view += c[8] / c[4]
        row = row sprintf(" | %d", c[6])
        for (k = 1; k <= nt; ++k) {
          p = c[9 + 3 * (k - 1)]; r = c[10 + 3 * (k - 1)]; f = c[11 + 3 * (k - 1)]
          if (p != "-") { wp[k] += p * c[6]; sp[k] += p; ++np[k] }
          wr[k] += r * c[7]; sr[k] += r; sf[k] += f
          row = row sprintf(" | %s | %.1f %% | %.1f %%", p == "-" ? "-" : sprintf("%.1f %%", p), r, f)
        }
        print row sprintf(" | %.2f |", c[8] / c[4])
      }
      if (ok == 0) {
        printf "| %s | pooled (0 of %d scenes) | | no scene succeeded", m[j], scenes
        for (k = 1; k <= nt; ++k) printf " | | |"
        print " | |"
        continue
      }
      row = sprintf("| %s | **pooled** (%d of %d scenes) | %d | %d", m[j], ok, scenes, views, points)
      for (k = 1; k <= nt; ++k) {
        p = points > 0 ? wp[k] / points : 0
        r = gt > 0 ? wr[k] / gt : 0
        row = row sprintf(" | %.1f %% | %.1f %% | %.1f %%", p, r, fscore(p, r))
      }
      print row sprintf(" | %.2f |", seconds / views)
      row = sprintf("| %s | **mean** (%d of %d scenes) | %.1f | %.0f", m[j], ok, scenes, views / ok, points / ok)
      for (k = 1; k <= nt; ++k)
        row = row sprintf(" | %s | %.1f %% | %.1f %%", np[k] > 0 ? sprintf("%.1f %%", sp[k] / np[k]) : "-",
                          sr[k] / ok, sf[k] / ok)
      print row sprintf(" | %.2f |", per_view / ok)
    }
  }' "$RESULTS" > "$TABLE"

PIXEL_TABLE="$OUT/pixel_real_table.md"
awk -F'\t' '
  BEGIN {
    print "| method | map | completeness | within 1 % | within 2 % | within 5 % | ground truth within 2 % |"
    print "|---|---|---:|---:|---:|---:|---:|"
  }
  {
    key = $1 "\t" $2
    if (!(key in gt)) order[++n] = key
    gt[key] += $4; predicted[key] += $5; w1[key] += $6; w2[key] += $7; w5[key] += $8; scenes[key]++
  }
  END {
    for (i = 1; i <= n; ++i) {
      k = order[i]; split(k, name, "\t"); p = predicted[k] > 0 ? predicted[k] : 1
      printf "| %s | %s (%d scenes) | %.3f | %.3f | %.3f | %.3f | %.3f |\n", name[1], name[2], scenes[k],
             predicted[k] / gt[k], w1[k] / p, w2[k] / p, w5[k] / p, w2[k] / gt[k]
    }
  }' "$PIXELS" > "$PIXEL_TABLE"

echo
echo "Data $DATA, scenes: $SCENES; thresholds (m): $THRESHOLDS; ground truth: the Kinect depth of every view fused by"
echo "COLMAP (min_num_pixels 2). Precision, recall and F against it at each threshold."
cat "$TABLE"
echo
echo "Per pixel, the same runs' maps of every view against its Kinect depth, pooled over the scenes (within: of the"
echo "predicted pixels; the last column of the ground-truth pixels):"
cat "$PIXEL_TABLE"
