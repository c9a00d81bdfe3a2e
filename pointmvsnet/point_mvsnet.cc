// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/point_mvsnet.h"

#include <malloc.h>

#include <chrono>
#include <limits>
#include <stdexcept>

namespace mvs {

torch::Tensor UpsampleNearest(const torch::Tensor& map, int64_t h, int64_t w) {
  if (map.size(2) == h && map.size(3) == w) return map;
  // Integer factors: repeat_interleave is exact nearest neighbour with pixel i -> i / factor. A coarse grid
  // rounded up (decimated coarse stage) covers a little more than the target, which is cropped off.
  const int64_t fy = (h + map.size(2) - 1) / map.size(2), fx = (w + map.size(3) - 1) / map.size(3);
  using torch::indexing::Slice;
  return map.repeat_interleave(fy, 2).repeat_interleave(fx, 3).index({Slice(), Slice(), Slice(0, h), Slice(0, w)});
}

// Large tensors are allocated and freed many times per view. glibc would hand each one back to the kernel
// and fault it in again on the next allocation (measured 10x slower element-wise ops on a VM); keeping freed
// memory in the heap makes re-allocation free. The process keeps its peak, which the chunking bounds.
void KeepFreedMemory() {
  mallopt(M_MMAP_MAX, 0);
  mallopt(M_TRIM_THRESHOLD, std::numeric_limits<int>::max());
}

namespace {

namespace F = torch::nn::functional;

// Times a stage, counts its MACs and tells the observer.
class StageClock {
 public:
  StageClock(const std::string& name, const RunSettings& settings, std::vector<StageOutput>* timings)
      : name_(name), settings_(settings), timings_(timings) {
    if (settings_.stage_observer) settings_.stage_observer(name_, true);
    MacCounter::Reset();
    start_ = std::chrono::steady_clock::now();
  }
  void Stop() {
    StageOutput stage;
    stage.name = name_;
    stage.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    stage.macs = MacCounter::Value();
    timings_->push_back(stage);
    if (settings_.stage_observer) settings_.stage_observer(name_, false);
  }

