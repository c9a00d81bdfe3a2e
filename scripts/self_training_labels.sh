#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Labels for self-training on real photographs without ground truth: each real scene of DATA (two-view samples that
# share a frame, merged; MIN_FRAMES-6 views) goes through COLMAP SfM with its known poses (scripts/sparse_from_known_poses.sh)
# and the product's default patch_match_stereo. The geometric maps it writes (the depths most sources confirm) are
# the labels `train --Train.workspace_data_path` reads; the data's own depth is never read. Prints, and writes to
# OUT/workspaces.txt, the comma-separated list of the dense workspaces that have labels. The data's ground truth is
# moved out of the scene (OUT/scene_<i>/ground_truth_not_used) before SfM, to score the labels, not to make them.
# Usage: [COUNT=40] [MIN_FRAMES=3] [BIN=...] [STEREO_OPTIONS=...] scripts/self_training_labels.sh DATA OUT
#        COUNT: scenes spread evenly over DATA's list (all when it has fewer); MIN_FRAMES: 3 (COLMAP 3.8's
#        point_triangulator finds no point on the two-view pairs of real-training-pairs); STEREO_OPTIONS: extra
#        patch_match_stereo options (e.g. the weights of an earlier round: --PointMVSNet.weights_path FILE).
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=${1:?usage: $0 DATA OUT}
OUT=${2:?usage: $0 DATA OUT}
COUNT=${COUNT:-40}
MIN_FRAMES=${MIN_FRAMES:-3}
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
RESEARCH_BIN=${RESEARCH_BIN:-build/pointmvsnet/research/commands/colmap_pointmvsnet_research}  # the research tools
export QT_QPA_PLATFORM=offscreen
[[ -x $BIN ]] || { echo "ERROR: $BIN not built (run scripts/build.sh)" >&2; exit 1; }
[[ -d $DATA ]] || { echo "ERROR: $DATA: no such folder" >&2; exit 1; }
mkdir -p "$OUT"
mapfile -t ALL < <($RESEARCH_BIN export_real_scene --input_path "$DATA" --RealScene.list 1 --RealScene.min_frames "$MIN_FRAMES" |
                   awk '!/^#/ { print $1 }')
[[ ${#ALL[@]} -gt 0 ]] || { echo "ERROR: $DATA: no scene of $MIN_FRAMES or more frames" >&2; exit 1; }
n=${#ALL[@]}
[[ $COUNT -lt $n ]] || COUNT=$n
read -r -a extra <<< "${STEREO_OPTIONS:-}"
workspaces=()
for ((k = 0; k < COUNT; ++k)); do
  index=${ALL[$(( (2 * k + 1) * n / (2 * COUNT) ))]}
  S="$OUT/scene_$index"
  echo "== Scene $index ($((k + 1)) / $COUNT)"
  if [[ ! -f $S/dense/stereo/fusion.cfg ]]; then
    rm -rf "$S"
    mkdir -p "$S"
    $RESEARCH_BIN export_real_scene --input_path "$DATA" --RealScene.index "$index" --RealScene.min_frames "$MIN_FRAMES" \
      --output_path "$S/scene" > "$S/export.log" 2>&1 || { tail -3 "$S/export.log"; continue; }
    # The data's depth is never a label: kept aside only to measure the labels (evaluate_depth --gt_path).
    [[ -d $S/scene/gt ]] && mv "$S/scene/gt" "$S/ground_truth_not_used"
    if ! bash scripts/sparse_from_known_poses.sh "$S/scene" "$S/dense" > "$S/sfm.log" 2>&1; then
      echo "   SfM failed: $(grep -m1 ERROR "$S/sfm.log" || tail -1 "$S/sfm.log")"
      continue
    fi
    if ! $BIN patch_match_stereo --workspace_path "$S/dense" "${extra[@]}" > "$S/stereo.log" 2>&1; then
      echo "   stereo failed: $(tail -1 "$S/stereo.log")"
      continue
    fi
  fi
  grep -m1 "depths kept" "$S/stereo.log" | sed 's/^/   /' || true
  workspaces+=("$S/dense")
done
list=$(IFS=,; echo "${workspaces[*]}")
echo "$list" > "$OUT/workspaces.txt"
echo "${#workspaces[@]} workspaces with labels: $OUT/workspaces.txt"
