#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The coarse cost as group-wise correlation (docs/training.md, "A cost that does not learn the renderer"): the
# shipped network's tensors where they fit, the two first layers of the volume U-Net initialised, trained on
# rendered scenes only with the shipped recipe's last phase (docs/training.md), the coarse stage alone for 10
# epochs of 100 steps, then end to end; the real validation (16 TUM views) after every epoch.
# Resumes runs/group_correlation/checkpoint.pmvs, else the committed checkpoint here.
set -euo pipefail
cd "$(dirname "$0")/../.."
BIN=${BIN:-build/colmap_plugin/commands/colmap_pointmvsnet}
OUTPUT=runs/group_correlation
mkdir -p "$OUTPUT"
if [[ ! -f $OUTPUT/checkpoint.pmvs && -f weights/group_correlation/checkpoint.pmvs ]]; then
  cp weights/group_correlation/{checkpoint.pmvs,training_log.csv,real_validation.csv} "$OUTPUT/"
fi
exec $BIN train --output_path "$OUTPUT" \
  --Train.init_weights weights/point_mvsnet.weights --Train.init_weights_matching_only 1 \
  --Train.coarse_cost group_correlation --Train.correlation_groups 8 \
  --Train.learning_rate 5e-4 --Train.coarse_only_epochs 10 \
  --Train.flow_scales 0.125,0.25,0.5 --Train.flow_step_fractions 1,0.75,0.15 \
  --Train.num_views 5 --Train.min_num_views 3 --Train.min_ring_views 16 \
  --Train.image_width 320 --Train.image_height 256 --Train.max_far_stretch 3 --Train.min_near_stretch 0.6 \
  --Train.ground_truth_seen_only 1 --Train.drop_worst_sources 1 \
  --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16 \
  --Train.validation_samples 8 --Train.steps_per_epoch 100 --Train.epochs 30 --Train.num_threads 2 \
  --Train.progress_every 10 "$@"
