// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/coarse_depth.h"

#include "pointmvsnet/network/fused_variance.h"

namespace mvs {

torch::Tensor DepthPlanes(const torch::Tensor& depth_min, const torch::Tensor& depth_max, int num_planes,
                          DepthSpacing spacing) {
  const torch::Tensor fraction =
      torch::arange(num_planes, depth_min.options()).unsqueeze(0) / static_cast<double>(num_planes - 1);
  const torch::Tensor lo = depth_min.unsqueeze(1), hi = depth_max.unsqueeze(1);
  if (spacing == DepthSpacing::kLinear) return lo + fraction * (hi - lo);
  return 1.0 / (1.0 / lo + fraction * (1.0 / hi - 1.0 / lo));
}

torch::Tensor WarpedVarianceVolume(const std::vector<torch::Tensor>& features, const std::vector<CameraBatch>& cameras,
                                   const torch::Tensor& planes, double feature_scale, bool visibility_aware,
                                   int drop_worst_sources, int plane_chunk, bool fused_kernels) {
  const torch::Tensor& reference = features[0];
  const int64_t B = reference.size(0), C = reference.size(1), h = reference.size(2), w = reference.size(3);
  const int64_t D = planes.size(1);
  const torch::Tensor rays = PixelRays(cameras[0].K, feature_scale, 0, h, 0, w);  // (B, 3, h*w)
  std::vector<RelativePose> poses;
  for (size_t v = 1; v < features.size(); ++v) poses.push_back(RelativeTransform(cameras[0], cameras[v]));

  FusedVarianceOptions fused;
  fused.visibility_aware = visibility_aware;
  fused.drop_worst_sources = drop_worst_sources;
  fused.reference_on_grid = true;
  if (fused_kernels && FusedVarianceApplies(rays, fused)) {
    const torch::Tensor depths = planes.to(torch::kFloat32);                                        // (B, D)
    const torch::Tensor points = (rays.unsqueeze(2) * depths.view({B, 1, D, 1})).view({B, 3, -1});  // (B, 3, D h w)
    std::vector<std::vector<torch::Tensor>> maps;
    for (const torch::Tensor& map : features) maps.push_back({map});
    return FusedVariance(points, cameras, maps, {feature_scale}, fused).view({B, C, D, h, w});
  }
  std::vector<torch::Tensor> chunks;
  for (int64_t d0 = 0; d0 < D; d0 += plane_chunk) {
    const int64_t nd = std::min<int64_t>(plane_chunk, D - d0);
    const torch::Tensor depths = planes.narrow(1, d0, nd).to(torch::kFloat32);                       // (B, nd)
    const torch::Tensor points = (rays.unsqueeze(2) * depths.view({B, 1, nd, 1})).view({B, 3, -1});  // (B,3,nd*h*w)
    VarianceAccumulator variance(visibility_aware, drop_worst_sources);
    variance.Add(reference.unsqueeze(2).expand({B, C, nd, h, w}).reshape({B, C, -1}), torch::Tensor());
    for (size_t v = 1; v < features.size(); ++v) {
      torch::Tensor uv, z;
      ProjectPoints(points, poses[v - 1], cameras[v].K, &uv, &z);
      const torch::Tensor mask = VisibilityMask(uv, z, cameras[v].extent);
      variance.Add(SampleMap(features[v], uv, feature_scale), mask);
    }
    chunks.push_back(variance.Variance().view({B, C, nd, h, w}));
  }
  return chunks.size() == 1 ? chunks[0] : torch::cat(chunks, 2);
}

namespace {

// (B, C, ...) -> the same with each of `groups` channel groups scaled to unit length.
torch::Tensor NormalizeGroups(const torch::Tensor& features, int groups) {
  std::vector<int64_t> grouped = features.sizes().vec();
  grouped[1] = features.size(1) / groups;
  grouped.insert(grouped.begin() + 1, groups);
  return torch::nn::functional::normalize(features.reshape(grouped),
                                          torch::nn::functional::NormalizeFuncOptions().dim(2).eps(1e-6))
      .reshape(features.sizes());
}

}  // namespace

torch::Tensor WarpedCorrelationVolume(const std::vector<torch::Tensor>& features,
                                      const std::vector<CameraBatch>& cameras, const torch::Tensor& planes,
                                      double feature_scale, int groups, int drop_worst_sources, int plane_chunk) {
  const int64_t B = features[0].size(0), C = features[0].size(1), h = features[0].size(2), w = features[0].size(3);
  const int64_t D = planes.size(1);
  if (groups < 1 || C % groups != 0)
    throw std::invalid_argument("WarpedCorrelationVolume: " + std::to_string(groups) + " groups do not divide " +
                                std::to_string(C) + " channels");
  const torch::Tensor reference = NormalizeGroups(features[0], groups);
  std::vector<torch::Tensor> sources;
  for (size_t v = 1; v < features.size(); ++v) sources.push_back(NormalizeGroups(features[v], groups));
  const torch::Tensor rays = PixelRays(cameras[0].K, feature_scale, 0, h, 0, w);  // (B, 3, h*w)
  std::vector<RelativePose> poses;
  for (size_t v = 1; v < features.size(); ++v) poses.push_back(RelativeTransform(cameras[0], cameras[v]));
  std::vector<torch::Tensor> chunks;
  for (int64_t d0 = 0; d0 < D; d0 += plane_chunk) {
    const int64_t nd = std::min<int64_t>(plane_chunk, D - d0);
    const int64_t n = nd * h * w;
    const torch::Tensor depths = planes.narrow(1, d0, nd).to(torch::kFloat32);                       // (B, nd)
    const torch::Tensor points = (rays.unsqueeze(2) * depths.view({B, 1, nd, 1})).view({B, 3, -1});  // (B, 3, n)
    const torch::Tensor ref = reference.unsqueeze(2).expand({B, C, nd, h, w}).reshape({B, groups, C / groups, n});
    std::vector<torch::Tensor> correlations, masks;  // per source: (B, G, n), (B, 1, n)
    for (size_t v = 0; v < sources.size(); ++v) {
      torch::Tensor uv, z;
      ProjectPoints(points, poses[v], cameras[v + 1].K, &uv, &z);
      masks.push_back(VisibilityMask(uv, z, cameras[v + 1].extent));
      const torch::Tensor sampled = SampleMap(sources[v], uv, feature_scale).view({B, groups, C / groups, n});
      correlations.push_back((sampled * ref).sum(2));
    }
    torch::Tensor mask = torch::stack(masks);  // (S, B, 1, n)
    if (drop_worst_sources > 0 && sources.size() > 2) {
      torch::NoGradGuard no_grad;  // which source to leave out needs no gradient
      const torch::Tensor score = torch::stack(correlations).sum(2, /*keepdim=*/true);  // (S, B, 1, n)
      mask = mask.clone();
      for (int k = 0; k < drop_worst_sources; ++k) {
        const torch::Tensor worst = score.masked_fill(mask <= 0, 1e9).argmin(0, /*keepdim=*/true);
        const torch::Tensor droppable = (mask.sum(0, true) > 2.5).to(mask.dtype());
        mask = mask - torch::zeros_like(mask).scatter_(0, worst, 1.0) * mask * droppable;
      }
    }
    torch::Tensor sum = correlations[0] * mask[0];
    for (size_t v = 1; v < correlations.size(); ++v) sum = sum + correlations[v] * mask[v];
    chunks.push_back((sum / mask.sum(0).clamp_min(1.0)).view({B, groups, nd, h, w}));
  }
  return chunks.size() == 1 ? chunks[0] : torch::cat(chunks, 2);
}

VolumeUNetImpl::VolumeUNetImpl(int in, Normalization n) {
  const int base = 8;
  c0_1_ = register_module("conv0_1", Conv3dBlock(in, base, 1, false, n));
  c1_0_ = register_module("conv1_0", Conv3dBlock(in, base * 2, 2, false, n));
  c2_0_ = register_module("conv2_0", Conv3dBlock(base * 2, base * 4, 2, false, n));
  c3_0_ = register_module("conv3_0", Conv3dBlock(base * 4, base * 8, 2, false, n));
  c1_1_ = register_module("conv1_1", Conv3dBlock(base * 2, base * 2, 1, false, n));
  c2_1_ = register_module("conv2_1", Conv3dBlock(base * 4, base * 4, 1, false, n));
  c3_1_ = register_module("conv3_1", Conv3dBlock(base * 8, base * 8, 1, false, n));
  c4_0_ = register_module("conv4_0", Conv3dBlock(base * 8, base * 4, 2, true, n));
  c5_0_ = register_module("conv5_0", Conv3dBlock(base * 4, base * 2, 2, true, n));
  c6_0_ = register_module("conv6_0", Conv3dBlock(base * 2, base, 2, true, n));
  c6_2_ = register_module("conv6_2", Conv3dBlock(base, 1, 1, false, n, /*norm_relu=*/false));
}

torch::Tensor VolumeUNetImpl::forward(const torch::Tensor& x) {
  const torch::Tensor c0_1 = c0_1_->forward(x);
  const torch::Tensor c1_0 = c1_0_->forward(x);
  const torch::Tensor c2_0 = c2_0_->forward(c1_0);
  const torch::Tensor c3_0 = c3_0_->forward(c2_0);
  const torch::Tensor c1_1 = c1_1_->forward(c1_0);
  const torch::Tensor c2_1 = c2_1_->forward(c2_0);
  const torch::Tensor c3_1 = c3_1_->forward(c3_0);
  const torch::Tensor c4_0 = c4_0_->forward(c3_1) + c2_1;
  const torch::Tensor c5_0 = c5_0_->forward(c4_0) + c1_1;
  const torch::Tensor c6_0 = c6_0_->forward(c5_0) + c0_1;
  return c6_2_->forward(c6_0).squeeze(1);
}

CoarseDepth RegressDepth(const torch::Tensor& cost, const torch::Tensor& planes, const torch::Tensor& depth_min,
                         const torch::Tensor& depth_max, DepthSpacing spacing) {
  const int64_t B = cost.size(0), D = cost.size(1);
  const torch::Tensor probability = torch::softmax(-cost, 1);
  const torch::Tensor plane_depths = planes.to(torch::kFloat32).view({B, D, 1, 1});
  CoarseDepth result;
  result.depth = (probability * plane_depths).sum(1, /*keepdim=*/true);
  // The expected plane index equals (depth - d_min) / interval for linear spacing and stays right for
  // inverse spacing.
  const torch::Tensor index_values = torch::arange(D, cost.options()).view({1, D, 1, 1});
  const torch::Tensor expected = (probability * index_values).sum(1, true);
  const torch::Tensor lower = expected.floor().clamp(0, D - 2).to(torch::kLong);
  result.confidence = probability.gather(1, lower) + probability.gather(1, lower + 1);
  const torch::Tensor lo = depth_min.to(torch::kFloat32).view({B, 1, 1, 1});
  const torch::Tensor hi = depth_max.to(torch::kFloat32).view({B, 1, 1, 1});
  if (spacing == DepthSpacing::kLinear) {
    result.interval = ((hi - lo) / static_cast<double>(D - 1)).expand_as(result.depth).contiguous();
  } else {
    result.interval = result.depth * result.depth * ((1.0 / lo - 1.0 / hi) / static_cast<double>(D - 1));
  }
  return result;
}

}  // namespace mvs
