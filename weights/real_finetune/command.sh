#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The fine-tuning run on real photographs (resumes from weights/real_finetune/checkpoint.pmvs when it exists).
cd "$(dirname "$0")/../.."
exec nice -n 5 build/colmap_plugin/commands/colmap_pointmvsnet train --output_path weights/real_finetune \
  --Train.init_weights weights/point_mvsnet.weights --Train.flow_scales 0.125,0.25,0.5 \
  --Train.flow_step_fractions 1,0.75,0.15 --Train.num_views 5 --Train.min_num_views 3 --Train.min_ring_views 16 \
  --Train.max_far_stretch 3 --Train.min_near_stretch 0.6 --Train.ground_truth_seen_only 1 \
  --Train.drop_worst_sources 1 --Train.image_width 320 --Train.image_height 256 --Train.coarse_only_epochs 0 \
  --Train.learning_rate 1e-4 --Train.real_data_path ../shared/data/real-training-pairs --Train.real_fraction 0.6 \
  --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16 \
  --Train.validation_samples 8 --Train.steps_per_epoch 150 --Train.epochs 40 --Train.num_threads 2 --Train.batch_norm_momentum 0.01
