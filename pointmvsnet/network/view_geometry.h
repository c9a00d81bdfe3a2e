// SPDX-License-Identifier: BSD-3-Clause
// Pinhole geometry on tensors: rays of reference pixels, projection into other views, bilinear sampling
// of feature maps at image coordinates, and the visibility-aware variance over views.
//
// Pixel convention (COLMAP's for depth maps): pixel (c, r) of a map at `scale` of the network input is
// input image coordinate (c / scale, r / scale); a stride-2 convolution maps pixel i to 2i, so this holds
// for every level of the feature pyramid.
#pragma once

#include <torch/torch.h>

namespace mvs {

// One pinhole camera per batch element, world-to-camera, intrinsics for the network input resolution.
struct CameraBatch {
  torch::Tensor K;       // (B, 3, 3) float64
  torch::Tensor R;       // (B, 3, 3) float64
  torch::Tensor t;       // (B, 3) float64
  torch::Tensor extent;  // (B, 2) float32: width and height of the image content (padding excluded)
};

// x_src = R x_ref + t, computed in float64 and returned as float32: R (B, 3, 3), t (B, 3, 1).
struct RelativePose {
  torch::Tensor R, t;
};
RelativePose RelativeTransform(const CameraBatch& reference, const CameraBatch& source);

// K^-1 (u, v, 1) for the pixels of rows [row_begin, row_begin + rows) x columns [col_begin, col_begin + cols)
// of a map at `scale`: (B, 3, rows * cols) float32, row-major.
torch::Tensor PixelRays(const torch::Tensor& K, double scale, int row_begin, int rows, int col_begin, int cols);

// Points (B, 3, N) in the reference camera frame -> image coordinates (B, 2, N) of the source view and the
// depth in that view (B, 1, N).
void ProjectPoints(const torch::Tensor& points, const RelativePose& pose, const torch::Tensor& K_source,
                   torch::Tensor* uv, torch::Tensor* z);

// 1 where z > 0 and uv lies inside [0, extent - 1], else 0: (B, 1, N) float32.
torch::Tensor VisibilityMask(const torch::Tensor& uv, const torch::Tensor& z, const torch::Tensor& extent);

// Bilinear samples of `map` (B, C, h, w), a map at `map_scale` of the input, at image coordinates uv
// (B, 2, N): (B, C, N); zero outside the map.
torch::Tensor SampleMap(const torch::Tensor& map, const torch::Tensor& uv, double map_scale);

// Variance over views per channel, mean(f^2) - mean(f)^2, of samples weighted by a visibility mask.
// Without visibility (the authors' form) every view counts, invisible samples as zeros.
//
// With `drop_worst_sources` = k > 0 (visibility-aware only), the first view added is the reference, and per
// sample the k visible sources whose features differ most from the reference's (mean squared difference over
// the channels) are left out, as long as two visible sources remain: a source that is occluded at the true depth
// then no longer spoils the cost there, while a wrong depth still disagrees with the other sources. Under
// autograd (training), and for k > 1, it keeps every view's samples until Variance(), one feature volume per
// view; at inference with k = 1 it streams instead: the sums over the sources that are not the worst so far,
// and the worst one's samples, four volumes whatever the view count (the same values, to rounding).
class VarianceAccumulator {
 public:
  // The mode (stored or streaming) is fixed here, by the grad mode at construction.
  explicit VarianceAccumulator(bool visibility_aware, int drop_worst_sources = 0)
      : visibility_aware_(visibility_aware),
        drop_worst_sources_(visibility_aware ? drop_worst_sources : 0),
        streaming_(drop_worst_sources_ == 1 && !torch::GradMode::is_enabled()) {}
  // features (B, C, ...), mask broadcastable to it (or undefined = all visible). In the streaming mode the
  // sources' features must have the reference's shape.
  void Add(const torch::Tensor& features, const torch::Tensor& mask);
  torch::Tensor Variance() const;

 private:
  torch::Tensor VarianceWithoutWorstSources() const;
  void AddStreaming(const torch::Tensor& features, const torch::Tensor& mask);
  torch::Tensor StreamingVariance() const;

  bool visibility_aware_;
  int drop_worst_sources_;
  bool streaming_;
  torch::Tensor sum_, sum_squares_, count_;
  std::vector<torch::Tensor> samples_, masks_;  // drop_worst_sources_ > 0, not streaming
  // Streaming: the reference's samples, and per sample the worst visible source so far (its samples, its
  // visibility, its mean squared difference from the reference, -1 where no source is visible) and the
  // number of visible sources.
  torch::Tensor reference_, worst_, worst_visible_, worst_score_, num_visible_;
  int num_views_ = 0;
};

}  // namespace mvs
