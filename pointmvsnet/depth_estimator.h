// SPDX-License-Identifier: BSD-3-Clause
// The interface the rest of the project calls: views in, depth and confidence maps out. No LibTorch types
// cross this header.
//
// Depth maps follow colmap_plugin/formats/camera.h: depth is the camera z of the reference view, and a map
// smaller than the image has the reference camera scaled to its size.
#pragma once

#include "pointmvsnet/image_size.h"
#include "pointmvsnet/input_view.h"
#include "pointmvsnet/network_config.h"

#include <Eigen/Core>
#include <opencv2/core.hpp>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace mvs {

enum class FoveationMode {
  kNone,  // refine every pixel
  kAuto,  // refine where the coarse confidence is low or the coarse depth changes sharply
};

// The commands' default for DepthEstimatorOptions::coarse_max_image_size (patch_match_stereo, evaluate_network,
// benchmark_network): chosen on validation views, docs/training.md, "Resolution and the coarse stage".
constexpr int kDefaultCoarseMaxImageSize = 640;

struct DepthEstimatorOptions {
  NetworkConfig network;
  // Longest image side fed to the network (images are scaled down, never up); <= 0: keep the size.
  // Sides are rounded to multiples of 8 (intrinsics scaled exactly) and padded to multiples of 64.
  int max_image_size = -1;
  // Each view (and its sources) fed at this resolution below max_image_size's, from the reference's size: the
  // estimate is then smaller than the maps (patch_match_stereo upsamples it).
  WorkingResolution working;
  // Longest image side the coarse stage sees; larger images are decimated for it by powers of 2 (the flow
  // iterations still refine at 1/8, 1/4, 1/2 of the full size). The coarse cost volume then covers the field
  // of view per cell it was trained with, which on large images decides its accuracy (docs/training.md,
  // "Resolution"). <= 0: the coarse stage sees the full image (the authors' network).
  int coarse_max_image_size = 0;
  // NetworkConfig::drop_worst_sources, which the weights are trained with and are best used with (left out at
  // inference only, it costs accuracy): -1 takes the weights file's value, >= 0 overrides it.
  int drop_worst_sources = -1;
  // Points (hypotheses x pixels) per PointFlow tile: bounds memory as the image grows.
  int64_t chunk_points = kDefaultFlowChunkPoints;
  int num_threads = 0;  // 0: std::thread::hardware_concurrency()
  // The CPU's inference kernels (network/fused_variance.h, PointFlow's point-major layers); false runs the
  // tensor path they replace, the same values to rounding (the benchmark's reference).
  bool fused_kernels = true;
  // PointFlow's matrix products in bfloat16 (8 significant bits, summed in float32) through oneDNN, at CPU
  // inference with the fused kernels: 1 on, 0 off, -1 where the CPU has native bfloat16 instructions
  // (AVX512_BF16). The real validation's F-scores stay within noise of float32's (docs/benchmark.md).
  int bfloat16 = -1;
  bool UsesBFloat16() const;  // resolved for this CPU
  bool use_cuda = true;       // when LibTorch has a CUDA device
  int cuda_device_index = 0;  // which one (COLMAP's gpu_index); an index LibTorch does not have is an error
  FoveationMode foveation = FoveationMode::kNone;  // a roi_mask passed to Estimate takes precedence
  double foveation_confidence_threshold = 0.5;
  double foveation_gradient_threshold = 1.0;  // in coarse depth intervals between neighbouring coarse pixels
  int foveation_dilation = 1;                 // coarse pixels
  int foveation_tile_size = 32;               // refinement tiles (pixels of each iteration) without region are skipped
  // Called with (stage, true) before and (stage, false) after each stage (the benchmark measures memory).
  std::function<void(const std::string&, bool)> stage_observer;

  void Check() const;  // throws std::invalid_argument
};

struct StageReport {
  std::string name;  // features, cost_volume, volume_cnn, flow_1, ...
  double seconds = 0;
  int64_t macs = 0;
  int64_t points_processed = 0, points_refined = 0, points_full = 0;  // flow stages
};

struct DepthEstimate {
  int width = 0, height = 0;             // of the maps (the last iteration's resolution, padding cropped)
  std::vector<float> depth;              // row-major, width * height
  std::vector<float> coarse_confidence;  // upsampled (nearest) to width x height
  std::vector<float> flow_confidence;    // of the last iteration; pixels not refined keep the earlier one
  std::vector<StageReport> stages;
  double seconds = 0;  // whole Estimate call, preparation included
  // Foveated inference: hypotheses refined / run through the network / of a full refinement.
  int64_t points_refined = 0, points_processed = 0, points_full = 0;
  int64_t PointsSaved() const { return points_full - points_processed; }

  float DepthAt(int col, int row) const { return depth[static_cast<size_t>(row) * width + col]; }
};

class DepthEstimator {
 public:
  // Loads `weights_path` (the architecture comes from the file; options.network gives the schedule).
  static std::unique_ptr<DepthEstimator> Create(const DepthEstimatorOptions& options, const std::string& weights_path);
  // Random weights, initialised as the authors do, from `seed` (tests, benchmarks).
  static std::unique_ptr<DepthEstimator> CreateRandom(const DepthEstimatorOptions& options, uint64_t seed);
  // CUDA devices LibTorch can use here (0 without CUDA: the CPU build, or no device).
  static int NumCudaDevices();
  ~DepthEstimator();

  // Depth of `reference` between depth_min and depth_max seen from `sources` (any number >= 1).
  // `roi_mask` (8-bit, reference image size, non-zero = refine) limits the flow iterations to a region.
  // LibTorch's errors come out as one-line std::runtime_error (no backtrace; an allocation failure says so).
  DepthEstimate Estimate(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                         double depth_max, const cv::Mat* roi_mask = nullptr) const;

  const DepthEstimatorOptions& options() const;
  void SaveWeights(const std::string& path) const;
  int64_t NumParameters() const;
  std::string DeviceName() const;

  struct Impl;  // opaque: holds the LibTorch model

 private:
  explicit DepthEstimator(std::unique_ptr<Impl> impl);
  DepthEstimate EstimateUnguarded(const InputView& reference, const std::vector<InputView>& sources, double depth_min,
                                  double depth_max, const cv::Mat* roi_mask) const;
  std::unique_ptr<Impl> impl_;
};

}  // namespace mvs