 private:
  std::string name_;
  const RunSettings& settings_;
  std::vector<StageOutput>* timings_;
  std::chrono::steady_clock::time_point start_;
};

// Region to refine at the coarse resolution from low confidence or sharp depth changes.
torch::Tensor AutomaticRegion(const torch::Tensor& depth, const torch::Tensor& confidence,
                              const torch::Tensor& interval, const Foveation& foveation) {
  torch::Tensor region = confidence < foveation.confidence_threshold;
  const torch::Tensor padded = F::pad(depth, F::PadFuncOptions({1, 1, 1, 1}).mode(torch::kReplicate));
  const int64_t h = depth.size(2), w = depth.size(3);
  using torch::indexing::Slice;
  const torch::Tensor dx = (padded.index({Slice(), Slice(), Slice(1, h + 1), Slice(2, w + 2)}) - depth)
                               .abs()
                               .maximum((padded.index({Slice(), Slice(), Slice(1, h + 1), Slice(0, w)}) - depth).abs());
  const torch::Tensor dy = (padded.index({Slice(), Slice(), Slice(2, h + 2), Slice(1, w + 1)}) - depth)
                               .abs()
                               .maximum((padded.index({Slice(), Slice(), Slice(0, h), Slice(1, w + 1)}) - depth).abs());
  region = region.logical_or(dx.maximum(dy) > foveation.gradient_threshold * interval);
  if (foveation.dilation > 0) {
    const int size = 2 * foveation.dilation + 1;
    region = F::max_pool2d(region.to(torch::kFloat32),
                           F::MaxPool2dFuncOptions(size).stride(1).padding(foveation.dilation)) > 0.5;
  }
  return region;
}

// The coarse stage's input: decimation by 2 consistent with the pixel convention (pixel i of the result is
// input pixel 2 i, as after a stride-2 convolution: a 3x3 box centred on every second pixel, edges averaged
// over the pixels inside), repeated, then zero padding to the multiple of 64 the feature net and the volume
// U-Net need. Padding only this small image keeps the full image, which the iterations refine, unpadded.
torch::Tensor CoarseInput(torch::Tensor image, int factor) {
  if (factor == 1) return image;
  for (; factor > 1; factor /= 2)
    image = F::avg_pool2d(image, F::AvgPool2dFuncOptions(3).stride(2).padding(1).count_include_pad(false));
  const int64_t h = image.size(2), w = image.size(3);
  return torch::constant_pad_nd(image, {0, (w + 63) / 64 * 64 - w, 0, (h + 63) / 64 * 64 - h}, 0.0);
}

}  // namespace

PointMVSNetImpl::PointMVSNetImpl(const NetworkConfig& config) : config_(config) {
  config_.Check();
  coarse_features_ = register_module("coarse_feature", FeatureNet(config.normalization));
  flow_features_ = register_module("flow_feature", FeatureNet(config.normalization));
  volume_unet_ = register_module("volume_unet", VolumeUNet(config.CoarseCostChannels(), config.normalization));
  point_flow_ = register_module("point_flow", PointFlow(16 + 32 + 64, config.coordinate_tiling, config.normalization));
}

void PointMVSNetImpl::SetSchedule(const NetworkConfig& config) {
  config.Check();
  if (!config.SameArchitecture(config_))
    throw std::invalid_argument(
        "PointMVSNet: the architecture (normalization, coordinate_tiling, coarse cost) cannot change");
  config_ = config;
}

void PointMVSNetImpl::Initialize(uint64_t seed) {
  torch::manual_seed(seed);
  InitializeWeights(*this);
}

ModelOutput PointMVSNetImpl::forward(const ModelInput& raw_input, const RunSettings& settings) {
  // Work in units of each view's depth_max (float64 division): the float32 network then sees the same
  // numbers whatever the scale of the scene, so scaled scenes give scaled depth to rounding.
  ModelInput input = raw_input;
  const torch::Tensor unit = raw_input.depth_max;  // (B) float64
  for (CameraBatch& camera : input.cameras) camera.t = camera.t / unit.view({-1, 1});
  input.depth_min = raw_input.depth_min / unit;
  input.depth_max = raw_input.depth_max / unit;
  const torch::Tensor unit_map = unit.to(torch::kFloat32).view({-1, 1, 1, 1});
  ModelOutput output = ForwardNormalized(input, settings);
  if (settings.features_only) return output;
  for (StageOutput* stage : {&output.coarse}) {
    stage->depth = stage->depth * unit_map;
    stage->step = stage->step * unit_map;
  }
  for (StageOutput& stage : output.flows) {
    stage.depth = stage.depth * unit_map;
    stage.step = stage.step * unit_map;
  }
  return output;
}

ModelOutput PointMVSNetImpl::ForwardNormalized(const ModelInput& input, const RunSettings& settings) {
  if (input.images.size() < 2 || input.images.size() != input.cameras.size())
    throw std::invalid_argument("PointMVSNet: need a reference and at least one source view, each with a camera");
  const int downscale = settings.coarse_downscale;
  if (downscale < 1 || (downscale & (downscale - 1)) != 0)
    throw std::invalid_argument("PointMVSNet: coarse_downscale must be a power of 2, got " + std::to_string(downscale));
  for (const torch::Tensor& image : input.images)
    if (image.size(2) % 64 != 0 || image.size(3) % 64 != 0)
      throw std::invalid_argument("PointMVSNet: image sizes must be multiples of 64 (pad them)");
  const double coarse_scale = 0.125 / downscale;
  ModelOutput output;
  const int num_views = static_cast<int>(input.images.size());

  StageClock features_clock("features", settings, &output.timings);
  std::vector<torch::Tensor> coarse_features;
  FlowContext context;
  context.cameras = input.cameras;
  context.depth_min = input.depth_min;
  context.depth_max = input.depth_max;
  const int iterations = settings.num_flow_iterations < 0
                             ? config_.num_flow_iterations()
                             : std::min(settings.num_flow_iterations, config_.num_flow_iterations());
  for (int v = 0; v < num_views; ++v) {
    coarse_features.push_back(coarse_features_->forward(CoarseInput(input.images[v], downscale))[2]);
    if (iterations > 0) context.pyramids.push_back(flow_features_->forward(input.images[v]));
  }
  features_clock.Stop();
  if (settings.features_only) return output;

  StageClock volume_clock("cost_volume", settings, &output.timings);
  const torch::Tensor planes =
      DepthPlanes(input.depth_min, input.depth_max, config_.num_depth_planes, config_.depth_spacing);
  torch::Tensor volume = config_.coarse_cost == CoarseCost::kGroupCorrelation
                             ? WarpedCorrelationVolume(coarse_features, input.cameras, planes, coarse_scale,
                                                       config_.correlation_groups, config_.drop_worst_sources)
                             : WarpedVarianceVolume(coarse_features, input.cameras, planes, coarse_scale,
                                                    config_.visibility_aware_variance, config_.drop_worst_sources,
                                                    /*plane_chunk=*/8, settings.fused_kernels);
  coarse_features.clear();
  volume_clock.Stop();

  StageClock cnn_clock("volume_cnn", settings, &output.timings);
  const torch::Tensor cost = volume_unet_->forward(volume);
  volume = torch::Tensor();
  CoarseDepth coarse = RegressDepth(cost, planes, input.depth_min, input.depth_max, config_.depth_spacing);
  if (downscale > 1) {  // drop the cells of the coarse input's own padding
    const int64_t h = (input.images[0].size(2) + 8 * downscale - 1) / (8 * downscale);
    const int64_t w = (input.images[0].size(3) + 8 * downscale - 1) / (8 * downscale);
    using torch::indexing::Slice;
    for (torch::Tensor* map : {&coarse.depth, &coarse.confidence, &coarse.interval})
      *map = map->index({Slice(), Slice(), Slice(0, h), Slice(0, w)});
  }
  cnn_clock.Stop();
  output.coarse.name = "coarse";
  output.coarse.scale = coarse_scale;
  output.coarse.depth = coarse.depth;
  output.coarse.confidence = coarse.confidence;
  output.coarse.step = coarse.interval;

  torch::Tensor coarse_region;
  if (settings.foveation.mode == Foveation::Mode::kAuto)
    coarse_region = AutomaticRegion(coarse.depth, coarse.confidence, coarse.interval, settings.foveation);

  torch::Tensor depth = coarse.depth, confidence = coarse.confidence;
  const int64_t H = input.images[0].size(2), W = input.images[0].size(3);
  for (int j = 0; j < iterations; ++j) {
    const std::string name = "flow_" + std::to_string(j + 1);
    StageClock flow_clock(name, settings, &output.timings);
    FlowSettings flow;
    flow.scale = config_.flow_scales[j];
    flow.step_fraction = config_.flow_step_fractions[j];
    flow.hypotheses_half = config_.hypotheses_half;
    flow.num_neighbors = config_.num_neighbors;
    flow.knn_window = config_.knn_window;
    flow.coordinate_tiling = config_.coordinate_tiling;
    flow.visibility_aware = config_.visibility_aware_variance;
    flow.drop_worst_sources = config_.drop_worst_sources;
    flow.chunk_points = settings.chunk_points;
    flow.fused_kernels = settings.fused_kernels;
    flow.bfloat16 = settings.bfloat16;
    flow.roi_tile_size = settings.foveation.tile_size;
    const int64_t h = static_cast<int64_t>(std::llround(H * flow.scale));
    const int64_t w = static_cast<int64_t>(std::llround(W * flow.scale));
    depth = UpsampleNearest(depth, h, w);
    confidence = UpsampleNearest(confidence, h, w);
    const torch::Tensor interval = UpsampleNearest(coarse.interval, h, w);
    if (settings.foveation.mode == Foveation::Mode::kMask) {
      const int64_t factor = static_cast<int64_t>(std::llround(1.0 / flow.scale));
      flow.roi = settings.foveation.mask.index({torch::indexing::Slice(), torch::indexing::Slice(),
                                                torch::indexing::Slice(0, torch::indexing::None, factor),
                                                torch::indexing::Slice(0, torch::indexing::None, factor)});
    } else if (settings.foveation.mode == Foveation::Mode::kAuto) {
      flow.roi = UpsampleNearest(coarse_region, h, w);
    }
    const FlowResult refined = point_flow_->forward(context, depth, interval, flow);
    depth = refined.depth;
    // Pixels left out of the region keep the confidence they had.
    confidence = flow.roi.defined() ? torch::where(flow.roi, refined.confidence, confidence) : refined.confidence;
    flow_clock.Stop();
    StageOutput stage = output.timings.back();
    stage.scale = flow.scale;
    stage.depth = depth;
    stage.confidence = confidence;
    stage.step = refined.step;
    stage.points_processed = refined.points_processed;
    stage.points_refined = refined.points_refined;
    stage.points_full = refined.points_full;
    output.timings.back().points_processed = refined.points_processed;
    output.timings.back().points_refined = refined.points_refined;
    output.timings.back().points_full = refined.points_full;
    output.flows.push_back(stage);
  }
  return output;
}

}  // namespace mvs
