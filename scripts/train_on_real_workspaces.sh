#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The training recipe on real photographs without ground truth that weights/self_training/command.sh and
# weights/photometric/command.sh share (docs/training.md): the dense workspaces of the real training scenes of 3+
# frames (scripts/self_training_labels.sh: COLMAP SfM on their poses, then the default patch_match_stereo; the
# data's depth is never read) and of the Middlebury temple ring; from the synthetic-only weights, half the steps on
# those views (320 px), half on rendered scenes (the phase-5 options), batch norm frozen, lr 1e-4, with the real
# validation (TUM, never trained on) after every epoch. Resumes OUTPUT_DIR/checkpoint.pmvs when it exists, else
# COMMITTED_DIR/checkpoint.pmvs (copied with its logs). The workspaces are made once (runs/self_training_labels,
# runs/temple). Usage: scripts/train_on_real_workspaces.sh OUTPUT_DIR COMMITTED_DIR [train options...]
set -euo pipefail
[[ $# -ge 2 ]] || { echo "Usage: $0 OUTPUT_DIR COMMITTED_DIR [train options...]" >&2; exit 2; }
OUTPUT=$1
COMMITTED=$2
shift 2
cd "$(dirname "$0")/.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
LABELS=runs/self_training_labels
[[ -f $LABELS/workspaces.txt ]] || BIN=$BIN bash scripts/self_training_labels.sh ../shared/data/real-training-pairs "$LABELS"
if [[ ! -f runs/temple/dense/stereo/fusion.cfg ]]; then
  rm -rf runs/temple
  build/pointmvsnet/research/commands/colmap_pointmvsnet_research import_middlebury \
    --input_path ../shared/data/middlebury-temple-sparse-ring --output_path runs/temple/scene
  bash scripts/sparse_from_known_poses.sh runs/temple/scene runs/temple/dense > runs/temple/sfm.log 2>&1
  QT_QPA_PLATFORM=offscreen $BIN patch_match_stereo --workspace_path runs/temple/dense > runs/temple/stereo.log 2>&1
fi
# WORKSPACES (comma-separated) replaces the list, e.g. runs/temple/dense alone.
WORKSPACES=${WORKSPACES:-"$(cat $LABELS/workspaces.txt),runs/temple/dense"}
mkdir -p "$OUTPUT"
if [[ ! -f $OUTPUT/checkpoint.pmvs && -f $COMMITTED/checkpoint.pmvs ]]; then
  cp "$COMMITTED/checkpoint.pmvs" "$COMMITTED/training_log.csv" "$COMMITTED/real_validation.csv" "$OUTPUT/"
fi
source scripts/recipe_last_phase.sh
exec $BIN train --output_path "$OUTPUT" \
  --Train.init_weights weights/point_mvsnet.weights \
  --Train.workspace_data_path "$WORKSPACES" --Train.workspace_fraction 0.5 --Train.workspace_max_image_size 320 \
  --Train.freeze_batch_norm 1 --Train.learning_rate 1e-4 --Train.coarse_only_epochs 0 \
  "${LAST_PHASE_OPTIONS[@]}" "$@"
