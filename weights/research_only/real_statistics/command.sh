#!/usr/bin/env bash
# SPDX-License-Identifier: BSD-3-Clause
# The batch-norm statistics pass that made weights/research_only/point_mvsnet.weights from
# weights/point_mvsnet.weights (docs/training.md, "Batch-norm statistics of real photographs"):
# 275 forward passes over the real training pairs at 640 px with inference's schedule; no parameter changes.
# 0.48 h on the 2-core machine; the same pass with 120 steps held 21 GB resident. The run's folder is runs/real_statistics.
cd "$(dirname "$0")/../../.."
exec build/colmap_plugin/commands/colmap_pointmvsnet train --output_path runs/real_statistics \
  --Train.init_weights weights/point_mvsnet.weights --Train.statistics_only 1 \
  --Train.flow_scales 0.125,0.25,0.5 --Train.flow_step_fractions 1,0.75,0.15 --Train.num_views 5 \
  --Train.num_depth_planes 96 --Train.drop_worst_sources 1 --Train.coarse_only_epochs 0 \
  --Train.real_data_path ../shared/data/real-training-pairs --Train.real_fraction 1 --Train.real_max_image_size 640 \
  --Train.augment 0 --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16 \
  --Train.validation_samples 0 --Train.steps_per_epoch 275 --Train.epochs 1 --Train.num_threads 2 --Train.progress_every 25
