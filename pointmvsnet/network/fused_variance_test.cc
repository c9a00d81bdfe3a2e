// SPDX-License-Identifier: BSD-3-Clause
#include "pointmvsnet/network/fused_variance.h"

#include "pointmvsnet/network/coarse_depth.h"
#include "pointmvsnet/network/point_flow.h"

#include <gtest/gtest.h>

#include <cmath>

namespace mvs {
namespace {

// Cameras around a reference at the origin, for a 64 x 48 network input: sources shifted and turned so that
// a good part of the points fall outside some of them.
std::vector<CameraBatch> RandomCameras(int num_views, int64_t batch) {
  std::vector<CameraBatch> cameras;
  for (int v = 0; v < num_views; ++v) {
    CameraBatch camera;
    camera.K = torch::tensor({{60.0, 0.0, 31.7}, {0.0, 60.0, 24.2}, {0.0, 0.0, 1.0}}, torch::kFloat64)
                   .unsqueeze(0)
                   .repeat({batch, 1, 1});
    const torch::Tensor angle =
        v == 0 ? torch::zeros({batch, 3}, torch::kFloat64) : 0.15 * torch::randn({batch, 3}, torch::kFloat64);
    std::vector<torch::Tensor> rotations;
    for (int64_t b = 0; b < batch; ++b) {
      // Rodrigues: exp of the skew matrix of a small rotation vector.
      const torch::Tensor w = angle[b];
      const double theta = w.norm().item<double>();
      const torch::Tensor k = theta > 0 ? w / theta : w;
      const torch::Tensor S = torch::tensor({{0.0, -k[2].item<double>(), k[1].item<double>()},
                                             {k[2].item<double>(), 0.0, -k[0].item<double>()},
                                             {-k[1].item<double>(), k[0].item<double>(), 0.0}},
                                            torch::kFloat64);
      rotations.push_back(torch::eye(3, torch::kFloat64) + std::sin(theta) * S +
                          (1 - std::cos(theta)) * torch::matmul(S, S));
    }
    camera.R = torch::stack(rotations);
    camera.t = v == 0 ? torch::zeros({batch, 3}, torch::kFloat64) : 0.6 * torch::randn({batch, 3}, torch::kFloat64);
    camera.extent = torch::tensor({64.0f, 48.0f}).view({1, 2}).repeat({batch, 1});
    cameras.push_back(camera);
  }
  return cameras;
}

// The tensor path of PointFlow's fetching (TileFeatures without the fused kernel).
torch::Tensor TensorPathVariance(const torch::Tensor& points, const std::vector<CameraBatch>& cameras,
                                 const std::vector<std::vector<torch::Tensor>>& maps, const std::vector<double>& scales,
                                 bool visibility_aware, int drop_worst_sources, torch::Tensor* visible_fraction) {
  std::vector<VarianceAccumulator> variances(scales.size(), VarianceAccumulator(visibility_aware, drop_worst_sources));
  torch::Tensor visible_sum = torch::zeros({});
  for (size_t v = 0; v < cameras.size(); ++v) {
    torch::Tensor uv, z;
    ProjectPoints(points, RelativeTransform(cameras[0], cameras[v]), cameras[v].K, &uv, &z);
    const torch::Tensor mask = VisibilityMask(uv, z, cameras[v].extent);
    if (v > 0) visible_sum = visible_sum + mask.mean();
    for (size_t level = 0; level < scales.size(); ++level)
      variances[level].Add(SampleMap(maps[v][level], uv, scales[level]), mask);
  }
  *visible_fraction = visible_sum / static_cast<double>(cameras.size() - 1);
  std::vector<torch::Tensor> levels;
  for (const VarianceAccumulator& variance : variances) levels.push_back(variance.Variance());
  return torch::cat(levels, 1);
}

struct Mode {
  bool visibility_aware;
  int drop_worst_sources;
  int num_views;
};

TEST(FusedVariance, EqualsTheTensorPathForEveryInferenceMode) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(3);
  const std::vector<double> scales = {0.5, 0.25, 0.125};
  const int64_t B = 2, N = 4000;
  for (const Mode& mode : {Mode{true, 1, 5}, Mode{true, 1, 3}, Mode{true, 1, 2}, Mode{true, 0, 4}, Mode{false, 0, 4}}) {
    SCOPED_TRACE("visibility_aware " + std::to_string(mode.visibility_aware) + ", drop " +
                 std::to_string(mode.drop_worst_sources) + ", views " + std::to_string(mode.num_views));
    const std::vector<CameraBatch> cameras = RandomCameras(mode.num_views, B);
    std::vector<std::vector<torch::Tensor>> maps(mode.num_views);
    for (auto& view : maps)
      view = {torch::rand({B, 8, 24, 32}), torch::rand({B, 16, 12, 16}), torch::rand({B, 4, 6, 8})};
    // Reference pixels over the whole input (a little beyond it), depths 1.5-8, a few behind the camera.
    const torch::Tensor u = torch::rand({B, 1, N}) * 70 - 3, v = torch::rand({B, 1, N}) * 54 - 3;
    torch::Tensor depth = 1.5 + torch::rand({B, 1, N}) * 6.5;
    depth.narrow(2, 0, 50).mul_(-1);
    const torch::Tensor points = torch::cat({(u - 31.7) / 60.0 * depth, (v - 24.2) / 60.0 * depth, depth}, 1);

    torch::Tensor visible_fraction;
    const torch::Tensor expected = TensorPathVariance(points, cameras, maps, scales, mode.visibility_aware,
                                                      mode.drop_worst_sources, &visible_fraction);
    FusedVarianceOptions options;
    options.visibility_aware = mode.visibility_aware;
    options.drop_worst_sources = mode.drop_worst_sources;
    ASSERT_TRUE(FusedVarianceApplies(points, options));
    const torch::Tensor fused = FusedVariance(points, cameras, maps, scales, options);
    ASSERT_EQ(fused.sizes(), expected.sizes());
    // The test means something only if visibility varies.
    EXPECT_GT(visible_fraction.item<double>(), 0.3);
    EXPECT_LT(visible_fraction.item<double>(), 0.9);
    EXPECT_GT(expected.abs().max().item<double>(), 0.02);
    EXPECT_LT((fused - expected).abs().max().item<double>(), 1e-5);
    options.point_major = true;
    EXPECT_TRUE(torch::equal(FusedVariance(points, cameras, maps, scales, options), fused.permute({0, 2, 1})));
    options.bfloat16_output = true;  // the float result, rounded to bfloat16 (8 significant bits)
    const torch::Tensor rounded = FusedVariance(points, cameras, maps, scales, options);
    ASSERT_EQ(rounded.scalar_type(), torch::kBFloat16);
    EXPECT_TRUE(torch::allclose(rounded.to(torch::kFloat32), fused.permute({0, 2, 1}), 1.0 / 128, 1e-6));
  }
}

TEST(FusedVariance, CostVolumeEqualsTheChunkedTensorPath) {
  torch::NoGradGuard no_grad;
  torch::manual_seed(4);
  const std::vector<CameraBatch> cameras = RandomCameras(5, 1);
  std::vector<torch::Tensor> features;
  for (int v = 0; v < 5; ++v) features.push_back(torch::rand({1, 8, 6, 8}));
  const torch::Tensor planes = DepthPlanes(torch::tensor({2.0}, torch::kFloat64), torch::tensor({7.0}, torch::kFloat64),
                                           20, DepthSpacing::kInverse);
  for (int drop : {0, 1}) {
    const torch::Tensor tensor_path = WarpedVarianceVolume(features, cameras, planes, 0.125, true, drop, 8, false);
    const torch::Tensor fused = WarpedVarianceVolume(features, cameras, planes, 0.125, true, drop, 8, true);
    ASSERT_EQ(fused.sizes(), tensor_path.sizes());
    EXPECT_GT(tensor_path.abs().max().item<double>(), 0.02);
    EXPECT_LT((fused - tensor_path).abs().max().item<double>(), 1e-5) << "drop_worst_sources " << drop;
  }
}

TEST(FusedVariance, LeavesTrainingToTheTensorPath) {
  const torch::Tensor points = torch::rand({1, 3, 10});
  FusedVarianceOptions options;
  {
    torch::AutoGradMode grad(true);
    EXPECT_FALSE(FusedVarianceApplies(points, options));  // autograd needs the tensor ops
  }
  torch::NoGradGuard no_grad;
  EXPECT_TRUE(FusedVarianceApplies(points, options));
  EXPECT_FALSE(FusedVarianceApplies(points.to(torch::kFloat64), options));
  options.drop_worst_sources = 2;  // kept per view by VarianceAccumulator, not streamed
  EXPECT_FALSE(FusedVarianceApplies(points, options));
  EXPECT_THROW(FusedVariance(points, RandomCameras(2, 1), {{torch::rand({1, 2, 4, 4})}, {torch::rand({1, 2, 4, 4})}},
                             {0.5}, options),
               std::invalid_argument);
}

}  // namespace
}  // namespace mvs
