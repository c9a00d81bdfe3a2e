// SPDX-License-Identifier: BSD-3-Clause
// The coarse MVSNet stage (spec section 2): depth planes, the warped variance cost volume over any number
// of views, the 3D U-Net, soft-argmin depth and its confidence.
#pragma once

#include "pointmvsnet/network/layers.h"
#include "pointmvsnet/network/view_geometry.h"

#include <torch/torch.h>

#include <vector>

namespace mvs {

// (B, D) plane depths between depth_min and depth_max (B), uniform in depth or in inverse depth.
torch::Tensor DepthPlanes(const torch::Tensor& depth_min, const torch::Tensor& depth_max, int num_planes,
                          DepthSpacing spacing);

// Variance over views of the features warped onto every plane of the reference frustum:
// (B, C, D, h, w). features[0] is the reference; every map is at `feature_scale` of its view's input.
// Planes are processed `plane_chunk` at a time so that only one volume is held. At inference on the CPU,
// `fused_kernels` computes it in one pass per point instead (FusedVariance; the same values, to rounding).
torch::Tensor WarpedVarianceVolume(const std::vector<torch::Tensor>& features, const std::vector<CameraBatch>& cameras,
                                   const torch::Tensor& planes, double feature_scale, bool visibility_aware,
                                   int drop_worst_sources = 0, int plane_chunk = 8, bool fused_kernels = true);

// Group-wise correlation over views of the same warped features: (B, G, D, h, w), per plane the mean over the
// visible sources of <f_ref, f_src> within each of the G channel groups, every group L2-normalised first, so
// each value is a cosine in [-1, 1]; 0 where no source sees the point. With drop_worst_sources = k, per sample
// the k visible sources that correlate least (summed over the groups) are left out while two visible remain,
// as in VarianceAccumulator.
torch::Tensor WarpedCorrelationVolume(const std::vector<torch::Tensor>& features,
                                      const std::vector<CameraBatch>& cameras, const torch::Tensor& planes,
                                      double feature_scale, int groups, int drop_worst_sources = 0,
                                      int plane_chunk = 8);

class VolumeUNetImpl : public torch::nn::Module {
 public:
  VolumeUNetImpl(int in_channels, Normalization normalization);
  // (B, C, D, h, w) with D, h, w multiples of 8 -> cost (B, D, h, w).
  torch::Tensor forward(const torch::Tensor& volume);

 private:
  Conv3dBlock c0_1_{nullptr}, c1_0_{nullptr}, c2_0_{nullptr}, c3_0_{nullptr}, c1_1_{nullptr}, c2_1_{nullptr},
      c3_1_{nullptr}, c4_0_{nullptr}, c5_0_{nullptr}, c6_0_{nullptr}, c6_2_{nullptr};
};
TORCH_MODULE(VolumeUNet);

struct CoarseDepth {
  torch::Tensor depth;       // (B, 1, h, w)
  torch::Tensor confidence;  // (B, 1, h, w): probability of the two planes around the expected index
  torch::Tensor interval;    // (B, 1, h, w): the local plane spacing in depth at the estimate
};

// P = softmax(-cost) over planes, depth = sum_i d_i P_i.
CoarseDepth RegressDepth(const torch::Tensor& cost, const torch::Tensor& planes, const torch::Tensor& depth_min,
                         const torch::Tensor& depth_max, DepthSpacing spacing);

}  // namespace mvs
