# SPDX-License-Identifier: BSD-3-Clause
# Sourced, not run: the train options of the shipped weights' last phase (docs/training.md, "The recipe") with the
# real validation and epochs of 100 steps, which the fine-tuning runs on top of the shipped weights share.
LAST_PHASE_OPTIONS=(
  --Train.flow_scales 0.125,0.25,0.5 --Train.flow_step_fractions 1,0.75,0.15
  --Train.num_views 5 --Train.min_num_views 3 --Train.min_ring_views 16
  --Train.image_width 320 --Train.image_height 256 --Train.max_far_stretch 3 --Train.min_near_stretch 0.6
  --Train.ground_truth_seen_only 1 --Train.drop_worst_sources 1
  --Train.real_validation_path ../shared/data/tum-rgbd-pairs --Train.real_validation_views 16
  --Train.validation_samples 8 --Train.steps_per_epoch 100 --Train.epochs 30 --Train.num_threads 2
  --Train.progress_every 10
)
