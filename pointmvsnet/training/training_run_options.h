// SPDX-License-Identifier: BSD-3-Clause
// The options of `colmap_pointmvsnet train` (training_run.h runs them): one field per --Train.* option, its Check()
// and the network they describe. No LibTorch types here.
#pragma once

#include "pointmvsnet/training/trainer.h"
#include "pointmvsnet/training/training_data.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mvs {

// The options of train, one field per --Train.* option (same defaults: the settings of the shipped run,
// docs/training.md); errors name the options as the command line spells them.
struct TrainingRunOptions {
  std::string output_path;  // folder of the checkpoint, the weights, the logs and the curve (required)
  int image_width = 192;
  int image_height = 128;
  int num_views = 3;
  int min_num_views = 0;   // > 0: views per sample drawn in [min_num_views, num_views]
  int min_ring_views = 0;  // > 0: cameras of an object ring drawn in [min_ring_views, 49]
  double max_far_stretch = TrainingDataOptions().max_far_stretch;    // > 1.25: far bound x a draw in [1.25, max]
  double min_near_stretch = TrainingDataOptions().min_near_stretch;  // < 0.75: near bound x a draw in [min, 0.75]
  bool ground_truth_seen_only = false;                               // the loss counts only pixels a source sees
  int num_depth_planes = 48;
  int drop_worst_sources = 0;  // NetworkConfig::drop_worst_sources
  // PointFlow iterations trained end to end, comma-separated; default: the paper's training schedule
  // (TrainingNetworkConfig).
  std::string flow_scales = "0.125,0.25";
  std::string flow_step_fractions = "0.75,0.375";
  int batch_size = 1;
  int steps_per_epoch = 200;
  int epochs = 40;
  int coarse_only_epochs = 3;
  double learning_rate = 5e-4;
  double learning_rate_decay = 0.9;
  int decay_every_epochs = 2;
  double weight_decay = 1e-3;
  double batch_norm_momentum = TrainerOptions().batch_norm_momentum;
  std::string normalization = "batch_norm";  // batch_norm | group_norm
  std::string coarse_cost = "variance";      // variance | group_correlation (NetworkConfig::coarse_cost)
  int correlation_groups = 8;
  uint64_t seed = 1;
  int samples_per_scene = 6;
  std::string texture_dirs;  // comma-separated photo folders; empty: the Debian packages' folders
  int progress_every = 10;
  int checkpoint_every_steps = 50;
  double checkpoint_every_minutes = 5.0;
  int validation_samples = 12;
  uint64_t validation_seed = 1;
  bool resume = true;        // continue from <output_path>/checkpoint.pmvs when it exists
  std::string init_weights;  // weights a fresh run starts from (ignored when resuming)
  // The init weights may be of another architecture: the tensors that fit are taken, the rest initialised.
  bool init_weights_matching_only = false;
  int max_steps = -1;  // steps of this run (-1: to the last epoch)
  int num_threads = 1;
  std::string device = "auto";  // TrainerOptions::device
  std::string curve_path;       // empty: <output_path>/training_curve.png
  // Real photographs with ground truth (real_scenes.h), comma-separated folders; empty: synthetic only.
  std::string real_data_path;
  double real_fraction = 0.5;     // share of the steps that train on a real sample
  int real_max_image_size = 320;  // longest side of the real samples
  int real_max_sources = 4;
  // Self-training on real photographs without ground truth: comma-separated COLMAP dense workspaces whose geometric
  // depth maps (the depths patch_match_stereo's filter confirmed) are the labels (workspace_samples.h); the loss
  // counts only the confirmed pixels. Drawn on workspace_fraction of the steps (before the real_fraction draw).
  std::string workspace_data_path;
  double workspace_fraction = 0.5;
  int workspace_max_image_size = 640;  // longest side the workspace samples are scaled down to
  int workspace_max_sources = 4;
  // "geometric": the geometric maps are the labels (self-training); "none": no label at all, the loss is the
  // photometric self-supervision of the sources warped into the reference (photometric_loss.h), and these samples
  // are not augmented (each view's own changes would break the brightness the loss compares).
  std::string workspace_labels = "geometric";
  double photometric_smoothness = 1e-3;  // weight of the edge-aware smoothness term of the photometric loss
  // Gradient steps normalise by the running statistics (batch norm in inference mode) and leave them as they are:
  // at batch 1 a training-mode step normalises by one image, and a run that mixes domains would mix statistics.
  bool freeze_batch_norm = false;
  bool augment = true;  // per-view photometric augmentation of every training sample
  // Each step only moves the batch-norm running statistics (Trainer::UpdateStatistics: from init_weights, the mean
  // over the run's steps): no gradient, no parameter changed. With real_fraction 1 it adapts the statistics
  // inference uses to real photographs.
  bool statistics_only = false;
  // Real multi-view validation (TUM scenes of 3+ frames; never trained on), scored after every epoch.
  std::string real_validation_path;
  int real_validation_views = 16;
  int real_validation_max_image_size = 640;
  // The sources of each real validation view registered to its images first (RegisterSourcePoses).
  bool real_validation_register_poses = true;

  void Check() const;  // throws std::invalid_argument "train: <option> ..."
  // The schedule's lists as numbers; each throws naming its option on a bad item.
  std::vector<double> FlowScales() const;
  std::vector<double> FlowStepFractions() const;
  // The trained network: TrainingNetworkConfig with the planes, sources left out, schedule and normalisation.
  NetworkConfig Network() const;
};

// The lines of the weights' info file that say what the run trained on (data, labels, augmentation).
std::string TrainingDataDescription(const TrainingRunOptions& options, const TrainingDataOptions& data);

}  // namespace mvs
