// SPDX-License-Identifier: BSD-3-Clause
// Training of Point-MVSNet (spec section 4): L1 per stage divided by its step, RMSprop, learning-rate
// decay, a coarse-only phase, checkpoints that resume (weights + optimiser state). No LibTorch types here.
#pragma once

#include "pointmvsnet/depth_estimator.h"
#include "pointmvsnet/network_config.h"

#include <opencv2/core.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace mvs {

struct TrainingSample {
  InputView reference;
  std::vector<InputView> sources;
  double depth_min = 0, depth_max = 0;
  // CV_32F ground truth at the reference image size, <= 0 where unknown; empty: an unlabelled sample, which only
  // Trainer::UpdateStatistics takes (its losses are then not computed).
  cv::Mat depth;
  // Ground truth of each source (same convention), where the generator has it: the evaluator uses it to tell
  // the pixels a source sees from those no stereo method can measure. Training does not read it.
  std::vector<cv::Mat> source_depths;
};

struct TrainerOptions {
  NetworkConfig network = TrainingNetworkConfig();
  double learning_rate = 5e-4;
  double rmsprop_alpha = 0.9;
  double weight_decay = 1e-3;  // not applied to normalisation parameters
  double learning_rate_decay = 0.9;
  int decay_every_epochs = 2;
  int coarse_only_epochs = 4;  // epochs [0, coarse_only_epochs) train the coarse stage alone
  int max_image_size = -1;
  // Weight of each step's statistics in the batch-norm running statistics that inference uses (LibTorch: 0.1).
  // With one sample a step, 0.1 makes them the last ten samples'; when the samples alternate between rendered
  // and real images that is a different mixture at every export, so fine-tuning runs use less.
  double batch_norm_momentum = 0.1;
  // Step() runs every batch-norm layer in inference mode: normalised by the running statistics, which stay as they
  // are (the affine parameters still learn). UpdateStatistics is not affected.
  bool freeze_batch_norm = false;
  // The statistics pass (UpdateStatistics) as inference runs it: PointFlow in tiles of this many points (0: the whole
  // map as one tile, as the gradient steps need) and the coarse stage on images decimated by powers of 2 to at most
  // this side (0: the full image; DepthEstimatorOptions::coarse_max_image_size). A tile is one batch-norm update.
  int64_t statistics_chunk_points = 0;
  int statistics_coarse_max_image_size = 0;
  // The modules whose statistics UpdateStatistics moves, by name prefix ("coarse_feature", "flow_feature",
  // "volume_unet", "point_flow"); empty: every batch-norm layer. The others keep theirs bit for bit. With the feature
  // networks alone the pass runs only them (no losses then).
  std::vector<std::string> statistics_modules;
  // The loss of an unlabelled sample (empty depth) in Step and Evaluate: "none" refuses such samples;
  // "photometric" is the self-supervised loss of photometric_loss.h at every stage (the sources warped into the
  // reference through the stage's depth; SSIM + L1 of the best source, and an edge-aware smoothness term).
  std::string unlabelled_loss = "none";
  double photometric_ssim_weight = 0.85;
  double photometric_smoothness_weight = 1e-3;
  uint64_t seed = 0;
  int num_threads = 0;  // 0: hardware concurrency
  // auto: LibTorch's CUDA device when it has one, else the CPU; cuda: an error without one. Checkpoints and
  // weights files are written from CPU copies, so they do not depend on where the run was.
  std::string device = "auto";

  void Check() const;  // throws std::invalid_argument
};

// The self-supervision's verdict on one labelled view: the photometric term of photometric_loss.h at the last
// stage for the network's depth, and for the same map with the ground truth in its place wherever it has one.
// A loss that can teach real photographs scores the truth lower.
struct PhotometricCheck {
  double at_prediction = 0;
  double at_truth = 0;
  double truth_fraction = 0;  // of the last stage's pixels with a ground-truth depth
};

struct TrainingLosses {
  double total = 0;            // mean over the stage terms
  std::vector<double> stages;  // coarse, flow_1, ... (each L1 / step)
};

class Trainer {
 public:
  explicit Trainer(const TrainerOptions& options);  // random initialisation from options.seed
  ~Trainer();

  void LoadWeights(const std::string& path);  // start from a weights file (architecture must match)
  // Of another architecture too: takes the tensors that fit by name and shape and returns what was left out
  // (those layers keep their initialisation).
  std::vector<std::string> LoadMatchingWeights(const std::string& path);
  // `metadata` is written beside the step and epoch (the format's key=value lines).
  void SaveWeights(const std::string& path, const std::map<std::string, std::string>& metadata = {}) const;
  void SaveCheckpoint(const std::string& path) const;  // weights + optimiser state + epoch and step
  void LoadCheckpoint(const std::string& path);

  void SetEpoch(int epoch);  // sets the learning rate and the coarse-only phase
  int epoch() const;
  int64_t step() const;
  std::string device() const;  // "cpu" or "cuda": where the model and its batches live
  double learning_rate() const;

  // One optimisation step on a batch (samples of one image size); returns the losses before the step.
  TrainingLosses Step(const std::vector<TrainingSample>& batch);
  // A forward pass of the whole schedule in training mode, without gradients: only the batch-norm running
  // statistics move, and no parameter or optimiser state changes. From a trainer at step 0 (a weights file
  // loaded) they become the mean over every step's batches, a resumed checkpoint included; batch_norm_momentum is
  // not used. It adapts the statistics that inference uses to other images (docs/training.md). Returns the losses
  // (no stages when the samples are unlabelled: all of a batch must be labelled, or none).
  // `coarse_downscale` > 0 sets the coarse stage's decimation (a crop of a large image keeps the full image's);
  // 0 computes it from the reference's size and statistics_coarse_max_image_size.
  TrainingLosses UpdateStatistics(const std::vector<TrainingSample>& batch, int coarse_downscale = 0);
  // Losses with inference-mode normalisation and no update.
  TrainingLosses Evaluate(const std::vector<TrainingSample>& batch) const;
  // PhotometricCheck of a labelled sample, with inference-mode normalisation and no update.
  PhotometricCheck CheckPhotometricLoss(const TrainingSample& sample) const;

  struct Impl;

 private:
  std::unique_ptr<Impl> impl_;
};

}  // namespace mvs
