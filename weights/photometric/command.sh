#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Photometric self-supervision on real photographs, no label of any kind (docs/training.md, "Photometric
# self-supervision"): the views of the self-training workspaces (COLMAP SfM of the real training scenes of 3+
# frames; their depth maps are not read) and of the Middlebury temple ring, each source warped into the reference
# through the predicted depth; SSIM + L1 of the best source per pixel and an edge-aware smoothness term.
# From the synthetic-only weights, half the steps on those views (320 px, not augmented), half on rendered scenes
# (supervised, the phase-5 options), batch norm frozen, lr 1e-4, the real validation (TUM, never trained on) after
# every epoch. Resumes runs/photometric/checkpoint.pmvs when it exists, else the committed checkpoint here.
# The workspaces come from weights/self_training/command.sh (run it first, or BIN=... scripts/self_training_labels.sh).
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
LABELS=runs/self_training_labels
[[ -f $LABELS/workspaces.txt ]] || BIN=$BIN bash scripts/self_training_labels.sh ../shared/data/real-training-pairs "$LABELS"
if [[ ! -f runs/temple/dense/stereo/patch-match.cfg ]]; then
  rm -rf runs/temple
  bash scripts/middlebury_to_scene.sh ../shared/data/middlebury-temple-sparse-ring runs/temple/scene
  bash scripts/sparse_from_known_poses.sh runs/temple/scene runs/temple/dense > runs/temple/sfm.log 2>&1
fi
WORKSPACES="$(cat $LABELS/workspaces.txt),runs/temple/dense"
mkdir -p runs/photometric
if [[ ! -f runs/photometric/checkpoint.pmvs && -f weights/photometric/checkpoint.pmvs ]]; then
  cp weights/photometric/checkpoint.pmvs weights/photometric/training_log.csv \
     weights/photometric/real_validation.csv runs/photometric/
fi
exec $BIN train --output_path runs/photometric \
  --Train.init_weights weights/point_mvsnet.weights \
  --Train.workspace_data_path "$WORKSPACES" --Train.workspace_labels none --Train.workspace_fraction 0.5 \
  --Train.workspace_max_image_size 320 --Train.photometric_smoothness 1e-3 \
  --Train.freeze_batch_norm 1 --Train.learning_rate 1e-4 --Train.coarse_only_epochs 0 \
  --Train.flow_scales 0.125,0.25,0.5 --Train.flow_step_fractions 1,0.75,0.15 \
  --Train.num_views 5 --Train.min_num_views 3 --Train.min_ring_views 16 \
  --Train.image_width 320 --Train.image_height 256 --Train.max_far_stretch 3 --Train.min_near_stretch 0.6 \
  --Train.ground_truth_seen_only 1 --Train.drop_worst_sources 1 \
  --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16 \
  --Train.validation_samples 8 --Train.steps_per_epoch 100 --Train.epochs 30 --Train.num_threads 2 \
  --Train.progress_every 10
