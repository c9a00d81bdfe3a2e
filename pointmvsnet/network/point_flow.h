// SPDX-License-Identifier: BSD-3-Clause
// PointFlow (spec section 3): depth hypotheses along the reference rays, dynamic feature fetching from
// the pyramid of every view, the restricted kNN graph, three EdgeConvs, the flow head, and one refinement
// iteration processed tile by tile so that memory stays bounded as the image grows.
#pragma once

#include "pointmvsnet/network/layers.h"
#include "pointmvsnet/network/view_geometry.h"

#include <torch/torch.h>

#include <vector>

namespace mvs {

// kNN by squared Euclidean distance on `coords` (B, 3, P, R, C) searched only inside the window^3 of
// (hypothesis, row, column) offsets around each point (the point itself included). Returns (B, N, k)
// int64 indices into the row-major flattening N = P * R * C, nearest first; `batch_global`: into the
// flattening B * N instead (rows of a point-major (B N, C) tensor).
torch::Tensor RestrictedKnn(const torch::Tensor& coords, int k, int window, bool batch_global = false);

// EdgeConv on a static graph: edge = phi(x_j) - theta(x_i), or [theta(x_i); phi(x_j) - theta(x_i)]
// `with_center`, then norm, ReLU, mean over the k neighbours.
class EdgeConvImpl : public torch::nn::Module {
 public:
  EdgeConvImpl(int in, int out, bool with_center, Normalization normalization);
  // x (B, C, N), knn (B, N, k) -> (B, out or 2 out, N)
  torch::Tensor forward(const torch::Tensor& x, const torch::Tensor& knn);
  // Inference with batch norm on the CPU, point-major: x (M, C) with contiguous rows, knn (M, k) indices into
  // its rows; writes (M, output_channels) into `out`, which may be a column block of a wider buffer.
  void ForwardPointMajor(const torch::Tensor& x, const torch::Tensor& knn, torch::Tensor out);
  bool HasBatchNorm() const { return normalization_ == Normalization::kBatchNorm; }
  int output_channels() const { return with_center_ ? 2 * out_ : out_; }

 private:
  int out_;
  bool with_center_;
  Normalization normalization_;
  torch::nn::Conv1d theta_{nullptr}, phi_{nullptr};
  torch::nn::AnyModule norm_;
};
TORCH_MODULE(EdgeConv);

// What one PointFlow iteration needs besides the depth map.
struct FlowContext {
  std::vector<CameraBatch> cameras;                  // [0] = reference
  std::vector<std::vector<torch::Tensor>> pyramids;  // [view] -> {1/2, 1/4, 1/8} flow features
  torch::Tensor depth_min, depth_max;                // (B)
};

struct FlowSettings {
  double scale = 0.5;  // resolution of this iteration (of the network input)
  double step_fraction = 1.0;
  int hypotheses_half = 2;  // m
  int num_neighbors = 16;   // k
  int knn_window = 5;
  int coordinate_tiling = 8;
  bool visibility_aware = true;
  int drop_worst_sources = 0;                      // NetworkConfig::drop_worst_sources
  int64_t chunk_points = kDefaultFlowChunkPoints;  // points (hypotheses x pixels) per tile, halo included
  torch::Tensor roi;          // (B, 1, h, w) bool at this iteration's resolution, or undefined = all
  int roi_tile_size = 32;     // tile side (pixels) when a region is given: tiles without it are skipped
  bool fused_kernels = true;  // FusedVariance for the fetching where it applies (CPU inference)
  bool bfloat16 = false;      // the point-major layers' products in bfloat16 (RunSettings::bfloat16)
};

struct FlowResult {
  torch::Tensor depth;           // (B, 1, h, w)
  torch::Tensor confidence;      // (B, 1, h, w)
  torch::Tensor step;            // (B, 1, h, w) the step t_j used
  int64_t points_processed = 0;  // hypotheses fed through the network, tile halos included
  int64_t points_refined = 0;    // hypotheses of the pixels that were refined
  int64_t points_full = 0;       // hypotheses a full refinement of the map would have
};

class PointFlowImpl : public torch::nn::Module {
 public:
  PointFlowImpl(int feature_channels, int coordinate_tiling, Normalization normalization);
  // depth (B, 1, h, w) and interval (B, 1, h, w) at this iteration's resolution (already upsampled).
  FlowResult forward(const FlowContext& context, const torch::Tensor& depth, const torch::Tensor& interval,
                     const FlowSettings& settings);

  // Point features (B, 112 + 3 tiling, P, rows, cols) and normalised coordinates (B, 3, P, rows, cols) of
  // the hypotheses of one tile (exposed for tests).
  // `point_major`: features (B P rows cols, 112 + 3 tiling) instead, through FusedVariance.
  void TileFeatures(const FlowContext& context, const torch::Tensor& hypothesis_depths, int row_begin, int col_begin,
                    const FlowSettings& settings, torch::Tensor* features, torch::Tensor* coords,
                    bool point_major = false) const;
  // Scores (B, P, rows, cols) of the hypotheses of a tile.
  torch::Tensor TileScores(const torch::Tensor& features, const torch::Tensor& coords, const FlowSettings& settings);
  // The same from point-major features (B P rows cols, 112 + 3 tiling): inference with batch norm on the CPU,
  // every layer one matrix product over contiguous rows.
  // `features` is taken by value so that it is freed once the first layer has read it.
  torch::Tensor TileScoresPointMajor(torch::Tensor features, const torch::Tensor& coords, const FlowSettings& settings);
  // Whether forward() takes the point-major kernels (settings.fused_kernels, CPU inference, batch norm).
  bool UsesPointMajorKernels(const torch::Tensor& depth, const FlowSettings& settings) const;

 private:
  EdgeConv edge1_{nullptr}, edge2_{nullptr}, edge3_{nullptr};
  torch::nn::Sequential head_;
  torch::nn::Conv1d score_{nullptr};
};
TORCH_MODULE(PointFlow);

}  // namespace mvs
