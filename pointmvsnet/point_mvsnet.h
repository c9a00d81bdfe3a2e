// SPDX-License-Identifier: BSD-3-Clause
// The whole Point-MVSNet model: two feature networks, the coarse stage and the PointFlow iterations
// (LibTorch side; the rest of the project uses depth_estimator.h).
#pragma once

#include "pointmvsnet/network/coarse_depth.h"
#include "pointmvsnet/network/feature_net.h"
#include "pointmvsnet/network/point_flow.h"
#include "pointmvsnet/network_config.h"

#include <torch/torch.h>

#include <functional>
#include <string>
#include <vector>

namespace mvs {

// Makes glibc keep freed memory for reuse instead of returning (and re-faulting) every large tensor;
// called by DepthEstimator and Trainer. Affects the whole process.
void KeepFreedMemory();

struct ModelInput {
  std::vector<torch::Tensor> images;   // [view] (B, 3, H, W) normalised, H and W multiples of 64; [0] = reference
  std::vector<CameraBatch> cameras;    // [view]
  torch::Tensor depth_min, depth_max;  // (B) float64
};

// Which pixels the flow iterations refine (paper: foveated depth inference).
struct Foveation {
  enum class Mode { kNone, kMask, kAuto } mode = Mode::kNone;
  torch::Tensor mask;                 // kMask: (B, 1, H, W) bool at the network input resolution
  double confidence_threshold = 0.5;  // kAuto: refine where the coarse confidence is below this
  double gradient_threshold = 1.0;    // kAuto: ... or the coarse depth changes by more intervals to a neighbour
  int dilation = 1;                   // kAuto: grow the region by this many coarse pixels
  int tile_size = 32;                 // refinement tiles (pixels) without region pixels are skipped
};

// Nearest upsampling of a (B, C, h0, w0) map to (h, w) by integer factors (pixel i -> i / factor); a grid
// rounded up (the decimated coarse stage's) covers a little more than (h, w), which is cropped off.
torch::Tensor UpsampleNearest(const torch::Tensor& map, int64_t h, int64_t w);

struct RunSettings {
  int num_flow_iterations = -1;  // -1: all iterations of the configuration
  int64_t chunk_points = kDefaultFlowChunkPoints;
  bool fused_kernels = true;  // DepthEstimatorOptions::fused_kernels
  bool bfloat16 = false;      // DepthEstimatorOptions::bfloat16, resolved for this CPU
  // Power of 2: the coarse stage sees the images decimated by this factor (its grid is then 1/(8 f) of the
  // input), so on large images its cost volume keeps the field of view per cell that training gave it; the
  // flow iterations still sample the full-resolution feature pyramid.
  int coarse_downscale = 1;
  // Only the two feature networks run (every view); the output has no stages. What a statistics pass of the feature
  // networks alone needs, at a fraction of the whole network's cost.
  bool features_only = false;
  Foveation foveation;
  // Called with (stage name, true) before and (stage name, false) after each stage; stages are
  // "features", "cost_volume", "volume_cnn", "flow_1", "flow_2", ...
  std::function<void(const std::string&, bool)> stage_observer;
};

struct StageOutput {
  std::string name;
  double scale = 0;
  torch::Tensor depth, confidence, step;  // (B, 1, h, w); step: the depth step of this stage
  double seconds = 0;
  int64_t macs = 0;
  int64_t points_processed = 0, points_refined = 0, points_full = 0;  // flow stages
};

struct ModelOutput {
  StageOutput coarse;
  std::vector<StageOutput> flows;
  std::vector<StageOutput> timings;  // features, cost_volume, volume_cnn, flow_1, ... (times and MACs only)
  const StageOutput& final_stage() const { return flows.empty() ? coarse : flows.back(); }
};

class PointMVSNetImpl : public torch::nn::Module {
 public:
  explicit PointMVSNetImpl(const NetworkConfig& config);
  ModelOutput forward(const ModelInput& input, const RunSettings& settings);

  const NetworkConfig& config() const { return config_; }
  // Schedule fields (planes, iterations, m, k, ...) may change after construction; architecture may not.
  void SetSchedule(const NetworkConfig& config);
  // Random initialisation as the authors do it, from `seed`.
  void Initialize(uint64_t seed);

 private:
  ModelOutput ForwardNormalized(const ModelInput& input, const RunSettings& settings);

  NetworkConfig config_;
  FeatureNet coarse_features_{nullptr}, flow_features_{nullptr};
  VolumeUNet volume_unet_{nullptr};
  PointFlow point_flow_{nullptr};
};
TORCH_MODULE(PointMVSNet);

}  // namespace mvs
