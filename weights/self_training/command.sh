#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# Self-training on real photographs without ground truth (docs/training.md, "Self-training on confirmed depths"):
# 1. labels: the product's default patch_match_stereo on the real training scenes of 3+ frames and on the Middlebury
#    temple ring; their geometric maps (the depths most sources confirm) are the labels, the data's depth is never read;
# 2. training from the synthetic-only weights, half the steps on those views (320 px), half on rendered scenes (the
#    phase-5 options), batch norm frozen, lr 1e-4, with the real validation (TUM, never trained on) after every epoch.
# Resumes runs/self_training/checkpoint.pmvs when it exists, else the committed weights/self_training/checkpoint.pmvs
# (copied there with its logs). Labels are made once (runs/self_training_labels, runs/temple).
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
LABELS=runs/self_training_labels
[[ -f $LABELS/workspaces.txt ]] || BIN=$BIN bash scripts/self_training_labels.sh ../shared/data/real-training-pairs "$LABELS"
if [[ ! -f runs/temple/dense/stereo/fusion.cfg ]]; then
  rm -rf runs/temple
  bash scripts/middlebury_to_scene.sh ../shared/data/middlebury-temple-sparse-ring runs/temple/scene
  bash scripts/sparse_from_known_poses.sh runs/temple/scene runs/temple/dense > runs/temple/sfm.log 2>&1
  QT_QPA_PLATFORM=offscreen $BIN patch_match_stereo --workspace_path runs/temple/dense > runs/temple/stereo.log 2>&1
fi
WORKSPACES="$(cat $LABELS/workspaces.txt),runs/temple/dense"
mkdir -p runs/self_training
# A fresh machine resumes the committed checkpoint, with its logs.
if [[ ! -f runs/self_training/checkpoint.pmvs && -f weights/self_training/checkpoint.pmvs ]]; then
  cp weights/self_training/checkpoint.pmvs weights/self_training/training_log.csv \
     weights/self_training/real_validation.csv runs/self_training/
fi
exec $BIN train --output_path runs/self_training \
  --Train.init_weights weights/point_mvsnet.weights \
  --Train.workspace_data_path "$WORKSPACES" --Train.workspace_fraction 0.5 --Train.workspace_max_image_size 320 \
  --Train.freeze_batch_norm 1 --Train.learning_rate 1e-4 --Train.coarse_only_epochs 0 \
  --Train.flow_scales 0.125,0.25,0.5 --Train.flow_step_fractions 1,0.75,0.15 \
  --Train.num_views 5 --Train.min_num_views 3 --Train.min_ring_views 16 \
  --Train.image_width 320 --Train.image_height 256 --Train.max_far_stretch 3 --Train.min_near_stretch 0.6 \
  --Train.ground_truth_seen_only 1 --Train.drop_worst_sources 1 \
  --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16 \
  --Train.validation_samples 8 --Train.steps_per_epoch 100 --Train.epochs 30 --Train.num_threads 2 \
  --Train.progress_every 10
